// Softened Newtonian gravity between two particles: the potential of a point mass smoothed with
// the cubic-spline (M4) kernel, exactly Newtonian beyond the kernel's support H (Hernquist &
// Katz 1989; the form used by GADGET-2, Springel 2005, eq. 4). The support is H = 2.8 eps,
// with eps the Plummer-equivalent softening: the potential at r = 0 is -G m / eps, as for a
// Plummer sphere of scale eps. A pair uses the larger of the two supports, so the pair force
// is antisymmetric and momentum is conserved.
//
// With u = r / H:
//   phi(r) = (G m / H) W(u),
//     W = 16/3 u^2 - 48/5 u^4 + 32/5 u^5 - 14/5                                    u < 1/2
//     W = 1/(15 u) + 32/3 u^2 - 16 u^3 + 48/5 u^4 - 32/15 u^5 - 16/5          1/2 <= u < 1
//     W = -1/u                                                                   u >= 1
//   a = -(G m / H^3) g(u) (x_i - x_j),  g = W'(u) / u  (= 1/u^3 for u >= 1).
#pragma once

#include <cmath>

namespace kestrel::gravity {

inline constexpr double plummer_to_support = 2.8;  // H = 2.8 eps

struct PairField {
  double potential_per_Gm;  // phi / (G m)
  double force_factor;      // a = -G m force_factor (x_i - x_j)
};

// The field of unit mass at distance r (r2 = r^2) for a kernel support H (H = 0: Newtonian).
// r must be > 0 unless H > 0.
inline PairField softened_pair_field(double r2, double H) {
  if (r2 >= H * H) {
    const double inv_r = 1.0 / std::sqrt(r2);
    return {-inv_r, inv_r * inv_r * inv_r};
  }
  const double inv_H = 1.0 / H;
  const double u = std::sqrt(r2) * inv_H;
  const double u2 = u * u;
  double W, g;
  if (u < 0.5) {
    W = 16.0 / 3.0 * u2 - 48.0 / 5.0 * u2 * u2 + 32.0 / 5.0 * u2 * u2 * u - 14.0 / 5.0;
    g = 32.0 / 3.0 - 192.0 / 5.0 * u2 + 32.0 * u2 * u;
  } else {
    const double u3 = u2 * u;
    W = 1.0 / (15.0 * u) + 32.0 / 3.0 * u2 - 16.0 * u3 + 48.0 / 5.0 * u2 * u2 -
        32.0 / 15.0 * u3 * u2 - 16.0 / 5.0;
    g = -1.0 / (15.0 * u3) + 64.0 / 3.0 - 48.0 * u + 192.0 / 5.0 * u2 - 32.0 / 3.0 * u3;
  }
  return {W * inv_H, g * inv_H * inv_H * inv_H};
}

}  // namespace kestrel::gravity
