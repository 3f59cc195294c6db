// Constants the tests share: pi, and the false-alarm rate of each Monte Carlo test's family of comparisons.
#pragma once

#include <numbers>

namespace shbake::test {

inline constexpr double kPi = std::numbers::pi;

/// Overall false-alarm rate of each test's family of z-tests: the comparisons of one test are
/// Sidak-corrected so that a correct bake fails the test with probability 1e-3 at most.
inline constexpr double kFamilyAlpha = 1e-3;

}  // namespace shbake::test
