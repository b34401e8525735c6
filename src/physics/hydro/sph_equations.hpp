// The SPH equations as pure functions of one or two particles' data (Price 2012, "Smoothed
// particle hydrodynamics and magnetohydrodynamics", J. Comput. Phys. 231, 759; Springel &
// Hernquist 2002, MNRAS 333, 649; Monaghan 1992, ARA&A 30, 543). Equations in docs/physics.md.
// Each pair function is one-sided: it returns what particle j adds to particle i. The
// symmetric force on j follows from the same call with i and j swapped (tests check it).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "physics/kernels/kernels.hpp"

namespace kestrel {

// x_i - x_j (with the periodic shift applied to x_j) and its square.
struct PairSeparation {
  double dx, dy, dz, r2;
};

// v_i - v_j (predicted velocities).
struct RelativeVelocity {
  double dvx, dvy, dvz;
};

// --- Density (Price 2012 eqs. 10, 27; Springel & Hernquist 2002 eqs. 5-8) -------------------

struct DensityIncrement {
  double rho = 0;       // m_j W_ij(h_i)
  double drho_dh = 0;   // m_j dW_ij(h_i)/dh_i
  double div_sum = 0;   // m_j v_ij . x_ij (dW/dr)/r     -> velocity divergence
  double curl_x = 0, curl_y = 0, curl_z = 0;  // m_j (v_ij x x_ij) (dW/dr)/r -> curl
  double count = 0;     // 1 inside the support
};

// The density sums of one pair from the kernel's values at r (k = kernel_values<K>(r, h_i)).
constexpr DensityIncrement density_pair_from_kernel(const PairSeparation& s,
                                                    const KernelValues& k, double r,
                                                    double H_i_squared, double m_j,
                                                    const RelativeVelocity& v) {
  const bool inside = s.r2 < H_i_squared;
  const double f = r > 0.0 ? k.dW_dr / r : 0.0;
  const double mf = m_j * f;
  DensityIncrement d;
  d.rho = m_j * k.W;
  d.drho_dh = m_j * k.dW_dh;
  d.div_sum = mf * (v.dvx * s.dx + v.dvy * s.dy + v.dvz * s.dz);
  d.curl_x = mf * (v.dvy * s.dz - v.dvz * s.dy);
  d.curl_y = mf * (v.dvz * s.dx - v.dvx * s.dz);
  d.curl_z = mf * (v.dvx * s.dy - v.dvy * s.dx);
  d.count = inside ? 1.0 : 0.0;
  return d;
}

template <SphKernel K>
constexpr DensityIncrement density_pair(const PairSeparation& s, const KernelScale<K>& scale_i,
                                        double H_i_squared, double m_j,
                                        const RelativeVelocity& v) {
  const double r = std::sqrt(s.r2);
  return density_pair_from_kernel(s, kernel_values<K>(r, scale_i), r, H_i_squared, m_j, v);
}

inline void accumulate(DensityIncrement& sum, const DensityIncrement& d) {
  sum.rho += d.rho;
  sum.drho_dh += d.drho_dh;
  sum.div_sum += d.div_sum;
  sum.curl_x += d.curl_x;
  sum.curl_y += d.curl_y;
  sum.curl_z += d.curl_z;
  sum.count += d.count;
}

// Omega_i = 1 - (dh/drho) sum_j m_j dW_ij/dh, with h = eta (m/rho)^(1/nu) so
// dh/drho = -h / (nu rho) (Springel & Hernquist 2002 eq. 8; Price 2012 eq. 28).
inline double grad_h_factor(double h, double rho, double drho_dh, int dimension) {
  return 1.0 + h * drho_dh / (dimension * rho);
}

// (div v)_i = -1/(Omega_i rho_i) sum_j m_j v_ij . grad_i W_ij(h_i)  (Price 2012 eq. 101
// with the grad-h correction).
inline double velocity_divergence(const DensityIncrement& sum, double rho, double omega) {
  return -sum.div_sum / (omega * rho);
}
inline double velocity_curl(const DensityIncrement& sum, double rho, double omega) {
  return std::sqrt(sum.curl_x * sum.curl_x + sum.curl_y * sum.curl_y +
                   sum.curl_z * sum.curl_z) /
         (omega * rho);
}

// The change of ln h over a time tau after a particle's density loop, the Newton iteration's
// start there: its volume's change, d ln h/dt = (div v)/nu (rho ~ h^-nu, d ln rho/dt =
// -div v), with div v changing at div_v_rate (measured between its last two density loops).
// The second-order term is held to at most log_max_volume_change (ln V), as much as the time
// step lets the first-order one be: a rate measured over a short step must not send the
// guess of a long one far off (the Newton steps are limited to a factor 2 each).
inline double drifted_log_h_change(double div_v, double div_v_rate, double tau, int nu,
                                   double log_max_volume_change) {
  const double second = std::clamp(0.5 * div_v_rate * tau * tau, -log_max_volume_change,
                                   log_max_volume_change);
  return (div_v * tau + second) / nu;
}

// One Newton-Raphson step on G(ln h) = ln rho(h) - ln(m (eta/h)^nu) = 0 (rho from the
// summation, m (eta/h)^nu the density that h = eta (m/rho)^(1/nu) asks for), limited to a
// factor of 2. In ln h the target term is linear, so only rho(h)'s own curvature is left:
// for a nearly uniform density one step lands on the root, where the same step on
// F = rho - m (eta/h)^nu leaves an error of about (nu + 1) (dh/h)^2 and the ghost a further
// density loop (measured: docs/performance.md, "Individual time steps").
inline double newton_smoothing_length(double h, double rho, double drho_dh, double m,
                                      double eta, int dimension) {
  // (eta/h)^nu by multiplication: std::pow was 1 % of the 64^3 Sedov blast's profile
  // (docs/performance.md, 2026-12-23).
  const double target = m * kernel_math::ipow(eta / h, dimension);
  const double G = std::log(rho / target);
  const double dG = h * drho_dh / rho + dimension;  // dG / d ln h
  // dG <= 0: rho falls faster than h^-nu (an isolated particle); step by 2 towards the root.
  double h_new = dG > 0.0 ? h * std::exp(-G / dG) : (G < 0.0 ? 2.0 * h : 0.5 * h);
  if (!(h_new > 0.5 * h)) h_new = 0.5 * h;  // also catches NaN
  if (h_new > 2.0 * h) h_new = 2.0 * h;
  return h_new;
}

// Balsara (1995) switch f = |div v| / (|div v| + |curl v| + 1e-4 c/h).
inline double balsara_switch(double div_v, double curl_v, double c, double h) {
  const double a = std::abs(div_v);
  return a / (a + curl_v + 1e-4 * c / h);
}

// --- Forces (Price 2012 eqs. 61-63 with Monaghan 1992 artificial viscosity) ----------------

// What a particle brings to its force interactions.
template <SphKernel K>
struct ForceParticle {
  KernelScale<K> scale;
  double H_squared;         // support radius squared
  double h_visc;            // smoothing length in the classic (Monaghan) sense: H/2
  double P_over_omega_rho2; // P / (Omega rho^2)
  double rho, c, balsara;
};

template <SphKernel K>
constexpr ForceParticle<K> force_particle(double h, double rho, double P, double omega,
                                          double c, double balsara) {
  const double H = K::gamma * h;
  return {KernelScale<K>::from_h(h), H * H, 0.5 * H, P / (omega * rho * rho), rho, c, balsara};
}

struct ViscosityParameters {
  double alpha = 1.0;  // Monaghan (1992) alpha
  double beta = 2.0;   // Monaghan (1992) beta
};

struct ForceIncrement {
  double ax = 0, ay = 0, az = 0;  // acceleration of i
  double du_dt = 0;               // d u_i / d t
  double v_sig = 0;               // signal velocity of the pair (0 outside both supports)
  double count = 0;               // 1 inside either support (an interaction)
  // XSPH (Monaghan 1989): sum_j m_j / rhobar (v_j - v_i) Wbar, the velocity correction per
  // unit epsilon.
  double xsph_x = 0, xsph_y = 0, xsph_z = 0;
};

// What j adds to i:
//   dv_i/dt = -sum_j m_j [ P_i/(Omega_i rho_i^2) grad_i W_ij(h_i)
//                          + P_j/(Omega_j rho_j^2) grad_i W_ij(h_j) + Pi_ij grad_i Wbar_ij ],
//   du_i/dt =  sum_j m_j [ P_i/(Omega_i rho_i^2) v_ij . grad_i W_ij(h_i)
//                          + 1/2 Pi_ij v_ij . grad_i Wbar_ij ],
// Wbar = (W(h_i) + W(h_j))/2, and Monaghan's (1992, eq. 4.2) viscosity
//   Pi_ij = (-alpha cbar mu_ij + beta mu_ij^2) / rhobar * (f_i + f_j)/2  for v_ij . x_ij < 0,
//   mu_ij = hbar v_ij . x_ij / (r^2 + 0.01 hbar^2),
// with the Balsara factors f. The signal velocity c_i + c_j - 3 min(0, v_ij . x_ij / r)
// (Monaghan 1997) sets the time step.
// With `with_xsph` the XSPH velocity correction is summed too (only when SPH:xsph_epsilon > 0,
// so a scene without XSPH pays nothing for it).
// What every force pair function needs of the kernels at r = |x_ij|.
struct ForcePairKernels {
  bool inside;  // r inside either support
  double r_inv, v_dot_x;
  double W_i, dW_i, W_j, dW_j;  // W and dW/dr at h_i and h_j
};

template <SphKernel K>
constexpr ForcePairKernels force_pair_kernels(const PairSeparation& s, const ForceParticle<K>& i,
                                              const ForceParticle<K>& j,
                                              const RelativeVelocity& v) {
  ForcePairKernels k{};
  k.inside = s.r2 < std::max(i.H_squared, j.H_squared);
  const double r = std::sqrt(s.r2);
  kernel_value_and_derivative<K>(r, i.scale, k.W_i, k.dW_i);
  kernel_value_and_derivative<K>(r, j.scale, k.W_j, k.dW_j);
  k.r_inv = r > 0.0 ? 1.0 / r : 0.0;
  k.v_dot_x = v.dvx * s.dx + v.dvy * s.dy + v.dvz * s.dz;
  return k;
}

// The pressure force with grad-h terms, a viscosity Pi_ij on grad Wbar, the adiabatic and
// viscous du/dt, the signal velocity and (with_xsph) the XSPH sum of one pair.
template <SphKernel K, bool with_xsph>
constexpr ForceIncrement assemble_force_pair(const PairSeparation& s, const ForcePairKernels& k,
                                             const ForceParticle<K>& i,
                                             const ForceParticle<K>& j, double m_j,
                                             const RelativeVelocity& v, double Pi,
                                             double v_sig, double rho_bar) {
  const double dW_bar = 0.5 * (k.dW_i + k.dW_j);
  const double a_scalar =
      -m_j * (i.P_over_omega_rho2 * k.dW_i + j.P_over_omega_rho2 * k.dW_j + Pi * dW_bar) *
      k.r_inv;
  ForceIncrement f;
  f.ax = a_scalar * s.dx;
  f.ay = a_scalar * s.dy;
  f.az = a_scalar * s.dz;
  f.du_dt = m_j * (i.P_over_omega_rho2 * k.dW_i + 0.5 * Pi * dW_bar) * k.v_dot_x * k.r_inv;
  f.v_sig = k.inside ? v_sig : 0.0;
  f.count = k.inside ? 1.0 : 0.0;
  if constexpr (with_xsph) {
    const double xsph = -m_j / rho_bar * 0.5 * (k.W_i + k.W_j);  // v_ji = -v_ij
    f.xsph_x = xsph * v.dvx;
    f.xsph_y = xsph * v.dvy;
    f.xsph_z = xsph * v.dvz;
  }
  return f;
}

template <SphKernel K, bool with_xsph = false>
constexpr ForceIncrement force_pair(const PairSeparation& s, const ForceParticle<K>& i,
                                    const ForceParticle<K>& j, double m_j,
                                    const RelativeVelocity& v,
                                    const ViscosityParameters& visc) {
  const ForcePairKernels k = force_pair_kernels<K>(s, i, j, v);
  const double h_bar = 0.5 * (i.h_visc + j.h_visc);
  const double mu =
      k.v_dot_x < 0.0 ? h_bar * k.v_dot_x / (s.r2 + 0.01 * h_bar * h_bar) : 0.0;
  const double c_bar = 0.5 * (i.c + j.c);
  const double rho_bar = 0.5 * (i.rho + j.rho);
  const double Pi = (-visc.alpha * c_bar * mu + visc.beta * mu * mu) / rho_bar * 0.5 *
                    (i.balsara + j.balsara);
  const double approach = std::min(0.0, k.v_dot_x * k.r_inv);
  return assemble_force_pair<K, with_xsph>(s, k, i, j, m_j, v, Pi, i.c + j.c - 3.0 * approach,
                                           rho_bar);
}

inline void accumulate(ForceIncrement& sum, const ForceIncrement& f) {
  sum.ax += f.ax;
  sum.ay += f.ay;
  sum.az += f.az;
  sum.du_dt += f.du_dt;
  sum.v_sig = std::max(sum.v_sig, f.v_sig);
  sum.count += f.count;
  sum.xsph_x += f.xsph_x;
  sum.xsph_y += f.xsph_y;
  sum.xsph_z += f.xsph_z;
}

// --- SPHENIX dissipation (Borrow et al. 2022, MNRAS 511, 2367, section 2) -------------------
// Viscosity with a per-particle alpha and artificial conduction with a per-particle alpha_D.
// The pressure force and the adiabatic du/dt are those of force_pair above.

// What a particle brings to the SPHENIX force interactions on top of ForceParticle.
struct DissipationParticle {
  double alpha_visc;  // viscosity alpha (with the Balsara factor applied separately)
  double alpha_diff;  // conduction alpha_D
  double u;           // predicted internal energy
  double P;           // pressure
};

struct SphenixForceIncrement {
  ForceIncrement force;
  double alpha_visc_max = 0;  // largest viscosity alpha among the neighbours (itself included)
};

// What j adds to i. With w_ij = min(0, v_ij . x_ij / r) (approach speed, <= 0),
//   v_sig,ij = c_i + c_j - beta w_ij                                 (Monaghan 1997; beta = 3)
//   Pi_ij = -(1/2) alphabar_ij Bbar_ij v_sig,ij w_ij / rhobar_ij      (Borrow et al. 2022)
// with alphabar, Bbar (Balsara factors) and rhobar pair means;
//   dv_i/dt = -sum_j m_j [pressure terms as in force_pair + Pi_ij grad_i Wbar_ij],
//   du_i/dt =  sum_j m_j [P_i/(Omega_i rho_i^2) v_ij . grad_i W_ij(h_i)
//                          + 1/2 Pi_ij v_ij . grad_i Wbar_ij] + du_i/dt|_D,
// and the conduction term (Price 2008, J. Comput. Phys. 227, 10040; as in Borrow et al. 2022)
//   du_i/dt|_D = sum_j m_j alpha_D,ij v_D,ij (u_i - u_j) (W'(r, h_i)/rho_i + W'(r, h_j)/rho_j),
//   v_D,ij = (1/2) (sqrt(2 |P_i - P_j| / (rho_i + rho_j)) + |v_ij . x_ij| / r),
//   alpha_D,ij = (P_i alpha_D,i + P_j alpha_D,j) / (P_i + P_j),
// W' = dW/dr <= 0: heat flows from the hotter particle. The term is antisymmetric in i and j,
// so sum_i m_i du_i/dt|_D = 0: conduction moves energy, it does not make any.
template <SphKernel K, bool with_xsph = false>
constexpr SphenixForceIncrement sphenix_force_pair(const PairSeparation& s,
                                                   const ForceParticle<K>& i,
                                                   const DissipationParticle& di,
                                                   const ForceParticle<K>& j,
                                                   const DissipationParticle& dj, double m_j,
                                                   const RelativeVelocity& v, double beta) {
  const ForcePairKernels k = force_pair_kernels<K>(s, i, j, v);
  const double w = std::min(0.0, k.v_dot_x * k.r_inv);
  const double v_sig = i.c + j.c - beta * w;
  const double rho_sum = i.rho + j.rho;
  // -(1/2) alphabar Bbar v_sig w / rhobar, with alphabar = (a_i + a_j)/2 etc.
  const double Pi = -0.25 * (di.alpha_visc + dj.alpha_visc) * (i.balsara + j.balsara) * v_sig *
                    w / rho_sum;
  SphenixForceIncrement out;
  out.force = assemble_force_pair<K, with_xsph>(s, k, i, j, m_j, v, Pi, v_sig, 0.5 * rho_sum);
  const double P_sum = di.P + dj.P;
  // 0 when P_i = P_j = 0; the guard is on the divisor, not the quotient, so that
  // alpha_diff_j is read for every pair (a read under a condition would keep the gather's
  // lanes scalar, neighbour_loops.hpp).
  const double alpha_D =
      (di.P * di.alpha_diff + dj.P * dj.alpha_diff) / (P_sum > 0.0 ? P_sum : 1.0);
  const double v_D =
      0.5 * (std::sqrt(2.0 * std::abs(di.P - dj.P) / rho_sum) + std::abs(k.v_dot_x) * k.r_inv);
  out.force.du_dt +=
      m_j * alpha_D * v_D * (di.u - dj.u) * (k.dW_i / i.rho + k.dW_j / j.rho);
  out.alpha_visc_max = k.inside ? dj.alpha_visc : 0.0;
  return out;
}

inline void accumulate(SphenixForceIncrement& sum, const SphenixForceIncrement& f) {
  accumulate(sum.force, f.force);
  sum.alpha_visc_max = std::max(sum.alpha_visc_max, f.alpha_visc_max);
}

// The density loop of SPHENIX also sums the Laplacian of u for the conduction switch:
//   lap u_i = 2/rho_i sum_j m_j (u_i - u_j) W'(r, h_i) / r
// (Brookshaw 1985; Price 2008 divides by rho_j instead: the neighbours' densities are
// not known yet in the density loop, and the switch needs only the sign and size of the
// curvature).
struct SphenixDensityIncrement {
  DensityIncrement density;
  double laplace_sum = 0;  // m_j (u_i - u_j) W'(r, h_i) / r
};

// du = u_i - u_j (predicted).
template <SphKernel K>
constexpr SphenixDensityIncrement sphenix_density_pair(const PairSeparation& s,
                                                       const KernelScale<K>& scale_i,
                                                       double H_i_squared, double m_j,
                                                       const RelativeVelocity& v, double du) {
  const double r = std::sqrt(s.r2);
  const KernelValues k = kernel_values<K>(r, scale_i);
  SphenixDensityIncrement d;
  d.density = density_pair_from_kernel(s, k, r, H_i_squared, m_j, v);
  d.laplace_sum = r > 0.0 ? m_j * du * k.dW_dr / r : 0.0;
  return d;
}

inline void accumulate(SphenixDensityIncrement& sum, const SphenixDensityIncrement& d) {
  accumulate(sum.density, d.density);
  sum.laplace_sum += d.laplace_sum;
}

struct SphenixSwitchParameters {
  double alpha_min = 0.0, alpha_max = 2.0, length = 0.05;
  double diffusion_beta = 1.0, diffusion_alpha_min = 0.0, diffusion_alpha_max = 1.0;
};

// d(div v)/dt over the dt between a particle's last two density loops (zero at the start,
// dt = 0): the viscosity switch's and the drifted h's rate.
inline double velocity_divergence_rate(double div_v, double div_v_previous, double dt) {
  return dt > 0.0 ? (div_v - div_v_previous) / dt : 0.0;
}

// The viscosity alpha after a step of length dt (Borrow et al. 2022; Cullen & Dehnen 2010,
// MNRAS 408, 669, with the time derivative of div v taken from the previous step, as SPHENIX
// does):
//   S = H^2 max(0, -d(div v)/dt) in converging flow (div v < 0), else 0,
//   alpha_loc = alpha_max S / (c^2 + S);
// alpha jumps up to alpha_loc, or decays towards it on the time scale H / (length c),
// integrated implicitly (backward Euler) so that the decay is stable for any dt.
inline double updated_viscosity_alpha(double alpha, double div_v, double div_v_previous,
                                      double dt, double H, double c,
                                      const SphenixSwitchParameters& p) {
  const double div_v_dt = velocity_divergence_rate(div_v, div_v_previous, dt);
  const double S = div_v < 0.0 ? H * H * std::max(0.0, -div_v_dt) : 0.0;
  const double alpha_loc = S > 0.0 ? p.alpha_max * S / (c * c + S) : 0.0;
  if (alpha_loc > alpha) {
    alpha = alpha_loc;
  } else {
    const double ratio = dt * p.length * c / H;
    alpha = (alpha + alpha_loc * ratio) / (1.0 + ratio);
  }
  return std::clamp(alpha, p.alpha_min, p.alpha_max);
}

// The conduction alpha_D after a step of length dt (Borrow et al. 2022; Price 2008):
//   d alpha_D / dt = beta_D H lap u / sqrt(u) - (alpha_D - alpha_D,min) v_sig / H,
// clamped to [alpha_D,min, alpha_D,max (1 - max_ngb alpha / alpha_max)]: no conduction where
// the neighbourhood is fully viscous (a shock), so that heat does not leak across it.
inline double updated_diffusion_alpha(double alpha_D, double laplace_u, double u, double dt,
                                      double H, double v_sig, double alpha_visc_max_neighbours,
                                      const SphenixSwitchParameters& p) {
  const double growth = u > 0.0 ? p.diffusion_beta * H * laplace_u / std::sqrt(u) : 0.0;
  const double decay = (alpha_D - p.diffusion_alpha_min) * v_sig / H;
  alpha_D = std::max(alpha_D + dt * (growth - decay), p.diffusion_alpha_min);
  const double viscous_limit =
      p.diffusion_alpha_max * (1.0 - alpha_visc_max_neighbours / p.alpha_max);
  return std::min(alpha_D, viscous_limit);
}

// --- Time step ------------------------------------------------------------------------------

struct TimeStepLimits {
  double CFL = 0.1;
  double log_max_volume_change = std::log(1.4);
};

// dt = 2 C_CFL H / v_sig (the Courant condition on the kernel support, as SWIFT defines it)
// and dt = ln(max volume change) / |div v| (a particle's volume, ~h^nu, may change by at most
// SPH:max_volume_change per step).
inline double sph_time_step(double H, double v_sig, double div_v, const TimeStepLimits& l) {
  const double dt_cfl = v_sig > 0.0 ? 2.0 * l.CFL * H / v_sig : INFINITY;
  const double dt_volume = div_v != 0.0 ? l.log_max_volume_change / std::abs(div_v) : INFINITY;
  return std::min(dt_cfl, dt_volume);
}

}  // namespace kestrel
