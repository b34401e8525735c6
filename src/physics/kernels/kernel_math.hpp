// Compile-time arithmetic behind the SPH kernels: integer powers, sqrt and exp usable in
// constant expressions, exact moments of piecewise polynomials, unit-ball measures.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <type_traits>

namespace kestrel::kernel_math {

// x^N for a non-negative integer N known at compile time: a chain of multiplications, so the
// hot path never calls std::pow.
template <int N>
constexpr double ipow(double x) {
  static_assert(N >= 0, "ipow takes a non-negative exponent");
  if constexpr (N == 0) {
    return 1.0;
  } else if constexpr (N % 2 == 0) {
    const double half = ipow<N / 2>(x);
    return half * half;
  } else {
    return x * ipow<N - 1>(x);
  }
}

// x^n for a run-time n >= 0, by n multiplications: for small n (moments, normalisations, and
// the dimension in the ghost's step on h).
constexpr double ipow(double x, int n) {
  double result = 1.0;
  for (int i = 0; i < n; ++i) result *= x;
  return result;
}

constexpr double factorial(int n) {
  double result = 1.0;
  for (int i = 2; i <= n; ++i) result *= i;
  return result;
}

// sqrt(x) for x >= 0 in a constant expression (Newton's iteration from a power-of-two start,
// stopped when it stops changing); at run time it defers to std::sqrt.
constexpr double constexpr_sqrt(double x) {
  if (!std::is_constant_evaluated()) return std::sqrt(x);
  if (x <= 0.0) return 0.0;
  double y = 1.0;
  while (y * y > 4.0 * x) y *= 0.5;
  while (y * y < 0.25 * x) y *= 2.0;
  for (int i = 0; i < 200; ++i) {
    const double next = 0.5 * (y + x / y);
    if (next == y) break;
    y = next;
  }
  return y;
}

// exp(x) in a constant expression: x = k ln2 + r with |r| <= ln2/2, Taylor series of e^r to
// round-off, times 2^k. Accurate to a few ulp, which is all the kernel constants need; at run
// time it defers to std::exp.
constexpr double constexpr_exp(double x) {
  if (!std::is_constant_evaluated()) return std::exp(x);
  if (x < -700.0) return 0.0;
  const double ln2 = std::numbers::ln2;
  const double kd = x / ln2;
  const int k = static_cast<int>(kd < 0.0 ? kd - 0.5 : kd + 0.5);
  const double r = x - k * ln2;
  double term = 1.0;
  double sum = 1.0;
  for (int n = 1; n < 40; ++n) {
    term *= r / n;
    sum += term;
    if (term < 1e-18 * sum && term > -1e-18 * sum) break;
  }
  double scale = 1.0;
  const double base = k < 0 ? 0.5 : 2.0;
  for (int i = 0; i < (k < 0 ? -k : k); ++i) scale *= base;
  return sum * scale;
}

// exp(x) - 1 without cancellation for small |x| (Taylor series there); run time: std::expm1.
constexpr double constexpr_expm1(double x) {
  if (!std::is_constant_evaluated()) return std::expm1(x);
  if (x > 0.5 || x < -0.5) return constexpr_exp(x) - 1.0;
  double term = x;
  double sum = x;
  for (int n = 2; n < 40; ++n) {
    term *= x / n;
    sum += term;
    if (term < 1e-18 * (sum < 0.0 ? -sum : sum) && term > -1e-18 * (sum < 0.0 ? -sum : sum)) {
      break;
    }
  }
  return sum;
}

// Surface of the unit sphere S_nu and volume of the unit ball V_nu in nu = 1, 2, 3 dimensions.
constexpr double unit_sphere_surface(int dim) {
  return dim == 1 ? 2.0 : dim == 2 ? 2.0 * std::numbers::pi : 4.0 * std::numbers::pi;
}
constexpr double unit_ball_volume(int dim) {
  return dim == 1 ? 2.0 : dim == 2 ? std::numbers::pi : 4.0 * std::numbers::pi / 3.0;
}

// One term a (b - u)_+^n u^j of a kernel's w(u), 0 < b <= 1. Every piecewise-polynomial kernel
// here is a short sum of such terms: the B-splines as truncated powers (Schoenberg 1946), the
// Wendland functions with b = 1.
struct TruncatedPowerTerm {
  double a;
  double b;
  int n;
  int j;
};

// Exact moment int_0^1 u^k w(u) du of w = sum of terms, using
// int_0^b (b - u)^n u^m du = b^(n+m+1) n! m! / (n+m+1)!  (the Beta function).
template <std::size_t N>
constexpr double moment(const std::array<TruncatedPowerTerm, N>& terms, int k) {
  double sum = 0.0;
  for (const TruncatedPowerTerm& t : terms) {
    const int m = t.j + k;
    sum += t.a * ipow(t.b, t.n + m + 1) * factorial(t.n) * factorial(m) / factorial(t.n + m + 1);
  }
  return sum;
}

// The dimensionless numbers of a kernel w(u) on [0, 1] in nu dimensions, from its moments
// M_k = int_0^1 u^k w(u) du:
//   C_nu = 1 / (S_nu M_{nu-1})                 so that int W d^nu r = 1,
//   sigma^2 / H^2 = M_{nu+1} / (nu M_{nu-1})   (sigma^2 = (1/nu) int r^2 W d^nu r),
//   gamma = H / h = H / (2 sigma) = (1/2) sqrt(nu M_{nu-1} / M_{nu+1})
// (Dehnen & Aly 2012, Table 1).
constexpr double normalisation_from_moments(int dim, double m_dim_minus_1) {
  return 1.0 / (unit_sphere_surface(dim) * m_dim_minus_1);
}
constexpr double gamma_from_moments(int dim, double m_dim_minus_1, double m_dim_plus_1) {
  return 0.5 * kernel_math::constexpr_sqrt(dim * m_dim_minus_1 / m_dim_plus_1);
}

// Gaussian moments G_k(a) = int_0^1 u^k exp(-a u^2) du. With t = u^2 this is
// (1/2) a^(-s) gamma_lower(s, a), s = (k+1)/2, and the series
// gamma_lower(s, a) = a^s e^(-a) sum_n a^n / (s (s+1) ... (s+n))  (Abramowitz & Stegun 6.5.29)
// has positive terms only, so it sums to round-off without cancellation.
constexpr double gaussian_moment(int k, double a) {
  const double s = 0.5 * (k + 1);
  double term = 1.0 / s;
  double sum = term;
  for (int n = 1; n < 400; ++n) {
    term *= a / (s + n);
    sum += term;
    if (term < 1e-18 * sum) break;
  }
  return 0.5 * kernel_math::constexpr_exp(-a) * sum;
}

// Moments of the truncated, edge-subtracted Gaussian w(u) = exp(-a u^2) - exp(-a).
constexpr double shifted_gaussian_moment(int k, double a) {
  return gaussian_moment(k, a) - kernel_math::constexpr_exp(-a) / (k + 1);
}

// The exponent a = H^2 / (2 sigma_G^2) of the parent Gaussian for which the truncated,
// edge-subtracted kernel has standard deviation sigma = H / support_in_sigmas. sigma/H falls
// monotonically as a grows, so bisection finds it to the last bit.
constexpr double gaussian_exponent_for_support(int dim, double support_in_sigmas) {
  const double target = 1.0 / (support_in_sigmas * support_in_sigmas);  // (sigma/H)^2
  auto variance = [dim](double a) {
    return shifted_gaussian_moment(dim + 1, a) / (dim * shifted_gaussian_moment(dim - 1, a));
  };
  double lo = 1e-3;  // wide parent: the kernel tends to 1 - u^2, whose sigma/H exceeds 1/3
  double hi = 50.0;  // narrow parent: sigma/H ~ 1/sqrt(2a) < 1/3
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid == lo || mid == hi) break;
    if (variance(mid) > target) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

}  // namespace kestrel::kernel_math
