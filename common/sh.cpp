// Real spherical harmonics: the recurrence evaluation and the zonal lobe factors. See sh.h.
#include "sh.h"

#include <algorithm>
#include <stdexcept>

namespace shbake {

namespace {

/// The constant factors of the normalised associated Legendre recurrence below, for every (l, m) up to
/// kMaxShOrder, worked out once. Each is the same double expression the recurrence would evaluate
/// (so sh_eval's values are unchanged, bit for bit); a deposit evaluates the basis for every
/// connection, and these square roots were most of its cost.
struct LegendreFactors {
  double pmm_step[kMaxShOrder + 1];   // pbar_mm / pbar_{m-1,m-1} = sqrt((2m + 1) / 2m), m >= 1
  double first[kMaxShOrder + 1];      // pbar_{m+1,m} / (z pbar_mm) = sqrt(2m + 3)
  double a[sh_count(kMaxShOrder)];    // at sh_index(l, m), l >= m + 2: sqrt((4 l^2 - 1) / (l^2 - m^2))
  double b[sh_count(kMaxShOrder)];    // and sqrt(((l-1)^2 - m^2) / (4 (l-1)^2 - 1))
  LegendreFactors() {
    for (int m = 0; m <= kMaxShOrder; ++m) {
      pmm_step[m] = m > 0 ? std::sqrt((2.0 * m + 1.0) / (2.0 * m)) : 1.0;
      first[m] = std::sqrt(2.0 * m + 3.0);
      for (int l = m + 2; l <= kMaxShOrder; ++l) {
        const double l2 = double(l) * l, m2 = double(m) * m, lm1 = double(l - 1);
        a[sh_index(l, m)] = std::sqrt((4.0 * l2 - 1.0) / (l2 - m2));
        b[sh_index(l, m)] = std::sqrt((lm1 * lm1 - m2) / (4.0 * lm1 * lm1 - 1.0));
      }
    }
  }
};

const LegendreFactors& legendre_factors() {
  static const LegendreFactors f;
  return f;
}

}  // namespace

/// The recurrence for one order; `Order` >= 0 fixes it at compile time (the loops unroll), -1 takes
/// `order` at run time. The same operations in the same order either way.
template <int Order>
inline void sh_eval_order(int order, double x, double y, double z, double* out) {
  if constexpr (Order >= 0) order = Order;
  constexpr double kSqrt2 = std::numbers::sqrt2;
  const LegendreFactors& f = legendre_factors();
  // Real and imaginary parts of (x + i y)^m, built up as m grows.
  double cm = 1.0, sm = 0.0;
  double pmm = 0.5 / std::sqrt(std::numbers::pi);  // pbar_00
  for (int m = 0; m <= order; ++m) {
    if (m > 0) {
      pmm *= f.pmm_step[m];
      const double c = cm * x - sm * y;
      const double s = cm * y + sm * x;
      cm = c;
      sm = s;
    }
    // Column m of the Legendre table, l = m .. order.
    double p_lm2 = 0.0;  // pbar_{l-2,m}
    double p_lm1 = pmm;  // pbar_{l-1,m}
    for (int l = m; l <= order; ++l) {
      double p;
      if (l == m) {
        p = pmm;
      } else if (l == m + 1) {
        p = f.first[m] * z * pmm;
      } else {
        p = f.a[sh_index(l, m)] * (z * p_lm1 - f.b[sh_index(l, m)] * p_lm2);
      }
      if (l > m) {
        p_lm2 = p_lm1;
        p_lm1 = p;
      }
      if (m == 0) {
        out[sh_index(l, 0)] = p;
      } else {
        out[sh_index(l, m)] = kSqrt2 * p * cm;
        out[sh_index(l, -m)] = kSqrt2 * p * sm;
      }
    }
  }
}

void sh_eval(int order, double x, double y, double z, std::span<double> out) {
  if (order < 0 || order > kMaxShOrder) throw std::invalid_argument("sh_eval: order out of range");
  if (out.size() < static_cast<size_t>(sh_count(order))) throw std::invalid_argument("sh_eval: output too small");
  switch (order) {
    case 0: return sh_eval_order<0>(order, x, y, z, out.data());
    case 1: return sh_eval_order<1>(order, x, y, z, out.data());
    case 2: return sh_eval_order<2>(order, x, y, z, out.data());
    case 3: return sh_eval_order<3>(order, x, y, z, out.data());
    case 4: return sh_eval_order<4>(order, x, y, z, out.data());
    default: return sh_eval_order<-1>(order, x, y, z, out.data());
  }
}

std::vector<double> sh_eval(int order, double x, double y, double z) {
  std::vector<double> out(sh_count(order));
  sh_eval(order, x, y, z, out);
  return out;
}

std::vector<double> cosine_power_lobe_factors(double n, int order) {
  std::vector<double> a(order + 1, 0.0);
  if (order >= 0) a[0] = 1.0;
  if (order >= 1) a[1] = (n + 1.0) / (n + 2.0);
  for (int l = 2; l <= order; ++l) a[l] = a[l - 2] * (n - l + 2.0) / (n + l + 1.0);
  return a;
}

int even_bands_above(const std::vector<double>& a) {
  const int last = static_cast<int>(a.size()) - 1;
  for (int d = 2; d < last; d += 2) {
    bool odd_zero = true;
    for (int l = d + 1; l <= last && odd_zero; l += 2) odd_zero = a[size_t(l)] == 0.0;
    if (odd_zero) return d;
  }
  return std::max(last, 0);
}

std::vector<double> clamped_cosine_factors(int order) {
  // max(0, t) = (2 pi / 2) * h(t) with n = 1: 2 pi integral max(0,t) P_l = pi * a_l(1).
  std::vector<double> a = cosine_power_lobe_factors(1.0, order);
  for (double& v : a) v *= std::numbers::pi;
  return a;
}

double phong_truncation_error(double n, int order) {
  const std::vector<double> a = cosine_power_lobe_factors(n, order);
  const long double pi = std::numbers::pi_v<long double>;
  long double kept = 0;
  for (int l = 0; l <= order; ++l) {
    const long double g = (n + 2.0L) / (n + 1.0L) * a[size_t(l)];
    kept += g * g * (2 * l + 1) / (4 * pi);
  }
  const long double c = (n + 2.0L) / (2 * pi);
  const long double exact = 2 * pi * c * c / (2 * n + 1);
  return double(std::sqrt(std::max(0.0L, 1.0L - kept / exact)));
}

int phong_bands_needed(double n, int max_order, double tolerance) {
  // The error falls with the order (each band adds energy), so the first order under the
  // tolerance is the answer; the loop is at most max_order + 1 closed-form sums.
  for (int order = 0; order < max_order; ++order)
    if (phong_truncation_error(std::max(n, 0.0), order) <= tolerance) return order;
  return max_order;
}

}  // namespace shbake
