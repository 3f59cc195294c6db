// GLSL source for SH evaluation, generated from common/sh's recurrence and lobe factors so that the shaders and the CPU share one convention.
#pragma once

#include <string>

namespace shview {

/// Highest order the viewer compiles shaders for (the generated evaluation is unrolled, and its
/// arrays live in registers: past this, llvmpipe and most GPUs spill badly).
inline constexpr int kMaxViewerOrder = 16;

/// GLSL defining SH_ORDER, SH_COUNT, the clamped-cosine zonal factors SH_COSINE[SH_ORDER + 1]
/// (from shbake::clamped_cosine_factors) and `void sh_eval(vec3 w, out float Y[SH_COUNT])`: the
/// straight-line unrolling of shbake::sh_eval's recurrence for this order, with every recurrence
/// factor computed in double here and written as a float literal; and
/// `void sh_eval_scaled(vec3 w, float g[SH_ORDER + 1], out float Y[SH_COUNT])`, the same with each
/// band l times g[l] (a lobe's weights in one pass, every index a constant).
std::string generate_sh_glsl(int order);

}  // namespace shview
