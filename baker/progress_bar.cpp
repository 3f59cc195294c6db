// Progress bar drawing. See progress_bar.h.
#include "progress_bar.h"

#include <algorithm>
#include <cmath>

namespace shbake {

void ProgressBar::update(const BakeProgress& p) {
  if (!enabled_) return;
  if (p.elapsed - last_draw_ < 0.2 && last_draw_ >= 0) return;  // at most 5 redraws a second
  last_draw_ = p.elapsed;
  if (p.pilot_round > 0) {
    // The adaptive pilots (bake.cpp): their paths measure the probes' errors and are not kept.
    std::fprintf(stderr, "\r[pilot %d/2] measuring each probe's error to share out the gathers: %llu of %llu paths, %.1fs   ",
                 p.pilot_round, static_cast<unsigned long long>(p.paths), static_cast<unsigned long long>(p.target_paths), p.elapsed);
    std::fflush(stderr);
    drawn_ = true;
    return;
  }
  double fraction = 0;
  if (p.target_paths > 0) fraction = double(p.paths) / double(p.target_paths);
  if (p.time_limit > 0) fraction = std::max(fraction, p.elapsed / p.time_limit);
  // The squared error falls as 1/time, so (target / error)^2 is the share of the time spent.
  if (p.target_error > 0 && p.relative_error > 0) fraction = std::max(fraction, std::pow(p.target_error / p.relative_error, 2.0));
  fraction = std::clamp(fraction, 0.0, 1.0);
  const double rate = p.elapsed > 0 ? p.paths / p.elapsed : 0;
  const double left = fraction > 0 ? p.elapsed * (1.0 - fraction) / fraction : 0;
  constexpr int kWidth = 28;
  const int filled = static_cast<int>(std::lround(fraction * kWidth));
  std::string bar(filled, '#');
  bar += std::string(kWidth - filled, '.');
  char err[32] = "  --";
  if (p.relative_error > 0) std::snprintf(err, sizeof err, "%5.2f%%", 100.0 * p.relative_error);
  char truth[40] = "";
  if (p.true_error >= 0) std::snprintf(truth, sizeof truth, " (true %.2f%%)", 100.0 * p.true_error);
  std::fprintf(stderr, "\r[%s] %3.0f%%  %llu paths  %.0f paths/s  error %s%s  %.0fs left   ", bar.c_str(), 100 * fraction,
               static_cast<unsigned long long>(p.paths), rate, err, truth, left);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::finish() {
  if (enabled_ && drawn_) std::fprintf(stderr, "\n");
}

}  // namespace shbake
