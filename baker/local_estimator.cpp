// Connections, deposits and the Kollig-Keller compensation of the local estimator. See local_estimator.h.
//
// Notation (DESIGN.md, "The estimator"): a node x with flux beta and BSDF f_x; a sample point p
// with unit normal n_p; d = |x - p|, w = (x - p) / d. A connection adds
//     beta f_x(w_in, -w) cos_x cos_p / d^2 V * B_k(p, w)
// where B_k(p, w) are the SH coefficients of the outgoing lobe w_o -> f_p(w, w_o):
//   Lambertian:  B_0 = Kd / pi * 4 pi Y_00 = 2 Kd / sqrt(pi), and nothing else;
//   Phong:       the zonal lobe Ks (n + 2) / (2 pi) max(0, w_o . r)^n about the mirror direction
//                r of w, whose coefficients are Ks (n + 2) / (n + 1) a_l(n) Y_lm(r) (sh.h);
//   mirror:      the incident radiance itself, so cos_p is dropped and B_k = Y_k(w).
// For a node on an emitter, f_x = 1/pi (Le over its exitance pi Le).
#include "local_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "radiance_estimate.h"
#include "sobol.h"
#include "sh.h"

namespace shbake {

namespace {
constexpr size_t kRayChunk = 512;

/// floor(e), plus one when the uniform u is below frac(e): a count whose mean is e.
int rounded_count(double e, double u) {
  const int n = static_cast<int>(std::floor(e));
  return u < e - n ? n + 1 : n;
}

/// rounded_count with u drawn from rng (no draw when e is whole).
int random_count(double e, Pcg32& rng) {
  return e > std::floor(e) ? rounded_count(e, rng.uniform()) : static_cast<int>(std::floor(e));
}
}  // namespace

LocalEstimator::LocalEstimator(const TraceContext& ctx, const SamplePoints& points, const KernelParams& kernel)
    : ctx_(ctx), pts_(points), kernel_(kernel), rate_{kernel.gathers_per_path, kernel.gathers_per_path}, lobes_(ctx.scene, points) {
  auto b_of = [](double r) { return r > 0 ? 1.0 / (r * r) : std::numeric_limits<double>::infinity(); };
  clamp_b_ = b_of(kernel.clamp_radius(ctx.scene.bounds.diagonal()));
  probe_clamp_b_ = b_of(kernel.probe_clamp_radius(ctx.scene.bounds.diagonal()));
  for (const Material& m : ctx.scene.materials) has_mirrors_ = has_mirrors_ || (m.mirror && m.reflects());
  // Pilot: the mean number of connectable nodes per light path, from a fixed stream so that the
  // stride (and so the bake) does not depend on anything but the scene and the settings.
  constexpr int kPilotPaths = 256;
  Pcg32 rng(0x5EED5EEDULL, 77);
  uint64_t nodes = 0;
  for (int p = 0; p < kPilotPaths; ++p) trace_light_path(ctx, rng, [&](const PathNode&) { ++nodes; });
  mean_nodes_ = double(nodes) / kPilotPaths;
  if (kernel.connected_nodes_per_path > 0)
    stride_ = static_cast<uint32_t>(std::clamp(std::floor(mean_nodes_ / kernel.connected_nodes_per_path), 1.0, 1e6));
  // The balance weights' node density: the reflected nodes of kDensityPaths light paths of a fixed
  // stream (like the pilot above: the same for any seed, thread count or rank).
  if (kernel.balance_weights && kernel.gathers_per_path > 0 && std::isfinite(clamp_b_)) {
    constexpr int kDensityPaths = 16384;
    Pcg32 drng(0xDE751D7ULL, 83);
    std::vector<NodePlace> places;
    for (int p = 0; p < kDensityPaths; ++p)
      trace_light_path(ctx, drng, [&](const PathNode& node) {
        if (node.depth >= 1 && node.lamp < 0) places.push_back({node.position, node.normal});
      });
    set_node_density(NodeDensity(ctx.scene, places, kDensityPaths));
  }
  if (kernel.near_gathers > 1 && kernel.gathers_per_path > 0 && std::isfinite(clamp_b_)) set_near_boosts();
}

// kHemisphereRays cosine-distributed directions over side `side` of point i: the first points of
// the 2D Sobol' sequence, XORed with `shift` (a digital shift: {0, 0} for the plain net). visit(dir,
// hit) gets each direction and its first hit within `reach` (null where there is none), and ends
// the walk by returning false.
template <class Visit>
void LocalEstimator::for_each_hemisphere_ray(uint32_t i, int side, const uint32_t shift[2], double reach, Visit&& visit) const {
  const Vec3 n_side = side == 0 ? pts_.normal[i] : -pts_.normal[i];
  const Frame frame(n_side);
  const Vec3 org = pts_.sample_position[i] + n_side * ctx_.tracer.epsilon();
  for (int k = 0; k < kHemisphereRays; ++k) {
    const Vec3 dir = frame.to_world(
        sample_cosine_hemisphere((sobol_u32(uint64_t(k), 0) ^ shift[0]) * 0x1p-32, (sobol_u32(uint64_t(k), 1) ^ shift[1]) * 0x1p-32));
    Hit hit;
    if (!visit(dir, ctx_.tracer.intersect(org, dir, 0.0, reach, hit) ? &hit : nullptr)) return;
  }
}

// Enclosed sides (KernelParams::near_gathers, --near-gathers M). A vertex side in a thin gap (the
// Cornell box's 0.5 mm between its light and the ceiling) or deep in a crease sees, in nearly
// every direction, a surface much nearer than the clamp radius. All of its light then arrives
// through its compensation gathers (their weight (1 - b/G)^+ is about 1 everywhere), each traced
// on from a hit that is itself enclosed, which makes them noisy; and the light-path nodes that
// reach the gap connect to every side in it at the clamped G = b, adding a burst the gathers must
// then make up (2026-12-25: on the built-in box the gap's 228 sides, under 2% of the lit vertex sides, carried
// 25% to 65% of the vertices' true relative MSE at 30 s; docs/PERFORMANCE.md). Such a side is estimated by its gathers alone
// (clamp b = 0 for it, so no connection is traced and every gather weighs 1 at any distance, as a
// per-point path tracer would) at M times the rate. The test is geometric, fixed before any batch:
// over the 16 cosine-distributed directions of for_each_hemisphere_ray (digitally shifted by a
// hash of the point), the root mean square of w = (1 - b_e / G)^+ at the first hit, with G = cos_y cos_p / d^2
// and b_e = 1 / (kEnclosureFraction diagonal)^2, is at least kEnclosedShare: the hemisphere is
// closed within about a hundredth of the scene's size. Unbiased for any choice of sides and M: a
// side's estimate is its gathers' mean, each weighted by paths over their expected count (Wald).
void LocalEstimator::set_near_boosts() {
  const double reach = kEnclosureFraction * ctx_.scene.bounds.diagonal();
  const double b = 1.0 / (reach * reach);
  near_boost_.assign(2 * size_t(pts_.size()), 1.0f);
  enclosed_sides_ = 0;
  for (uint32_t i = 0; i < pts_.surface_count; ++i) {
    if (pts_.kind[i] != SampleKind::Outgoing || !gathers_at(i)) continue;
    const uint64_t h = splitmix64(0xAEA7B0057ULL + i);
    const uint32_t shift[2] = {uint32_t(h), uint32_t(h >> 32)};
    for (int side = 0; side < pts_.sides[i]; ++side) {
      const Vec3 n_side = side == 0 ? pts_.normal[i] : -pts_.normal[i];
      double w2 = 0;
      for_each_hemisphere_ray(i, side, shift, reach, [&](const Vec3& dir, const Hit* hit) {
        if (!hit) return true;
        const SurfaceHit y = make_surface_hit(ctx_, *hit, dir);
        const Vec3 to_y = y.position - pts_.sample_position[i];
        const double w = clamped_share(std::abs(glm::dot(y.face_normal, dir)) * std::max(0.0, glm::dot(n_side, dir)) / glm::dot(to_y, to_y), b);
        w2 += w * w;
        return true;
      });
      if (w2 >= kEnclosedShare * kEnclosedShare * kHemisphereRays) {
        near_boost_[2 * size_t(i) + side] = static_cast<float>(kernel_.near_gathers);
        ++enclosed_sides_;
      }
    }
  }
  if (enclosed_sides_ == 0) near_boost_.clear();
}

void LocalEstimator::set_node_density(NodeDensity density) {
  density_ = std::move(density);
  balanced_ = kernel_.balance_weights && density_.valid();
  // Per triangle and side, at its centroid: the node's point and the gather's hit are each
  // stepped back along their own ray (make_surface_hit), and read by position they could fall in
  // neighbouring cells, where the two weights would no longer sum to one.
  tri_rho_ = balanced_ ? density_.triangle_sides(ctx_.scene) : std::vector<float>();
  update_balance();
}

// Balance weights (KernelParams::balance_weights, --weights balance). The light that leaves a
// surface point y toward a vertex p and is reflected (not emitted) there, integrated over y,
//     I = integral over surfaces of F(y) dA_y,   F(y) = L_r(y -> p) G(p, y) V(p, y) B_k,
// is estimated by two strategies at once. The light paths' reflected nodes land with density
// rho(y) per unit area and path (all depths together), each connected to p with probability
// 1 / stride; the vertex's gathers, n_g per path (its rate times its boost), hit y with density
// n_g p_g(y), p_g = G / pi for cosine-distributed directions (G = cos_p cos_y / d^2). Any weights
// w_c(y) + w_g(y) = 1 that depend on p and y alone keep the sum unbiased, since each strategy's
// estimate has the mean of its weighted part (for the light paths: the nodes near y carry, on
// average, L_r(y -> p) G per unit area, whatever their depth). The hard clamp is one choice,
// w_c = min(1, b / G) with one b for the scene. The balance heuristic (Veach and Guibas 1995)
// would be
//     w_c = (rho / stride) / (rho / stride + n_g p_g) = b_y / (G + b_y),  b_y = pi rho(y) / (stride n_g),
// a soft clamp whose bound follows the nodes. Measured on the built-in box and on Sponza under sun
// and sky (2026-12-25), the soft form was worse than the hard clamp at equal time: where nodes are
// dense b_y rises far above b, and the rare near nodes' bursts (bounded by beta f b_y) came back.
// So the bound taken is the hard clamp's with the balance heuristic's where that is lower,
//     w_c = min(1, b'_y / G),  w_g = (1 - b'_y / G)^+,  b'_y = min(b, b_y),
// which only ever moves light from the connections to the gathers, where the nodes are sparse.
// rho is the pilot's estimate (NodeDensity), fixed before the batches and read per triangle and
// side (set_node_density), so the weights stay fixed functions of p and y, the same for a node and
// a gather's hit on the same triangle; the gathers then reach every distance (b'_y can be small anywhere). A
// vertex estimated by its gathers alone (boost at least kForwardBoost) has b'_y = 0. Probes,
// mirror vertices and the emitters' own points (depth 0) keep the hard clamp: the probes' gathers
// are allocated probe by probe already (adapt), and they lost 1.35x with the soft form.
void LocalEstimator::update_balance() {
  balance_k_.clear();
  if (!balanced_) return;
  balance_k_.assign(pts_.size(), std::numeric_limits<double>::infinity());
  for (uint32_t i = 0; i < pts_.size(); ++i) {
    if (pts_.kind[i] != SampleKind::Outgoing) continue;  // probes and mirror vertices: the hard clamp alone
    if (gathers_only(i)) {
      balance_k_[i] = 0.0;
      continue;
    }
    const double n_g = gather_rate(i) * gather_boost(i);
    if (n_g > 0) balance_k_[i] = std::numbers::pi / (double(stride_) * n_g);
  }
}
// The gathers' rate per scene (KernelParams::auto_gathers). Per light path of a batch the
// connections cost t_C and leave a variance V_C; gathers at rate G cost G tau_g and, each an
// independent sample, leave v_g / G. The product of error and time, (V_C + v_g / G)(t_C + G tau_g),
// is least at G* = sqrt(v_g t_C / (V_C tau_g)) (Neyman's allocation between two strata, 1934),
// that is, from the base rate G0 with V_G = v_g / G0 and t_G = G0 tau_g,
//     G* = G0 sqrt((V_G / V_C) (t_C / t_G)).
// A short pilot cannot judge the variances: the connections' error comes from rare, strong
// contributions that 32 light paths almost never meet (tried 2026-12-25: it chose 1.0 on Sponza
// under sun and sky, where 0.0625 measured best; docs/efficiency/estimators-notes.md). It can
// judge the costs. So the rule takes the two parts as equally noisy at G0 (V_G = V_C; G0 = 0.25
// was chosen on the built-in box, where its gathers are a third of the rays) and lets the costs
// move the rate:
//     G* = G0 sqrt(t_C / t_G),  within [G0 / 16, G0],
// with t_C and t_G counted in rays: a connection's shadow ray, and a gather's rays (its light
// sample's shadow ray, its ray, and the path it traces on), measured on the built-in box at about
// the same time per ray (2026-12-25, --gathers 0.125 / 0.25 / 0.5 at 2,000 paths: 0.11 and
// 0.125 us); on Sponza a connection's ray took about twice a gather's, which the count leaves out
// (it errs toward more gathers there). The rule only lowers the rate: where it asked for more
// (the built-in box, t_C / t_G = 2.4: 0.39), the light paths fell by a fifth at equal time and
// the errors rose (30 s, --max-edge 20 --voxel 50, three pairs of seeds each, the relative MSE
// between the pair's bakes: the probes' 1.30e-3 at 0.25 against 1.92e-3, the vertices' 2.94e-3
// against 2.90e-3 with their median error 1.3x higher); where it asks for fewer (a sun and a sky,
// whose gathers are most of the cost) it measured better. Both counts come from a fixed stream
// and a fixed subset of the points, so the choice depends on the scene and the settings alone,
// never on the seed, the threads or the ranks: every rank, and every resumed run, chooses alike.
// The rule sets the rate of the surface points that reflect outward only (SampleKind::Outgoing).
// Mirror vertices keep the base, unmeasured: the light that reaches them off other mirrors comes
// through their gathers alone, so the connections' cost says nothing of what their gathers are
// worth. The probes keep the base rate: their gathers are already allocated probe by probe
// after the pilots (adapt: Neyman's rule on their measured errors, the worst estimated by their
// gathers alone), and a lower base starves exactly those.
// Measured on Sponza under sun and sky (60 s, seeds 7 and 8, against bench/leave_out.sh's
// reference, 2026-12-25): one rate for both (0.049) cut the vertices' true relative MSE 5.0x and
// 2.2x and raised the probes' 1.7x and 2.9x; the probes at their own rule's 0.067 were still 1.2x
// and 1.6x worse than at 0.25 (their median error 0.6 to 0.45 better: the loss is in the tail).
// The probes' costs are counted all the same, for the report.
GatherRate LocalEstimator::choose_gather_rate(std::vector<double>& scratch) {
  GatherRate r;
  r.base = kernel_.gathers_per_path;
  r.surfaces.rate = r.probes.rate = r.base;
  r.enclosed_sides = enclosed_sides_;
  const uint32_t n = static_cast<uint32_t>(pts_.size());
  if (!kernel_.auto_gathers || !(kernel_.gathers_per_path > 0) || n == 0) return r;
  constexpr uint32_t kCostPoints = 4096;  // per kind, the subset: every step-th point of the kind
  constexpr int kCostPaths = 256;
  const uint32_t surfaces = static_cast<uint32_t>(pts_.surface_count);
  const uint32_t begin[2] = {0, surfaces}, end[2] = {surfaces, n};
  // Kind 0 is the surface points that reflect what they receive outward (SampleKind::Outgoing);
  // mirror vertices, which see an incident field as probes do, keep the base rate with them.
  auto of_kind = [&](int k, uint32_t i) { return k == 1 || pts_.kind[i] == SampleKind::Outgoing; };
  uint32_t step[2], count[2] = {0, 0}, in_subset[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    for (uint32_t i = begin[k]; i < end[k]; ++i) count[k] += of_kind(k, i);
    step[k] = std::max<uint32_t>(1, count[k] / kCostPoints);
    for (uint32_t i = begin[k]; i < end[k]; i += step[k]) in_subset[k] += of_kind(k, i);
  }
  double scale[2];  // points of the kind over the points of its subset
  for (int k = 0; k < 2; ++k) scale[k] = in_subset[k] ? double(count[k]) / double(in_subset[k]) : 0.0;
  // Connections per light path: every node of kCostPaths light paths tested against the subsets
  // as connect() tests it, a shadow ray for each that passes; the stride's share of them.
  Pcg32 rng(0xC057C057ULL, 79);
  uint64_t passed[2] = {0, 0};
  for (int p = 0; p < kCostPaths; ++p)
    trace_light_path(ctx_, rng, [&](const PathNode& node) {
      const NodeConnector toward(ctx_, node);
      for (int k = 0; k < 2; ++k)
        for (uint32_t i = begin[k]; i < end[k]; i += step[k]) {
          Vec3 w, f;
          double d2, cos_x, cos_p;
          passed[k] += of_kind(k, i) && connects(toward, node, i, w, d2, cos_x, f, cos_p);
        }
    });
  // Gathers per light path at G0: one gather per side of each point of the subsets that gathers,
  // for the rays per gather; times G0 and the kind's point sides that gather.
  std::vector<double> sh(sh_count(pts_.order));
  GatherRate::Kind* kinds[2] = {&r.surfaces, &r.probes};
  const double g0 = kernel_.gathers_per_path;
  for (int k = 0; k < 2; ++k) {
    GatherRate::Kind& kind = *kinds[k];
    kind.points = count[k];
    if (kind.points == 0) continue;
    kind.connection_rays_per_path = double(passed[k]) * scale[k] / kCostPaths / double(stride_);
    BatchCounts counts;
    uint64_t gathers = 0, sides = 0;
    for (uint32_t i = begin[k]; i < end[k]; ++i)
      if (of_kind(k, i) && gathers_at(i)) sides += pts_.sides[i];
    for (uint32_t i = begin[k]; i < end[k]; i += step[k]) {
      if (!of_kind(k, i) || !gathers_at(i)) continue;
      for (int side = 0; side < pts_.sides[i]; ++side, ++gathers) gather(i, side, rng, 1.0, scratch, sh, counts);
    }
    if (gathers == 0 || counts.gather_rays == 0) continue;  // nothing to weigh: the base rate
    kind.gather_rays_per_path = g0 * double(sides) * double(counts.gather_rays) / double(gathers);
    if (k == 1) continue;  // probes: the base rate (above)
    kind.rate = std::clamp(g0 * std::sqrt(kind.connection_rays_per_path / kind.gather_rays_per_path), g0 / 16, g0);
    rate_[k] = kind.rate;
  }
  r.chosen = true;
  update_balance();
  return r;
}

void LocalEstimator::connect(const PathNode& node, const std::vector<uint32_t>* active, Pcg32& rng, std::vector<ShadowRay>& rays,
                             std::vector<Pending>& pending, std::vector<double>& accum, std::vector<double>& sh, BatchCounts& counts) const {
  const double eps = ctx_.tracer.epsilon();
  const Vec3 node_org = node.position + node.normal * eps;  // a lamp's normal is 0: its own point
  // Every stride-th point from a uniform offset: each point with probability 1/stride, weight stride.
  const uint32_t first = stride_ > 1 ? static_cast<uint32_t>(rng.uniform() * stride_) : 0;
  const double weight = double(stride_);
  const NodeConnector toward(ctx_, node);
  // The unlit sides' coin for this node: point i's is frac(u + i phi), uniform for every i since u
  // is (a rotated lattice: one draw per node, not one per connection).
  const double unlit_u = side_share_.empty() ? 0.0 : rng.uniform();
  const uint32_t count = active ? static_cast<uint32_t>(active->size()) : static_cast<uint32_t>(pts_.size());
  // A reflected node's density, for the balance weights (balance_b); emitters' points keep the hard clamp.
  const bool soft = balanced_ && node.depth >= 1 && node.lamp < 0;
  const double rho = soft ? rho_at(node.triangle, node.normal) : 0.0;
  // From the first point a pilot measures (set_pilot_mode): point first_point_ + a is taken when
  // a is first modulo the stride, each with probability 1 / stride as before.
  for (uint32_t a = (active ? 0 : first_point_) + first; a < count; a += stride_) {
    const uint32_t i = active ? (*active)[a] : a;
    Vec3 w, f;
    double d2, cos_x, cos_p;
    if (!connects(toward, node, i, w, d2, cos_x, f, cos_p)) continue;
    const Vec3 p = pts_.sample_position[i];
    int side = 0;
    double g;
    const double kernel = pts_.kind[i] != SampleKind::Outgoing ? cos_x / d2 : cos_x * std::abs(cos_p) / d2;
    if (pts_.kind[i] == SampleKind::Outgoing) side = cos_p > 0 ? 0 : 1;
    if (enclosed(i, side)) continue;  // its gathers estimate all of this side's light (set_near_boosts)
    // The incident field (a probe or a mirror vertex) takes no cosine at the point. Probes keep a
    // clearance from surfaces, but one just outside it still sees 1/clearance^2 bursts, so they
    // are clamped and compensated like mirror vertices.
    if (soft && std::isfinite(balance_k_[i])) {  // a vertex under the balance weights (the clamp is finite then)
      g = std::min(kernel, std::min(clamp_b(i), balance_b(i, rho)));
    } else {
      g = std::min(kernel, clamp_b(i));
    }
    Vec3 value = node.beta * f * (g * weight);
    if (!side_share_.empty()) {
      const double q = side_share_[2 * size_t(i) + side];
      if (q < 1) {
        const double u = unlit_u + double(i) * 0.6180339887498949;
        if (!(u - std::floor(u) < q)) {
          ++counts.unlit_skipped;
          continue;
        }
        value /= q;
      }
    }
    // Connection roulette: survive with probability c / t, weighted t / c (c < t), so that
    // E[value] is unchanged; a connection with c >= t is always traced.
    if (!roulette_.empty()) {
      const double t = roulette_[2 * i + side];
      const double c = glm::dot(value, band0_weight_[i]);
      if (c < t) {
        if (!(rng.uniform() * t < c)) {
          ++counts.roulette_skipped;
          continue;
        }
        value *= t / c;
      }
    }
    const Vec3 side_normal = (cos_p >= 0 ? 1.0 : -1.0) * pts_.normal[i];
    rays.push_back(shadow_ray_between(ctx_, p + side_normal * eps, node_org));
    pending.push_back({i, static_cast<uint8_t>(side), value, w});
    if (rays.size() == kRayChunk) flush(rays, pending, accum, sh, counts);
  }
}

bool LocalEstimator::connects(const NodeConnector& toward, const PathNode& node, uint32_t i, Vec3& w, double& d2, double& cos_x,
                              Vec3& f, double& cos_p) const {
  const bool incident = pts_.kind[i] != SampleKind::Outgoing;  // a probe or a mirror vertex
  if (!pts_.is_probe(i) && !ctx_.scene.materials[pts_.material[i]].reflects()) return false;  // nothing it receives can leave it
  if (gathers_only(i)) return false;  // its gathers estimate all of it (adapt)
  w = node.position - pts_.sample_position[i];
  d2 = glm::dot(w, w);
  if (!(d2 > 0)) return false;
  w /= std::sqrt(d2);
  if (!toward.toward(-w, cos_x, f)) return false;
  cos_p = glm::dot(pts_.normal[i], w);  // a probe's or a mirror vertex's too: its sign picks the shadow ray's side
  return incident || cos_p != 0;
}

bool LocalEstimator::gathers_at(uint32_t i) const {
  const bool far = has_mirrors_ || ctx_.lights.has_infinite();
  if (!std::isfinite(clamp_b(i)) && !far) return false;  // no clamp, nothing to compensate
  return pts_.is_probe(i) || ctx_.scene.materials[pts_.material[i]].reflects();
}

void LocalEstimator::flush(std::vector<ShadowRay>& rays, std::vector<Pending>& pending, std::vector<double>& accum,
                           std::vector<double>& sh, BatchCounts& counts) const {
  ctx_.tracer.occluded(rays);
  counts.shadow_rays += rays.size();
  for (size_t j = 0; j < rays.size(); ++j)
    if (!rays[j].blocked) counts.connected_c0 += lobes_.deposit(pending[j].point, pending[j].side, pending[j].value, pending[j].w, accum, sh);
  rays.clear();
  pending.clear();
}

// Kollig-Keller compensation for one point and side. The light paths used min(G, b); the part
// they left out is  integral over surfaces y of  L(y -> p) (G - b)^+ B_k dA_y.  With
// dA_y = d^2 / cos_y dw and G = cos_y cos_p / d^2 this is  integral of L cos_p (1 - b/G)^+ B_k dw,
// so a cosine-distributed direction (pdf cos_p / pi) gives the estimate  pi L (1 - b/G)^+ B_k, and
// for a mirror vertex or a probe (G = cos_y / d^2, uniform directions, pdf 1 / (4 pi))
// 4 pi L (1 - b/G)^+ Y_k.
// G > b needs d < b^(-1/2) = clamp_radius, so the gather ray stops there, unless the scene has
// mirrors (below).
// Mirrors: the light paths never connect a mirror node (a delta BSDF), so the radiance that
// reaches p straight off a mirror y, L_r(y -> p) = Ks L(y, reflected direction), is in no
// connection at all. The integral over the sphere splits exactly into directions whose first hit
// is a mirror and the rest; the gather's direction strategy estimates the first part whole,
// pi L_r c / p_dir (4 pi L_r for an incident field) with weight 1 at any distance, continued
// through the mirror chain by estimate_reflected_radiance (which, after a delta bounce, counts an
// emitter it hits with weight 1). A mirror's own emission Le is not in that part: emitter points
// are connected like any node, so it is clamped and compensated as above.
// L = Le + L_reflected. A direction rarely finds a small emitter, so the Le part is sampled twice,
// by the direction and by a point on the emitters (as the light paths choose theirs), combined by
// the power heuristic (Veach 1997): without the second, the clamped part of the direct light of a
// lamp much smaller than the clamp radius would come back only through rare, huge hits.
void LocalEstimator::gather(uint32_t i, int side, Pcg32& rng, double scale, std::vector<double>& accum, std::vector<double>& sh,
                            BatchCounts& counts, const double* ud) const {
  const double eps = ctx_.tracer.epsilon();
  const bool mirror = pts_.kind[i] != SampleKind::Outgoing;  // mirror vertex or probe: incident field
  const Vec3 p = pts_.sample_position[i];
  const Vec3 n_side = side == 0 ? pts_.normal[i] : -pts_.normal[i];
  const double b = enclosed(i, side) ? 0.0 : clamp_b(i);
  // Density of the direction strategy, and the point's factor c(w) in G = cos_y c / d^2.
  auto dir_pdf = [&](const Vec3& w) { return mirror ? 1.0 / (4.0 * std::numbers::pi) : cosine_hemisphere_pdf(glm::dot(n_side, w)); };
  auto point_factor = [&](const Vec3& w) { return mirror ? 1.0 : std::max(0.0, glm::dot(n_side, w)); };
  auto origin_toward = [&](const Vec3& w) { return p + (glm::dot(pts_.normal[i], w) >= 0 ? eps : -eps) * pts_.normal[i]; };

  // Light strategy: for the Le part of the near field, and all of the sun's and the sky's.
  {
    const Pcg32::Draw3 u = rng.uniform3();
    const LightSample e = ctx_.lights.sample(p, u.u1, u.u2, u.u3);
    if (e.valid) {
      const Vec3& w = e.wi;
      const double c = point_factor(w);
      const double share = e.infinite ? 1.0 : clamped_share(e.cos_light * c / e.d2, b);
      if (c > 0 && share > 0) {
        ++counts.gather_rays;  // the light strategy's shadow ray, traced only where it can add something
        if (light_visible(ctx_, origin_toward(w), e)) {
          const double weight = e.delta ? 1.0 : power_heuristic(e.pdf, dir_pdf(w));
          counts.compensated_c0 += lobes_.deposit(i, side, e.li * (scale * c / e.pdf * weight * share), w, accum, sh);
        }
      }
    }
  }
  // Direction strategy.
  Vec3 dir;
  if (mirror) {
    double u1, u2;
    if (ud) u1 = ud[0], u2 = ud[1];
    else u1 = rng.uniform(), u2 = rng.uniform();  // in this order
    dir = sample_uniform_sphere(u1, u2);
  } else {
    const Pcg32::Draw2 u = ud ? Pcg32::Draw2{ud[0], ud[1]} : rng.uniform2();
    dir = Frame(n_side).to_world(sample_cosine_hemisphere(u.u1, u.u2));
  }
  const double pdf = dir_pdf(dir), c = point_factor(dir);
  if (!(pdf > 0) || !(c > 0)) return;
  Hit hit;
  ++counts.gather_rays;
  // Without mirrors or lights at infinity only the near field (d < clamp radius) can contribute;
  // with them, a mirror at any distance can, and so can the sky.
  const bool far = has_mirrors_ || ctx_.lights.has_infinite();
  const bool soft = balanced_ && std::isfinite(b) && std::isfinite(balance_k_[i]);  // the balance weights reach every distance
  const double reach = far || soft ? std::numeric_limits<double>::infinity() : 1.0 / std::sqrt(b);
  if (!ctx_.tracer.intersect(origin_toward(dir), dir, 0.0, reach, hit)) {
    // Left the scene: the sky and the sun's disk, which no connection carries (weight against the
    // light strategy above).
    if (ctx_.lights.has_infinite()) {
      const Vec3 le = ctx_.lights.escaped(dir);
      if (le.x > 0 || le.y > 0 || le.z > 0)
        counts.compensated_c0 +=
            lobes_.deposit(i, side, le * (scale * c / pdf * power_heuristic(pdf, ctx_.lights.pdf_escaped(dir))), dir, accum, sh);
    }
    return;
  }
  const SurfaceHit y = make_surface_hit(ctx_, hit, dir);
  const bool via_mirror = ctx_.scene.material_of(y.triangle).mirror;
  const Vec3 to_y = y.position - p;
  const double d2 = glm::dot(to_y, to_y);
  const double cos_y = std::abs(glm::dot(y.face_normal, dir));
  const double g = cos_y * c / d2;
  // (1 - b/G)^+: the share of this direction's kernel that the light paths' clamp left out.
  const double near = g > b ? 1.0 - b / g : 0.0;
  // The reflected part's share: the same, or with the balance weights' bound b'_y = min(b, b_y) at y (balance_b).
  double near_r = near;
  if (soft) {
    const double bs = std::min(b, balance_b(i, rho_at(y.triangle, y.facing_normal)));
    near_r = g > bs ? 1.0 - bs / g : 0.0;
  }
  if (!(near > 0) && !(near_r > 0) && !via_mirror) return;
  const Vec3 wo = -dir;
  Vec3 radiance(0.0);
  // The reflected part. Off a mirror no light-path node was ever connected to the point (a delta
  // BSDF cannot be), so all of it comes from here, with weight 1; off anything else the
  // connections carried the rest of it and the gather adds its share.
  if (via_mirror || near_r > 0) {
    RadianceEstimate est = estimate_reflected_radiance(ctx_, y, wo, rng);
    counts.gather_rays += est.rays;
    radiance += est.radiance * (via_mirror ? 1.0 : near_r);
  }
  // The emitted part. Emitter points (depth 0) are connected whatever their material, an
  // emissive mirror's too, so emission is clamped and compensated like any other node's, and the
  // emitter strategy above shares it (power heuristic).
  if (near > 0) {
    const Vec3 le = emitted_radiance(ctx_.scene, y, wo);
    if (le.x > 0 || le.y > 0 || le.z > 0) {
      radiance += le * (power_heuristic(pdf, ctx_.lights.pdf_hit(y.triangle, d2, cos_y)) * near);
    }
  }
  if (!(radiance.x > 0 || radiance.y > 0 || radiance.z > 0)) return;
  counts.compensated_c0 += lobes_.deposit(i, side, radiance * (scale * c / pdf), dir, accum, sh);
}

// Connection roulette. A connection of unoccluded band-0 value c (what it adds to C_0 if the
// shadow ray passes) traced with probability q = min(1, c / t) and weighted 1 / q has the same
// mean and an added variance of c^2 v (1/q - 1) <= c t v (v its visibility): the sum over a point's
// roulette-able connections adds at most t times what the point receives, per path. With
// t = kappa E (E the side's mean C_0 per path from the pilot), the added variance is at most kappa
// E^2 per path against the side's own variance, which the pilot measured as (e^2 n) E^2 per path
// (e its relative error after n paths): so kappa of the order of that relative variance per path
// (1 to 10 on the scenes measured, docs/PERFORMANCE.md) costs a fraction of the variance, and
// saves the shadow rays of every connection that carries little of the point's light: far,
// grazing, dim (deep in a path) or through a BSDF that sends little toward the point. The rule
// q proportional to c is the one that minimises variance per ray for a fixed total number of rays
// (Lagrange: d/dq [c^2 (1/q - 1) + lambda q] = 0 gives q = c / sqrt(lambda)). t is fixed before the
// kept batches (the pilot is thrown away), so they stay independent and unbiased. A side that
// received nothing in the pilot gets t = 0 (never rouletted: it may yet be lit).
void LocalEstimator::set_roulette_thresholds(const std::vector<double>& received_c0) {
  if (band0_weight_.empty())
    for (uint32_t i = 0; i < pts_.size(); ++i) band0_weight_.push_back(lobes_.band0_weight(i));
  roulette_.assign(2 * pts_.size(), 0.0f);
  for (size_t j = 0; j < roulette_.size() && j < received_c0.size(); ++j)
    if (received_c0[j] > 0) roulette_[j] = static_cast<float>(kernel_.connection_roulette * received_c0[j]);
}

// Unlit sides. Every reflecting vertex has two sides, and a connection goes to the side that faces
// the node. Where a surface is the outside of a closed solid or a wall with the void behind it, the
// other side can receive nothing, yet every node on that side of its plane costs it a shadow ray
// (from inside the solid: blocked at once) and its gathers trace paths inside the solid. Measured
// (2026-12-24): 44% of the connections' shadow rays of Dabrovic Sponza lit through its roof went to
// back sides, and 99.6% of those were blocked; 22% on the built-in box, 99.6% blocked.
// After the first pilot round, a side is taken as unlit if
//   - it received exactly nothing (no connection passed, no gather found light) while the point's
//     other side received some, and
//   - of 16 cosine-distributed directions about it (the first points of the 2D Sobol' sequence),
//     none meets the front of a triangle (its winding's side), and none leaves the scene where the
//     sun or a sky could light it through that opening: the inside of a closed solid, or a side
//     facing the void.
//     This keeps a side lit only rarely, for example the wall of a dark room seen through a door,
//     whose view holds other walls' fronts, at its full rate.
// Such a side then takes each connection with probability q (unlit_side_share) and weight 1 / q,
// and its gathers at q times the rate, weighted by their expected count (Wald's identity, as for the
// rounding of the rate below): unbiased for any q > 0 and whatever the test decides, since both
// are fixed before the batches that are kept. A side wrongly taken as unlit costs variance, at most
// 1 / q times what it had, never bias. The coin of point i for a node is frac(u + i phi), u one
// uniform number per node: uniform for every i, one draw per node instead of one per connection.
// On Sponza (200 light paths, one thread, side by side): 20.7 s to 16.8 s for the same paths,
// with estimated errors 107% and 90%; on the box and the conference room, 5% to 10% fewer rays.
// Off by default: the rule is not safe yet. Sponza lit through its roof (as loaded, --voxel 2,
// 60 s, one thread, against a 600 s reference over all 81,904 lit vertex sides): relative MSE
// 0.98 with every side (438 paths), 5.7 at 1/16 (624 paths). The pilot (32 paths there) finds
// nothing on many back sides that do receive light now and then, and the winding Sponza's model
// has does not tell the sides apart; each rare hit then weighs 16. The front sides alone gained
// (pairs of 60 s bakes: 4.96e-2 to 3.49e-2), which is how it was first judged.
bool LocalEstimator::sees_no_front(uint32_t i, int side) const {
  bool none = true;
  const uint32_t no_shift[2] = {0, 0};
  for_each_hemisphere_ray(i, side, no_shift, std::numeric_limits<double>::infinity(), [&](const Vec3& dir, const Hit* hit) {
    if (!hit) none = !ctx_.lights.has_infinite();                                       // the sky or the sun could light it
    else none = !(glm::dot(ctx_.scene.triangle_cross(hit->triangle), dir) < 0);          // a front face
    return none;
  });
  return none;
}

void LocalEstimator::set_side_shares(std::vector<float> shares) {
  if (shares.size() != 2 * pts_.size()) throw std::invalid_argument("set_side_shares: one share per point side (2 per point) expected");
  for (float q : shares)
    if (!(q > 0 && q <= 1)) throw std::invalid_argument("set_side_shares: every share must be in (0, 1]");
  unlit_decided_ = true;
  unlit_sides_ = size_t(std::count_if(shares.begin(), shares.end(), [](float q) { return q < 1; }));
  side_share_ = std::move(shares);
  if (unlit_sides_ == 0) side_share_.clear();
}

// Adaptive compensation, for probes (and vertices with boost_vertices). After each pilot
// (bake.cpp runs two), point i's relative error e_i is compared with the median e_med over the lit
// points of its kind (times vertex_boost_tail for vertices), and its gathers are multiplied by
//     m_i <- clamp(m_i (e_i / e_med)^a, 1, max_gather_boost)     (m_i = 1 before the first pilot).
// If the gathers carried all of a point's variance (relative variance ~ 1 / samples), a = 2 would
// bring every e_i down to e_med: it equalises the relative error. a = 1 (the default) is Neyman's
// allocation (Neyman 1934): minimising sum_i v_i / n_i at a fixed sum_i n_i gives n_i proportional
// to sqrt(v_i), that is to e_i at equal effort, the allocation of least mean relative MSE; it
// spends less on the worst points and keeps more of the time for the light paths. Measured on the
// built-in Cornell box (--max-edge 20 --voxel 50, 30 s, one thread; docs/PERFORMANCE.md): probes'
// relative MSE 2.5e-3 plain, 1.4e-3 at a = 1, 1.0e-3 at a = 2; the vertices', which share the time,
// 1.55e-3 plain, 1.61e-3 at a = 1, 2.0e-3 at a = 2.
// The second pilot, run under the first's allocation, corrects the first's noise, and gives a
// point that went over to gathers alone (below), whose variance per gather differs from the mixed
// estimate's, the effort it actually needs.
// That spends the effort where the light paths are weak: a probe in deep shadow, behind an
// occluder or in a near field sees few light-path nodes, each with a large weight, while a gather
// from the probe itself finds what lights it (next-event estimation, the emitter sampled too).
// From m_i >= kForwardBoost on, the point's connections are dropped (clamp b = 0, so that
// min(G, b) = 0 and the gathers' factor (1 - b/G)^+ = 1): it is estimated by its gathers alone, as
// a per-point path tracer would, and costs no more shadow rays.
// Vertices are left alone by default: there the connections are the efficient strategy (the same
// box, 30 s: with boost_vertices at a tail of 4 and a = 2, 512 vertices went over to gathers alone
// and the vertices' relative MSE rose from 1.6e-3 to 1.8e-3).
// Unbiased for any m_i: the allocation is fixed before the batches that are kept (bake.cpp throws
// the pilots' estimates away).
Adaptation LocalEstimator::adapt(const PilotSummary& pilot) {
  Adaptation a;
  if (kernel_.connection_roulette > 0) {
    set_roulette_thresholds(pilot.received_c0);
    for (float t : roulette_) a.roulette_sides += t > 0;
  }
  if (kernel_.unlit_side_share < 1 && !unlit_decided_) {
    // Decided after the first pilot round only, so that a second round (the probes') runs under it.
    unlit_decided_ = true;
    side_share_.assign(2 * pts_.size(), 1.0f);
    for (uint32_t i = 0; i < pts_.surface_count && 2 * size_t(i) + 1 < pilot.received_c0.size(); ++i) {
      if (pts_.sides[i] != 2) continue;
      const double* received = &pilot.received_c0[2 * size_t(i)];
      // The dark side of a lit point that sees no surface's front (above).
      for (int side = 0; side < 2; ++side)
        if (received[side] == 0 && received[1 - side] > 0 && sees_no_front(i, side)) {
          side_share_[2 * size_t(i) + side] = static_cast<float>(kernel_.unlit_side_share);
          ++unlit_sides_;
        }
    }
    if (unlit_sides_ == 0) side_share_.clear();
  }
  a.unlit_sides = unlit_sides_;
  if (!boosts_gathers()) return a;
  const size_t n = pts_.size();
  std::vector<float> boost(n, 1.0f);
  double sum = 0;  // over the adapted points
  size_t adapted = 0;
  // Vertices (when asked) and probes, each against the median of its own kind.
  if (kernel_.boost_vertices) adapted += boost_range(pilot.point_side_error, 0, pts_.surface_count, kernel_.vertex_boost_tail, boost, sum);
  adapted += boost_range(pilot.point_side_error, pts_.surface_count, n, 1.0, boost, sum);
  boost_ = std::move(boost);
  for (size_t i = 0; i < n; ++i)
    if (boost_[i] > 1) {
      ++a.boosted;
      if (gathers_only(i)) ++a.gathers_only;
    }
  a.mean_boost = adapted ? sum / double(adapted) : 1.0;
  if (a.boosted == 0) boost_.clear();
  update_balance();
  return a;
}

size_t LocalEstimator::boost_range(const std::vector<double>& point_side_error, size_t begin, size_t end, double tail,
                                   std::vector<float>& boost, double& sum) const {
  // A point's error is its worse side's (a probe has one).
  std::vector<double> e(end - begin, -1.0), lit;
  for (size_t i = begin; i < end; ++i) {
    for (int side = 0; side < pts_.sides[i]; ++side) e[i - begin] = std::max(e[i - begin], point_side_error[2 * i + side]);
    if (e[i - begin] > 0) lit.push_back(e[i - begin]);
  }
  if (lit.size() < 2) return 0;
  std::nth_element(lit.begin(), lit.begin() + lit.size() / 2, lit.end());
  const double median = tail * lit[lit.size() / 2];
  if (!(median > 0)) return 0;
  for (size_t i = begin; i < end; ++i) {
    if (e[i - begin] > 0) {
      const double r = e[i - begin] / median;
      boost[i] = static_cast<float>(
          std::clamp(gather_boost(uint32_t(i)) * std::pow(r, kernel_.gather_boost_exponent), 1.0, kernel_.max_gather_boost));
    }
    sum += boost[i];
  }
  return end - begin;
}

BatchCounts LocalEstimator::run_batch(uint64_t seed, uint64_t batch, uint32_t paths, std::vector<double>& accum) const {
  BatchCounts counts;
  Pcg32 rng(splitmix64(seed * 0x9E3779B97F4A7C15ULL + batch), batch);
  thread_local std::vector<ShadowRay> rays;
  thread_local std::vector<Pending> pending;
  thread_local std::vector<double> sh;
  rays.clear();
  pending.clear();
  sh.resize(sh_count(pts_.order));
  // The points that have not stopped (set_point_stops): the connections and gathers of the others
  // are not made, so they add exactly 0 to their slots in this batch.
  thread_local std::vector<uint32_t> active;
  const bool stops = !stop_.empty();
  if (stops) {
    active.clear();
    for (uint32_t i = first_point_; i < pts_.size(); ++i)
      if (batch < stop_[i]) active.push_back(i);
  }
  // Randomized QMC emission and first bounce (light_path.h).
  counts.path_rays += trace_batch_light_paths(ctx_, rng, seed, batch, paths, kernel_.sobol_light_paths, kernel_.sobol_bounces, [&](const PathNode& node) {
    ++counts.nodes;
    connect(node, stops ? &active : nullptr, rng, rays, pending, accum, sh, counts);
  });
  counts.paths += paths;
  flush(rays, pending, accum, sh, counts);
  // Gathers are averaged over their count; the caller divides the whole batch by `paths`.
  // Gathers carry the clamped near field and, where the scene has mirrors, all the light that
  // reaches a point straight off a mirror, and all of the sun's and the sky's direct light: then
  // they run even with the clamp or the compensation turned off (at least one per point and
  // batch), or that light would be lost.
  const bool far = has_mirrors_ || ctx_.lights.has_infinite();
  if (kernel_.gathers_per_path > 0 || far) {
    // Shared gather numbers (KernelParams::shared_gather_numbers). The g-th gather of side s of
    // every point takes the same numbers in a batch: the Sobol' directions' digital shift, the
    // uniform that rounds the gather count, and one stream per (g, s) for its light
    // sample and the path it traces on. Seen from one point nothing changes: its shift is uniform,
    // its count has mean `expected`, its stream is a fresh PCG32 stream, and all of them are drawn
    // anew for each batch, so its batch means stay independent and identically distributed with
    // the same mean; only the errors of different points become correlated, most where their
    // gathers run alike (the same normal, nearby): the smooth error of a wall instead of the
    // independent noise of each of its vertices, which the viewer draws as streaks along long,
    // thin triangles (the fans under Sponza's arches, docs/LEAVE-OUT.md).
    const bool shared = kernel_.shared_gather_numbers;
    uint32_t batch_shift[2] = {0, 0};
    double count_u = 0;
    uint64_t gather_seed = 0;
    if (shared) {
      batch_shift[0] = rng.next_u32(), batch_shift[1] = rng.next_u32();
      count_u = rng.uniform();
      gather_seed = (uint64_t(rng.next_u32()) << 32) | rng.next_u32();
    }
    for (uint32_t i = first_point_; i < pts_.size(); ++i) {
      if (stops && batch >= stop_[i]) continue;          // stopped: takes no part in this batch
      if (!gathers_at(i)) continue;  // no clamp and nothing far to carry, or nothing it receives can leave it
      // Expected gathers per side g = gathers_per_path * boost * paths (one per batch for mirrors
      // when the compensation is off). The count is g rounded at random, floor(g) plus one with
      // probability frac(g), and every gather weighs paths / g: by Wald's identity the sum keeps its
      // mean for any g, so a batch of one path of a large scene costs a quarter of a gather per
      // point, not one (rounding up to one per batch made the gathers 4x the asked rate there:
      // Sponza at --max-edge 0.5, 0.7 paths/s, spent 80% of its rays in gathers).
      double expected = gather_rate(i) * gather_boost(i) * paths;
      if (!(expected > 0)) expected = 1;
      const int gathers = shared ? rounded_count(expected, count_u) : random_count(expected, rng);
      const double scale = double(paths) / expected;
      for (int side = 0; side < pts_.sides[i]; ++side) {
        // An unlit side's gathers: expected count times its share, the weight divided by it.
        int side_gathers = gathers;
        double side_scale = scale;
        if (const double q = side_share(i, side); q < 1) {
          side_gathers = random_count(expected * q, rng);
          side_scale = double(paths) / (expected * q);
        } else if (const double m = near_boost(i, side); m > 1) {  // an enclosed side's multiplier (set_near_boosts)
          side_gathers = shared ? rounded_count(expected * m, count_u) : random_count(expected * m, rng);
          side_scale = double(paths) / (expected * m);
        }
        // The directions of a side's gathers in this batch: the first points of the 2D Sobol'
        // sequence (dimensions 0 and 1, a (0, 2)-sequence), each XORed with one random shift per
        // batch and side (a digital shift: every shifted point is uniform, so each gather is
        // distributed as with independent numbers and the mean stays unbiased, while together they
        // stay a prefix of a (0, 2)-sequence, a (0, m, 2)-net when there are 2^m of them: stratified
        // over the square, and so over the sphere or the hemisphere it maps to). Batches keep
        // independent shifts, so their means still measure the error. Measured on the built-in
        // box (--voxel 50, 2048 paths in batches of 32, pairs of seeds): the probes' relative MSE
        // 1.73e-3 to 1.30e-3, and 1.78e-3 to 1.33e-3 in a second run, at no cost; the vertices'
        // within noise (docs/bench-variance-parts.md). --gather-directions independent turns it off.
        uint32_t shift[2] = {batch_shift[0], batch_shift[1]};
        if (kernel_.stratified_gathers && !shared) shift[0] = rng.next_u32(), shift[1] = rng.next_u32();
        for (int g = 0; g < side_gathers; ++g) {
          // Each (g, side) its own well-mixed seed: PCG32 streams that share a seed and differ only
          // in their increment are correlated with one another.
          const uint64_t key = 2 * uint64_t(g) + uint64_t(side);
          Pcg32 own(splitmix64(gather_seed + 0x9E3779B97F4A7C15ULL * (key + 1)), key);
          Pcg32& grng = shared ? own : rng;
          if (!kernel_.stratified_gathers) {
            gather(i, side, grng, side_scale, accum, sh, counts);
            continue;
          }
          const double ud[2] = {double(sobol_u32(uint64_t(g), 0) ^ shift[0]) * 0x1p-32, double(sobol_u32(uint64_t(g), 1) ^ shift[1]) * 0x1p-32};
          gather(i, side, grng, side_scale, accum, sh, counts, ud);
        }
      }
    }
  }
  const double inv = 1.0 / paths;
  for (double& v : accum) v *= inv;
  counts.connected_c0 *= inv;
  counts.compensated_c0 *= inv;
  return counts;
}

}  // namespace shbake
