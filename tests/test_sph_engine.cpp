// The SPH engine against brute force, the symmetry of the pair forces, conservation and
// thread-count independence.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "gas_comparison.hpp"
#include "physics/hydro/sph_equations.hpp"
#include "tasks/sph_solver.hpp"
#include "traversal/neighbour_loops.hpp"

using namespace kestrel;

namespace {

// Random particles with h spread over a factor of 10, from 1 to 10 mean spacings (or from
// h_min_spacings, if larger).
GasParticles random_gas(std::size_t n, int dim, double box_size, unsigned seed,
                        double h_min_spacings = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  GasParticles g;
  g.resize(n);
  const double spacing = box_size / std::pow(static_cast<double>(n), 1.0 / dim);
  for (std::size_t i = 0; i < n; ++i) {
    g.x[i] = box_size * unit(rng);
    g.y[i] = dim > 1 ? box_size * unit(rng) : 0.0;
    g.z[i] = dim > 2 ? box_size * unit(rng) : 0.0;
    g.vx[i] = unit(rng) - 0.5;
    g.vy[i] = dim > 1 ? unit(rng) - 0.5 : 0.0;
    g.vz[i] = dim > 2 ? unit(rng) - 0.5 : 0.0;
    g.mass[i] = 0.5 + unit(rng);
    g.h[i] = spacing * std::max(std::pow(10.0, unit(rng)), h_min_spacings);
    g.u[i] = 1.0 + unit(rng);
    g.id[i] = i + 1;
  }
  return g;
}

// How many periodic images along each axis a brute-force sum needs: every pair within the
// largest support (none in an open box).
template <SphKernel K>
int periodic_images(const GasParticles& g, const Box& box) {
  double h_max = 0;
  for (double h : g.h) h_max = std::max(h_max, h);
  return box.periodic ? static_cast<int>(std::ceil(K::gamma * h_max / box.size[0])) : 0;
}

struct BruteForce {
  std::vector<double> rho, omega, div_v, P, ax, ay, az, du_dt;
  std::vector<double> laplace_u;  // SPHENIX only
};

// The SPHENIX alphas a solver has after initialise() (a step of zero length: the initial
// values, alpha_D limited by the neighbours' initial viscosity alpha).
DissipationParticle initial_dissipation(const SphParameters& p, double u, double P) {
  const double alpha_D = std::min(p.diffusion_alpha,
                                  p.diffusion_alpha_max *
                                      (1.0 - p.viscosity_alpha / p.viscosity_alpha_max));
  return {p.viscosity_alpha, alpha_D, u, P};
}

// The SPH equations summed over all pairs and periodic images, with no tree.
template <SphKernel K>
BruteForce brute_force(const GasParticles& g, const Box& box, const SphSolverSettings& s) {
  constexpr int nu = K::dimension;
  const std::size_t n = g.size();
  const PositionView pos{g.x.data(), g.y.data(), g.z.data()};
  BruteForce b;
  b.rho.resize(n);
  b.omega.resize(n);
  b.div_v.resize(n);
  b.P.resize(n);
  b.ax.resize(n);
  b.ay.resize(n);
  b.az.resize(n);
  b.du_dt.resize(n);
  b.laplace_u.resize(n);
  std::vector<double> c(n), balsara(n), curl(n);
  const bool sphenix = s.sph.scheme == SphScheme::sphenix;
  auto density = [&](std::size_t i, std::size_t j, const PairSeparation& sep) {
    const double H = K::gamma * g.h[i];
    return density_pair<K>(sep, KernelScale<K>::from_h(g.h[i]), H * H, g.mass[j],
                           RelativeVelocity{g.vx[i] - g.vx[j], g.vy[i] - g.vy[j],
                                            g.vz[i] - g.vz[j]});
  };
  const int images = periodic_images<K>(g, box);
  gather_brute_force<DensityIncrement>(box, images, n, pos, density,
                                       [&](std::size_t i, const DensityIncrement& d) {
    b.rho[i] = d.rho;
    b.omega[i] = grad_h_factor(g.h[i], d.rho, d.drho_dh, nu);
    b.div_v[i] = velocity_divergence(d, d.rho, b.omega[i]);
    curl[i] = velocity_curl(d, d.rho, b.omega[i]);
    b.P[i] = s.eos.pressure(d.rho, g.u[i]);
    c[i] = s.eos.sound_speed(g.u[i]);
    balsara[i] = balsara_switch(b.div_v[i], curl[i], c[i], 0.5 * K::gamma * g.h[i]);
  });
  if (sphenix) {
    auto laplacian = [&](std::size_t i, std::size_t j, const PairSeparation& sep) {
      const double H = K::gamma * g.h[i];
      return sphenix_density_pair<K>(sep, KernelScale<K>::from_h(g.h[i]), H * H, g.mass[j],
                                     RelativeVelocity{0, 0, 0}, g.u[i] - g.u[j]);
    };
    gather_brute_force<SphenixDensityIncrement>(
        box, images, n, pos, laplacian, [&](std::size_t i, const SphenixDensityIncrement& d) {
          b.laplace_u[i] = 2.0 * d.laplace_sum / b.rho[i];
        });
  }
  auto fp = [&](std::size_t i) {
    return force_particle<K>(g.h[i], b.rho[i], b.P[i], b.omega[i], c[i], balsara[i]);
  };
  const ViscosityParameters visc{s.sph.viscosity_alpha, s.sph.viscosity_beta};
  auto force = [&](std::size_t i, std::size_t j, const PairSeparation& sep) {
    return force_pair<K>(sep, fp(i), fp(j), g.mass[j],
                         RelativeVelocity{g.vx[i] - g.vx[j], g.vy[i] - g.vy[j],
                                          g.vz[i] - g.vz[j]},
                         visc);
  };
  auto store = [&](std::size_t i, const ForceIncrement& f) {
    b.ax[i] = f.ax;
    b.ay[i] = f.ay;
    b.az[i] = f.az;
    b.du_dt[i] = f.du_dt;
  };
  if (sphenix) {
    auto dp = [&](std::size_t i) { return initial_dissipation(s.sph, g.u[i], b.P[i]); };
    auto sphenix_force = [&](std::size_t i, std::size_t j, const PairSeparation& sep) {
      return sphenix_force_pair<K>(sep, fp(i), dp(i), fp(j), dp(j), g.mass[j],
                                   RelativeVelocity{g.vx[i] - g.vx[j], g.vy[i] - g.vy[j],
                                                    g.vz[i] - g.vz[j]},
                                   s.sph.viscosity_beta);
    };
    gather_brute_force<SphenixForceIncrement>(
        box, images, n, pos, sphenix_force,
        [&](std::size_t i, const SphenixForceIncrement& f) { store(i, f.force); });
  } else {
    gather_brute_force<ForceIncrement>(box, images, n, pos, force, store);
  }
  return b;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// The SPHENIX settings of the brute-force comparisons: alpha and alpha_D not at the defaults
// (0.1, 0) so that viscosity and conduction both take part.
void use_sphenix(SphParameters& p) {
  p.set_scheme(SphScheme::sphenix);
  p.viscosity_alpha = 0.7;
  p.diffusion_alpha = 0.5;
}

// The settings of the brute-force comparisons: the unit box, the given h kept, small cells.
template <SphKernel K>
SphSolverSettings comparison_settings(bool periodic, SphScheme scheme) {
  SphSolverSettings s;
  s.box.size = {1.0, 1.0, 1.0};
  s.box.periodic = periodic;
  s.box.dimension = K::dimension;
  s.iterate_h = false;   // compare at the given h
  s.min_neighbours = 0;  // sparse random sets are fine here
  s.tree.task_cell_size = 64;
  s.tree.leaf_size = 8;
  s.tree.max_top_level_cells = 8;
  s.sph.kernel = K::choice;
  if (scheme == SphScheme::sphenix) use_sphenix(s.sph);
  return s;
}

template <SphKernel K>
std::string comparison_name(bool periodic, SphScheme scheme) {
  return std::string(K::name) + " in " + std::to_string(K::dimension) + "D, " +
         (periodic ? "periodic" : "open") + (scheme == SphScheme::sphenix ? ", SPHENIX" : "");
}

template <SphKernel K>
void compare_with_brute_force(bool periodic, SphScheme scheme = SphScheme::classic) {
  constexpr int dim = K::dimension;
  const bool sphenix = scheme == SphScheme::sphenix;
  SCOPED_TRACE(comparison_name<K>(periodic, scheme));
  const std::size_t n = dim == 1 ? 100 : dim == 2 ? 150 : 180;
  GasParticles gas = random_gas(n, dim, 1.0, 42u + dim);
  const SphSolverSettings s = comparison_settings<K>(periodic, scheme);
  auto solver = make_sph_solver(gas, s);
  solver->initialise();  // sorts `gas` into tree order and gives it the first half kick
  const SphFields& f = solver->fields();
  GasParticles at_start;  // the state the forces were computed from
  solver->predict(0.0, at_start);
  const BruteForce b = brute_force<K>(at_start, s.box, s);
  const double a_scale = std::max({max_abs(b.ax), max_abs(b.ay), max_abs(b.az)});
  const double du_scale = max_abs(b.du_dt);
  const double div_scale = max_abs(b.div_v);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_NEAR(f.rho[i], b.rho[i], 1e-12 * b.rho[i]) << "particle " << i;
    ASSERT_NEAR(f.omega[i], b.omega[i], 1e-11 * std::abs(b.omega[i])) << "particle " << i;
    ASSERT_NEAR(f.div_v[i], b.div_v[i], 1e-11 * div_scale) << "particle " << i;
    ASSERT_NEAR(f.P[i], b.P[i], 1e-12 * b.P[i]) << "particle " << i;
    ASSERT_NEAR(f.ax[i], b.ax[i], 1e-11 * a_scale) << "particle " << i;
    ASSERT_NEAR(f.ay[i], b.ay[i], 1e-11 * a_scale) << "particle " << i;
    ASSERT_NEAR(f.az[i], b.az[i], 1e-11 * a_scale) << "particle " << i;
    ASSERT_NEAR(f.du_dt[i], b.du_dt[i], 1e-11 * du_scale) << "particle " << i;
  }
  if (!sphenix) {
    EXPECT_TRUE(f.alpha_visc.empty()) << "the classic scheme allocates no SPHENIX switch";
    return;
  }
  const double lap_scale = max_abs(b.laplace_u);
  ASSERT_GT(lap_scale, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_NEAR(f.laplace_u[i], b.laplace_u[i], 1e-11 * lap_scale) << "particle " << i;
    ASSERT_EQ(f.alpha_visc[i], 0.7) << "particle " << i;
    ASSERT_EQ(f.alpha_diff[i], 0.5) << "particle " << i;
  }
}

template <class Tuple, std::size_t... I>
void compare_all(bool periodic, std::index_sequence<I...>) {
  (compare_with_brute_force<std::tuple_element_t<I, Tuple>>(periodic), ...);
}

TEST(SphEngine, DensityAndForceEqualBruteForceEveryKernelAndDimensionOpenBox) {
  compare_all<AllKernelInstances>(false,
                                  std::make_index_sequence<std::tuple_size_v<AllKernelInstances>>{});
}

TEST(SphEngine, DensityAndForceEqualBruteForceEveryKernelAndDimensionPeriodicBox) {
  compare_all<AllKernelInstances>(true,
                                  std::make_index_sequence<std::tuple_size_v<AllKernelInstances>>{});
}

// SPHENIX: the Laplacian of u, the viscosity with per-particle alpha and the conduction.
TEST(SphEngine, SphenixDensityAndForceEqualBruteForce) {
  for (bool periodic : {false, true}) {
    compare_with_brute_force<CubicSpline<3>>(periodic, SphScheme::sphenix);
    compare_with_brute_force<WendlandC2<2>>(periodic, SphScheme::sphenix);
    compare_with_brute_force<QuinticSpline<1>>(periodic, SphScheme::sphenix);
  }
}

// XSPH (SPH:xsph_epsilon > 0; Monaghan 1989, eq. 2.6): each particle drifts with
//   w_i = v_i + epsilon sum_j m_j / rhobar_ij (v_j - v_i) Wbar_ij,
// rhobar and Wbar the pair means of rho and of W(h_i), W(h_j). The solver's sum (from the
// force loop of initialise) against this sum over all pairs and periodic images, and one step
// (everyone active) against x(t) = x(0) + w t with the half-kicked v.
struct XsphSum {
  double x = 0, y = 0, z = 0;
};
void accumulate(XsphSum& sum, const XsphSum& d) {
  sum.x += d.x;
  sum.y += d.y;
  sum.z += d.z;
}

template <SphKernel K>
void compare_xsph_with_brute_force(bool periodic, SphScheme scheme) {
  constexpr int dim = K::dimension;
  SCOPED_TRACE(comparison_name<K>(periodic, scheme));
  const std::size_t n = dim == 1 ? 100 : dim == 2 ? 150 : 180;
  // h of at least two mean spacings: with h kept as given, a particle with no neighbour in
  // its own support has Omega = 0 (its density is its own term alone), and this seed has one.
  GasParticles gas = random_gas(n, dim, 1.0, 7u + dim, 2.0);
  SphSolverSettings s = comparison_settings<K>(periodic, scheme);
  const double epsilon = 0.5;
  s.sph.xsph_epsilon = epsilon;
  s.time.global_time_step = true;  // the first step drifts every particle from t = 0
  auto solver = make_sph_solver(gas, s);
  solver->initialise();
  const SphFields& f = solver->fields();
  ASSERT_EQ(f.xsph_x.size(), n);
  GasParticles at_start;
  solver->predict(0.0, at_start);
  const PositionView pos{at_start.x.data(), at_start.y.data(), at_start.z.data()};
  const int images = periodic_images<K>(at_start, s.box);
  const std::vector<double>& rho = f.rho;  // equal to brute force: the tests above
  auto xsph = [&](std::size_t i, std::size_t j, const PairSeparation& sep) {
    const double r = std::sqrt(sep.r2);
    double W_i, W_j, dW;
    kernel_value_and_derivative<K>(r, at_start.h[i], W_i, dW);
    kernel_value_and_derivative<K>(r, at_start.h[j], W_j, dW);
    const double weight = at_start.mass[j] / (0.5 * (rho[i] + rho[j])) * 0.5 * (W_i + W_j);
    return XsphSum{weight * (at_start.vx[j] - at_start.vx[i]),
                   weight * (at_start.vy[j] - at_start.vy[i]),
                   weight * (at_start.vz[j] - at_start.vz[i])};
  };
  std::vector<XsphSum> reference(n);
  gather_brute_force<XsphSum>(s.box, images, n, pos, xsph,
                              [&](std::size_t i, const XsphSum& sum) { reference[i] = sum; });
  double scale = 0;
  for (const XsphSum& r : reference)
    scale = std::max({scale, std::abs(r.x), std::abs(r.y), std::abs(r.z)});
  ASSERT_GT(scale, 0.1);  // random velocities of +-0.5: a correction of that order
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_NEAR(f.xsph_x[i], reference[i].x, 1e-12 * scale) << "particle " << i;
    ASSERT_NEAR(f.xsph_y[i], reference[i].y, 1e-12 * scale) << "particle " << i;
    ASSERT_NEAR(f.xsph_z[i], reference[i].z, 1e-12 * scale) << "particle " << i;
  }
  // The drift of the first step, by particle id (a rebuild may reorder the particles).
  std::map<std::uint64_t, std::array<double, 3>> expected;
  const double t = s.time.timeline.physical_time(solver->next_end());
  ASSERT_GT(t, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    expected[gas.id[i]] = {at_start.x[i] + (gas.vx[i] + epsilon * reference[i].x) * t,
                           at_start.y[i] + (gas.vy[i] + epsilon * reference[i].y) * t,
                           at_start.z[i] + (gas.vz[i] + epsilon * reference[i].z) * t};
  solver->step(1);
  ASSERT_EQ(solver->last_step().active, n);
  double xsph_shift = 0;  // how far XSPH moved the particles, against the bound below
  for (const XsphSum& r : reference)
    xsph_shift = std::max(xsph_shift, epsilon * std::abs(r.x) * t);
  ASSERT_GT(xsph_shift, 1e-5);
  auto separation = [&](double a, double b, int axis) {
    const double d = a - b;
    return periodic ? d - s.box.size[axis] * std::round(d / s.box.size[axis]) : d;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const auto& e = expected.at(gas.id[i]);
    ASSERT_NEAR(separation(gas.x[i], e[0], 0), 0.0, 1e-13) << "particle id " << gas.id[i];
    ASSERT_NEAR(separation(gas.y[i], e[1], 1), 0.0, 1e-13) << "particle id " << gas.id[i];
    ASSERT_NEAR(separation(gas.z[i], e[2], 2), 0.0, 1e-13) << "particle id " << gas.id[i];
  }
}

TEST(SphEngine, XsphVelocityAndDriftEqualBruteForce) {
  for (bool periodic : {false, true}) {
    compare_xsph_with_brute_force<CubicSpline<3>>(periodic, SphScheme::classic);
    compare_xsph_with_brute_force<WendlandC2<2>>(periodic, SphScheme::sphenix);
    compare_xsph_with_brute_force<QuinticSpline<1>>(periodic, SphScheme::classic);
  }
}

// The force j exerts on i, with i and j swapped, is equal and opposite (momentum) and the
// work and heating add up to zero (energy), to round-off.
TEST(SphPairForce, SymmetricInteractionEqualsTwoOneSidedOnes) {
  using K = CubicSpline<3>;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const ViscosityParameters visc{1.0, 2.0};
  for (int trial = 0; trial < 1000; ++trial) {
    const double mi = 1.0 + 0.5 * u(rng), mj = 1.0 + 0.5 * u(rng);
    const double hi = 1.0 + 0.3 * u(rng), hj = 1.0 + 0.3 * u(rng);
    const PairSeparation s{0.6 * u(rng), 0.6 * u(rng), 0.6 * u(rng), 0};
    const PairSeparation sr{-s.dx, -s.dy, -s.dz, 0};
    const double r2 = s.dx * s.dx + s.dy * s.dy + s.dz * s.dz;
    const RelativeVelocity v{u(rng), u(rng), u(rng)};
    const RelativeVelocity vr{-v.dvx, -v.dvy, -v.dvz};
    const auto pi = force_particle<K>(hi, 1.0 + 0.2 * u(rng), 1.0 + 0.2 * u(rng), 1.0, 1.2, 0.7);
    const auto pj = force_particle<K>(hj, 1.0 + 0.2 * u(rng), 1.0 + 0.2 * u(rng), 1.0, 1.1, 0.4);
    const ForceIncrement fij = force_pair<K>({s.dx, s.dy, s.dz, r2}, pi, pj, mj, v, visc);
    const ForceIncrement fji = force_pair<K>({sr.dx, sr.dy, sr.dz, r2}, pj, pi, mi, vr, visc);
    const double scale = std::abs(mi * fij.ax) + std::abs(mi * fij.ay) + std::abs(mi * fij.az) + 1e-300;
    EXPECT_NEAR(mi * fij.ax + mj * fji.ax, 0.0, 1e-15 * scale);
    EXPECT_NEAR(mi * fij.ay + mj * fji.ay, 0.0, 1e-15 * scale);
    EXPECT_NEAR(mi * fij.az + mj * fji.az, 0.0, 1e-15 * scale);
    // Energy: m_i du_i + m_j du_j + m_i v_ij . a_ij (relative velocity does the work).
    const double work = mi * (v.dvx * fij.ax + v.dvy * fij.ay + v.dvz * fij.az);
    EXPECT_NEAR(mi * fij.du_dt + mj * fji.du_dt + work, 0.0,
                1e-13 * (std::abs(work) + std::abs(mi * fij.du_dt) + 1e-300));
    EXPECT_EQ(fij.v_sig, fji.v_sig);
  }
}

// The same for SPHENIX with per-particle alphas and conduction: momentum and energy of the pair
// to round-off (the conduction term alone moves energy from the hotter particle to the colder
// one and adds up to zero).
TEST(SphPairForce, SphenixSymmetricInteractionEqualsTwoOneSidedOnes) {
  using K = CubicSpline<3>;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int heat_flows = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const double mi = 1.0 + 0.5 * u(rng), mj = 1.0 + 0.5 * u(rng);
    const double hi = 1.0 + 0.3 * u(rng), hj = 1.0 + 0.3 * u(rng);
    const PairSeparation s{0.6 * u(rng), 0.6 * u(rng), 0.6 * u(rng), 0};
    const double r2 = s.dx * s.dx + s.dy * s.dy + s.dz * s.dz;
    const RelativeVelocity v{u(rng), u(rng), u(rng)};
    const RelativeVelocity vr{-v.dvx, -v.dvy, -v.dvz};
    const double rho_i = 1.0 + 0.2 * u(rng), rho_j = 1.0 + 0.2 * u(rng);
    const double u_i = 1.0 + 0.5 * u(rng), u_j = 1.0 + 0.5 * u(rng);
    const double P_i = rho_i * u_i / 1.5, P_j = rho_j * u_j / 1.5;
    const auto pi = force_particle<K>(hi, rho_i, P_i, 1.0, 1.2, 0.7);
    const auto pj = force_particle<K>(hj, rho_j, P_j, 1.0, 1.1, 0.4);
    const DissipationParticle di{1.5 + 0.5 * u(rng), 0.5 + 0.5 * u(rng), u_i, P_i};
    const DissipationParticle dj{1.5 + 0.5 * u(rng), 0.5 + 0.5 * u(rng), u_j, P_j};
    const auto fij = sphenix_force_pair<K>({s.dx, s.dy, s.dz, r2}, pi, di, pj, dj, mj, v, 3.0);
    const auto fji =
        sphenix_force_pair<K>({-s.dx, -s.dy, -s.dz, r2}, pj, dj, pi, di, mi, vr, 3.0);
    const double scale =
        std::abs(mi * fij.force.ax) + std::abs(mi * fij.force.ay) + std::abs(mi * fij.force.az) +
        1e-300;
    EXPECT_NEAR(mi * fij.force.ax + mj * fji.force.ax, 0.0, 1e-15 * scale);
    EXPECT_NEAR(mi * fij.force.ay + mj * fji.force.ay, 0.0, 1e-15 * scale);
    EXPECT_NEAR(mi * fij.force.az + mj * fji.force.az, 0.0, 1e-15 * scale);
    const double work =
        mi * (v.dvx * fij.force.ax + v.dvy * fij.force.ay + v.dvz * fij.force.az);
    EXPECT_NEAR(mi * fij.force.du_dt + mj * fji.force.du_dt + work, 0.0,
                1e-13 * (std::abs(work) + std::abs(mi * fij.force.du_dt) + 1e-300));
    EXPECT_EQ(fij.force.v_sig, fji.force.v_sig);
    EXPECT_EQ(fij.alpha_visc_max, fij.force.count > 0 ? dj.alpha_visc : 0.0);
    // At rest, heat flows from the hotter particle (which cools) to the colder one.
    const auto rest = sphenix_force_pair<K>({s.dx, s.dy, s.dz, r2}, pi, di, pj, dj, mj,
                                            RelativeVelocity{0, 0, 0}, 3.0);
    if (rest.force.count > 0 && r2 > 1e-4) {
      ++heat_flows;
      EXPECT_EQ(rest.force.du_dt < 0.0, u_i > u_j) << "trial " << trial;
    }
  }
  EXPECT_GT(heat_flows, 100);
}

// The leaves' neighbour lists (CellTree::finish) against brute force: leaf b, with a periodic
// shift, is in leaf a's list exactly when their boxes are within max(r_a, r_b) + drift_a +
// drift_b, in the fixed order (shift, then leaf); open and periodic boxes, 2D and 3D, radii
// spread over a factor of 10 (so that leaves' reaches differ), and a clump of coincident
// particles larger than a task cell (a leaf that cannot split gets a task cell of its own).
TEST(CellTree, LeafNeighbourListsEqualBruteForce) {
  for (int dim : {2, 3})
    for (bool periodic : {false, true}) {
      Box box;
      box.size = {1.0, 0.8, 0.6};
      box.periodic = periodic;
      box.dimension = dim;
      const std::size_t n = dim == 3 ? 2500 : 1200;
      std::mt19937_64 rng(42 + dim);
      std::uniform_real_distribution<double> unit(0.0, 1.0);
      std::vector<double> x(n), y(n), z(n, 0.0), r(n);
      for (std::size_t i = 0; i < n; ++i) {
        x[i] = box.size[0] * unit(rng);
        y[i] = box.size[1] * unit(rng);
        if (dim == 3) z[i] = box.size[2] * unit(rng);
        r[i] = 0.015 * std::pow(10.0, unit(rng));
      }
      // 100 coincident particles: a leaf that cannot split, above the task cell size.
      for (std::size_t i = 0; i < 100; ++i) x[i] = y[i] = z[i] = 0.3 * (dim == 3);
      TreeParameters params;
      params.task_cell_size = 60;
      params.leaf_size = 12;
      params.max_top_level_cells = 6;
      std::vector<std::size_t> order;
      CellTree tree;
      // Four times: a fresh tree; one built in the storage of the first (CellTree::build's
      // `recycled`) after the particles moved and their radii changed; that tree again,
      // finished without a new sort after the particles moved on (as the SPH solver's rebuild
      // without a sort), unwrapped and out of their top-level cells; and once more after only
      // the particles of the leaves on one side moved and changed radii, refreshed for those
      // leaves only (CellTree::refresh), which must give what a full finish gives.
      for (int pass = 0; pass < 4; ++pass) {
        if (pass == 1)
          for (std::size_t i = 100; i < n; ++i) {
            x[i] = std::fmod(x[i] + 0.05 * unit(rng), box.size[0]);
            y[i] = std::fmod(y[i] + 0.05 * unit(rng), box.size[1]);
            r[i] *= 0.5 + unit(rng);
          }
        if (pass < 2) {
          tree = CellTree::build(box, x, y, z, r, params, order, std::move(tree));
          auto reorder = [&](std::vector<double>& a) {
            const std::vector<double> old = a;
            for (std::size_t i = 0; i < n; ++i) a[i] = old[order[i]];
          };
          reorder(x), reorder(y), reorder(z), reorder(r);
        } else if (pass == 2) {
          for (std::size_t i = 0; i < n; ++i) {
            if (x[i] == 0.3 * (dim == 3) && y[i] == x[i]) continue;  // the clump stays
            x[i] += 0.2 * (unit(rng) - 0.5);
            y[i] += 0.2 * (unit(rng) - 0.5);
            if (dim == 3) z[i] += 0.2 * (unit(rng) - 0.5);
            // Equal radii: the search reaches no further than the pairs need, so a top-level
            // cell whose particles moved out towards a leaf must still be searched.
            r[i] = 0.03;
          }
          // Some particles are outside their top-level cell now (else this pass tests
          // nothing new).
          const auto& width = tree.grid().cell_size();
          std::size_t outside = 0;
          for (int c = 0; c < tree.grid().cell_count(); ++c) {
            const TreeNode& root = tree.nodes()[c];
            const int ix = tree.grid().cell_coordinates(c)[0];
            for (std::int32_t i = root.begin; i < root.end; ++i)
              outside += x[i] < ix * width[0] || x[i] > (ix + 1) * width[0];
          }
          EXPECT_GT(outside, 50u);
        }
        if (pass < 3) {
          tree.finish(x, y, z, r);
        } else {
          const auto before = tree.leaves();
          std::vector<std::uint8_t> changed(before.size(), 0);
          for (std::size_t l = 0; l < before.size(); ++l) {
            if (x[before[l].begin] > 0.1) continue;
            changed[l] = 1;
            // Some leaves jump away: only their old neighbours' lists still name them.
            const double jump = l % 8 == 0 ? 0.3 : 0.0;
            for (std::int32_t i = before[l].begin; i < before[l].end; ++i) {
              x[i] += jump + 0.02 * (unit(rng) - 0.5);
              y[i] += 0.02 * (unit(rng) - 0.5);
              if (dim == 3) z[i] += 0.02 * (unit(rng) - 0.5);
              r[i] *= 0.3 + unit(rng);
            }
          }
          CellTree full = tree;
          full.finish(x, y, z, r);
          tree.refresh(x, y, z, r, changed);
          // Some cells were left alone (else this pass tests nothing new), some redone.
          EXPECT_LT(tree.lists_redone(), tree.task_cells().size() * 19 / 20);
          EXPECT_GT(tree.lists_redone(), tree.task_cells().size() / 10);
          ASSERT_EQ(tree.neighbour_entries(), full.neighbour_entries());
          for (std::size_t l = 0; l < tree.leaves().size(); ++l) {
            const Leaf& a = tree.leaves()[l];
            const Leaf& b = full.leaves()[l];
            EXPECT_EQ(a.radius, b.radius);
            EXPECT_EQ(tree.nodes()[a.node].box.lo, full.nodes()[b.node].box.lo);
            EXPECT_EQ(tree.nodes()[a.node].box.hi, full.nodes()[b.node].box.hi);
            const auto la = tree.leaf_neighbours(a), lb = full.leaf_neighbours(b);
            ASSERT_EQ(la.size(), lb.size()) << "leaf " << l;
            for (std::size_t k = 0; k < la.size(); ++k) {
              EXPECT_EQ(la[k].leaf, lb[k].leaf);
              EXPECT_EQ(la[k].shift, lb[k].shift);
            }
          }
          for (std::size_t c = 0; c < tree.task_cells().size(); ++c) {
            const auto na = tree.task_cell_neighbours(tree.task_cells()[c]);
            const auto nb = full.task_cell_neighbours(full.task_cells()[c]);
            EXPECT_TRUE(std::equal(na.begin(), na.end(), nb.begin(), nb.end())) << "cell " << c;
          }
        }
        const auto leaves = tree.leaves();
        const auto nodes = tree.nodes();
        ASSERT_GT(tree.task_cells().size(), 10u);
        for (const Leaf& leaf : leaves) {  // every leaf in its task cell's range
          const TaskCell& tc = tree.task_cells()[leaf.task_cell];
          const auto l = static_cast<std::int32_t>(&leaf - leaves.data());
          EXPECT_TRUE(l >= tc.leaf_begin && l < tc.leaf_end);
        }
        std::size_t total = 0;
        for (const Leaf& a : leaves) {
          std::vector<LeafNeighbour> expected;
          const int images = periodic ? 1 : 0;
          for (int sx = -images; sx <= images; ++sx)
            for (int sy = -images; sy <= images; ++sy)
              for (int sz = dim == 3 ? -images : 0; sz <= (dim == 3 ? images : 0); ++sz) {
                const std::array<double, 3> shift{sx * box.size[0], sy * box.size[1],
                                                  sz * box.size[2]};
                for (std::size_t b = 0; b < leaves.size(); ++b)
                  if (box_distance(nodes[a.node].box, nodes[leaves[b].node].box, shift) <=
                      std::max(a.radius, leaves[b].radius) + a.drift_allowed +
                          leaves[b].drift_allowed)
                    expected.push_back({static_cast<std::int32_t>(b), shift});
              }
          std::sort(expected.begin(), expected.end(), [](const auto& p, const auto& q) {
            return p.shift != q.shift ? p.shift < q.shift : p.leaf < q.leaf;
          });
          const auto found = tree.leaf_neighbours(a);
          ASSERT_EQ(found.size(), expected.size()) << "dim " << dim << " periodic " << periodic;
          for (std::size_t k = 0; k < found.size(); ++k) {
            EXPECT_EQ(found[k].leaf, expected[k].leaf);
            EXPECT_EQ(found[k].shift, expected[k].shift);
          }
          total += found.size();
        }
        EXPECT_GT(total, 10 * leaves.size());  // the lists are not trivially short
      }
    }
}

// A tree over random particles in a periodic unit box with radii spread over a factor of 10,
// finished, with the particles in its order, and its leaves' current boxes, largest squared
// radii and squared planned radii: the setting of the walks' tests below.
struct ScatteredTree {
  std::vector<double> x, y, z, r;
  CellTree tree;
  std::vector<BoundingBox> boxes;
  std::vector<double> reach, bound;

  ScatteredTree(std::uint64_t seed, int leaf_size) {
    Box box;
    box.size = {1.0, 1.0, 1.0};
    box.periodic = true;
    box.dimension = 3;
    const std::size_t n = 3000;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    x.resize(n), y.resize(n), z.resize(n), r.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = unit(rng), y[i] = unit(rng), z[i] = unit(rng);
      r[i] = 0.02 * std::pow(10.0, unit(rng));
    }
    TreeParameters params;
    params.task_cell_size = 100;
    params.leaf_size = leaf_size;
    std::vector<std::size_t> order;
    tree = CellTree::build(box, x, y, z, r, params, order);
    auto reorder = [&](std::vector<double>& a) {
      const std::vector<double> old = a;
      for (std::size_t i = 0; i < n; ++i) a[i] = old[order[i]];
    };
    reorder(x), reorder(y), reorder(z), reorder(r);
    tree.finish(x, y, z, r);
    const auto leaves = tree.leaves();
    boxes.resize(leaves.size());
    reach.assign(leaves.size(), 0.0);
    bound.resize(leaves.size());
    for (std::size_t l = 0; l < leaves.size(); ++l) {
      BoundingBox& b = boxes[l];
      b.lo = {x[leaves[l].begin], y[leaves[l].begin], z[leaves[l].begin]};
      b.hi = b.lo;
      for (std::int32_t i = leaves[l].begin; i < leaves[l].end; ++i) {
        b.lo = {std::min(b.lo[0], x[i]), std::min(b.lo[1], y[i]), std::min(b.lo[2], z[i])};
        b.hi = {std::max(b.hi[0], x[i]), std::max(b.hi[1], y[i]), std::max(b.hi[2], z[i])};
        reach[l] = std::max(reach[l], r[i] * r[i]);
      }
      bound[l] = leaves[l].radius * leaves[l].radius;
    }
  }
  PositionView positions() const { return {x.data(), y.data(), z.data()}; }
};

// The entries a density walk records (ListedEntries) against a walk over the whole list: for
// any reach of the particle up to its leaf's planned radius, and leaves' reaches up to theirs,
// walking only the recorded entries visits the same leaves in the same order. Radii spread
// over a factor of 10 in a periodic box; the recording must also leave entries out (else the
// test would show nothing).
TEST(NeighbourLoops, RecordedEntriesVisitWhatTheWholeListVisits) {
  const ScatteredTree t(7, 12);
  const CellTree& tree = t.tree;
  const auto leaves = tree.leaves();
  const std::vector<double>& r = t.r;
  const std::vector<double>& reach = t.reach;
  const std::vector<double>& bound = t.bound;
  const std::vector<BoundingBox>& boxes = t.boxes;
  const PositionView pos = t.positions();
  std::size_t listed = 0, recorded = 0;
  std::vector<std::uint32_t> index;
  for (std::size_t l = 0; l < leaves.size(); l += 3) {
    const Leaf& leaf = leaves[l];
    const auto list = tree.leaf_neighbours(leaf);
    for (std::int32_t ii = leaf.begin; ii < leaf.end; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      index.assign(list.size(), 0);
      ListedEntries later{bound[l], bound.data(), index.data()};
      // The density's one-sided walk, with a reach of its own.
      for_each_leaf_in_reach(tree, list, AllEntries{}, i, pos, r[i] * r[i],
                             LeafExtents{boxes.data()}, [](double, double, double, const Leaf&) {},
                             &later);
      listed += list.size();
      recorded += later.size;
      const SomeEntries entries(index.data(), later.size);
      for (const double f : {0.5, 1.0, 1.05}) {  // reaches up to the planned radius
        const double reach_i = std::min(f * f * r[i] * r[i], bound[l]);
        const LeafExtents extents{boxes.data(), reach.data()};
        std::vector<const Leaf*> all, some;
        for_each_leaf_in_reach(tree, list, AllEntries{}, i, pos, reach_i, extents,
                               [&](double, double, double, const Leaf& o) { all.push_back(&o); });
        for_each_leaf_in_reach(tree, list, entries, i, pos, reach_i, extents,
                               [&](double, double, double, const Leaf& o) { some.push_back(&o); });
        ASSERT_EQ(all, some) << "particle " << i << " reach factor " << f;
      }
    }
  }
  EXPECT_LT(recorded, listed * 7 / 10);
  EXPECT_GT(recorded, listed / 10);
}

// A leaf's NearEntries (its list's entries near the leaf's box, in arrays) collect for each
// of its particles exactly the candidates that a walk over the whole list collects, in the
// same order, for reaches up to the bound it was filled with, and record every entry the
// whole list's walk records. The leaves' particles are scattered over a wide range of radii,
// so that the bound leaves out some entries of most lists.
TEST(NeighbourLoops, NearEntriesCollectWhatTheWholeListCollects) {
  const ScatteredTree t(11, 24);
  const CellTree& tree = t.tree;
  const auto leaves = tree.leaves();
  const std::vector<double>& r = t.r;
  const std::vector<double>& bound = t.bound;
  const std::vector<BoundingBox>& boxes = t.boxes;
  const PositionView pos = t.positions();
  std::size_t listed = 0, near_total = 0, recorded_whole = 0, recorded_near = 0, compared = 0;
  NearEntries near;
  NeighbourCandidates whole_candidates, near_candidates;
  std::vector<std::uint32_t> whole_index, near_index;
  for (std::size_t l = 0; l < leaves.size(); l += 2) {
    const Leaf& leaf = leaves[l];
    const auto list = tree.leaf_neighbours(leaf);
    // Each particle's walk records with the bound of its leaf, and collects with reaches up to
    // its own radius, which is at most its leaf's planned radius.
    const double fill_bound = bound[l];
    near.fill(list, boxes[l], boxes.data(), fill_bound, bound.data());
    listed += list.size();
    near_total += near.size();
    for (std::int32_t ii = leaf.begin; ii < leaf.end; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      for (const double f : {0.3, 1.0}) {
        const double reach_squared = f * f * r[i] * r[i];
        whole_index.assign(list.size(), 0);
        near_index.assign(list.size(), 0);
        ListedEntries whole_later{bound[l], bound.data(), whole_index.data()};
        ListedEntries near_later{bound[l], bound.data(), near_index.data()};
        collect_candidates(tree, leaf, i, pos, reach_squared, boxes.data(), whole_candidates,
                           &whole_later);
        collect_candidates(tree, leaf, i, pos, reach_squared, boxes.data(), near_candidates,
                           &near_later, &near);
        ASSERT_EQ(whole_candidates.size, near_candidates.size) << "particle " << i;
        for (std::size_t k = 0; k < whole_candidates.size; ++k) {
          ASSERT_EQ(whole_candidates.index[k], near_candidates.index[k]) << "particle " << i;
          ASSERT_EQ(whole_candidates.r2[k], near_candidates.r2[k]) << "particle " << i;
          ASSERT_EQ(whole_candidates.dx[k], near_candidates.dx[k]) << "particle " << i;
        }
        compared += whole_candidates.size;
        // Every entry the whole list's walk records, the near entries' walk records too.
        const std::vector<std::uint32_t> w(whole_index.begin(),
                                           whole_index.begin() + whole_later.size);
        const std::vector<std::uint32_t> s(near_index.begin(),
                                           near_index.begin() + near_later.size);
        ASSERT_TRUE(std::includes(s.begin(), s.end(), w.begin(), w.end())) << "particle " << i;
        recorded_whole += w.size();
        recorded_near += s.size();
      }
    }
  }
  EXPECT_GT(compared, 10000u);
  // The bound leaves out a part of the lists (so the test would notice entries left out
  // wrongly), and the near entries record what the whole list records, to rounding.
  EXPECT_LT(near_total, listed * 95 / 100);
  EXPECT_LE(recorded_near, recorded_whole + recorded_whole / 1000);
}

// The ghost's Newton step on ln h: where rho(h) is a power law A h^-p (p = 0: a uniform
// medium) one step from within the factor-2 limit lands on h = eta (m / rho)^(1/nu) to
// round-off, for the step F = rho - m (eta/h)^nu would leave (nu + 1) (dh/h)^2 behind. Far
// from the root the step is limited to a factor of 2, and an isolated particle (rho falling
// faster than h^-nu) moves by that factor towards the root.
TEST(SmoothingLength, NewtonStepLandsOnTheRootOfAPowerLawDensity) {
  const double m = 0.7, eta = 1.2348;
  for (int nu = 1; nu <= 3; ++nu)
    for (double p : {0.0, 0.4, 0.9 * nu}) {
      const double A = 3.0;
      const double root = std::pow(m * std::pow(eta, nu) / A, 1.0 / (nu - p));
      auto rho = [&](double h) { return A * std::pow(h, -p); };
      auto drho_dh = [&](double h) { return -p * A * std::pow(h, -p - 1.0); };
      for (double start : {0.55, 0.8, 0.99, 1.01, 1.3, 1.9}) {
        const double h = start * root;
        const double h_new = newton_smoothing_length(h, rho(h), drho_dh(h), m, eta, nu);
        EXPECT_NEAR(h_new / root, 1.0, 1e-13) << "nu " << nu << " p " << p << " start " << start;
      }
      EXPECT_DOUBLE_EQ(newton_smoothing_length(0.1 * root, rho(0.1 * root), drho_dh(0.1 * root),
                                               m, eta, nu),
                       0.2 * root);
      EXPECT_DOUBLE_EQ(newton_smoothing_length(10.0 * root, rho(10.0 * root),
                                               drho_dh(10.0 * root), m, eta, nu),
                       5.0 * root);
    }
  // Isolated: rho = m W(0) h^-nu-like self term falling faster than the target.
  const double h = 1.0, target = 0.7 * std::pow(1.2348, 3);
  EXPECT_DOUBLE_EQ(newton_smoothing_length(h, 0.5 * target, -10.0 * target, 0.7, 1.2348, 3), 2.0);
  EXPECT_DOUBLE_EQ(newton_smoothing_length(h, 2.0 * target, -10.0 * target, 0.7, 1.2348, 3), 0.5);
}

// The drifted h: exact for a volume changing at a constant rate of div v (ln V = D tau +
// R tau^2 / 2), and the second-order term held to ln(max volume change).
TEST(SmoothingLength, DriftFollowsTheVolumeToSecondOrderWithTheRateHeld) {
  const double L = std::log(1.4);
  for (int nu = 1; nu <= 3; ++nu) {
    EXPECT_DOUBLE_EQ(drifted_log_h_change(0.3, 0.0, 0.5, nu, L), 0.15 / nu);
    EXPECT_DOUBLE_EQ(drifted_log_h_change(0.3, -0.4, 0.5, nu, L), (0.15 - 0.05) / nu);
    EXPECT_DOUBLE_EQ(drifted_log_h_change(-2.0, 0.0, 0.1, nu, L), -0.2 / nu);
    // A rate from a short step over a long one: the second-order term stops at ln 1.4.
    EXPECT_DOUBLE_EQ(drifted_log_h_change(0.1, 1e3, 1.0, nu, L), (0.1 + L) / nu);
    EXPECT_DOUBLE_EQ(drifted_log_h_change(0.1, -1e3, 1.0, nu, L), (0.1 - L) / nu);
    EXPECT_EQ(drifted_log_h_change(5.0, 7.0, 0.0, nu, L), 0.0);
  }
}

// The viscosity switch: alpha jumps to alpha_loc = alpha_max S / (c^2 + S) when a converging
// flow steepens (div v falling), decays towards alpha_loc on H / (length c) otherwise, and
// stays in [alpha_min, alpha_max].
TEST(SphenixSwitches, ViscosityAlphaRisesInShocksAndDecaysElsewhere) {
  const SphenixSwitchParameters p;  // alpha in [0, 2], length 0.05
  const double H = 0.1, c = 1.0, dt = 1e-3;
  // div v from -1 to -11 in dt: S = H^2 1e4 = 100, alpha_loc = 2 * 100 / 101.
  EXPECT_NEAR(updated_viscosity_alpha(0.1, -11.0, -1.0, dt, H, c, p), 2.0 * 100.0 / 101.0,
              1e-14);
  // Diverging flow, or converging but slowing: alpha_loc = 0 and alpha decays implicitly.
  const double ratio = dt * p.length * c / H;
  EXPECT_NEAR(updated_viscosity_alpha(1.0, 5.0, -5.0, dt, H, c, p), 1.0 / (1.0 + ratio),
              1e-15);
  EXPECT_NEAR(updated_viscosity_alpha(1.0, -1.0, -5.0, dt, H, c, p), 1.0 / (1.0 + ratio),
              1e-15);
  // Half-life: after n steps of dt, (1 + ratio)^-n of the excess remains, for any dt.
  double alpha = 1.0;
  for (int k = 0; k < 1000; ++k) alpha = updated_viscosity_alpha(alpha, 0.0, 0.0, dt, H, c, p);
  EXPECT_NEAR(alpha, std::pow(1.0 + ratio, -1000.0), 1e-12);
  // A zero-length step (the start of the run) changes nothing.
  EXPECT_EQ(updated_viscosity_alpha(0.3, -11.0, -1.0, 0.0, H, c, p), 0.3);
  SphenixSwitchParameters floor = p;
  floor.alpha_min = 0.2;
  EXPECT_EQ(updated_viscosity_alpha(0.2, 1.0, 1.0, 10.0, H, c, floor), 0.2);
}

// The conduction switch grows with H lap(u) / sqrt(u), decays on H / v_sig and is switched off
// where the neighbourhood is fully viscous.
TEST(SphenixSwitches, DiffusionAlphaFollowsTheLaplacianAndIsLimitedInShocks) {
  const SphenixSwitchParameters p;  // beta_D 1, alpha_D in [0, 1], alpha_max 2
  const double H = 0.1, u = 4.0, dt = 1e-3, v_sig = 2.0;
  // Growth: dalpha/dt = 1 * 0.1 * 100 / 2 = 5, no decay from alpha_D = 0.
  EXPECT_NEAR(updated_diffusion_alpha(0.0, 100.0, u, dt, H, v_sig, 0.0, p), 5e-3, 1e-15);
  // Decay only: dalpha/dt = -0.5 * 2 / 0.1 = -10.
  EXPECT_NEAR(updated_diffusion_alpha(0.5, 0.0, u, dt, H, v_sig, 0.0, p), 0.5 - 1e-2, 1e-15);
  // Negative Laplacian (a local maximum of u): alpha_D does not go below its minimum.
  EXPECT_EQ(updated_diffusion_alpha(0.0, -1e6, u, dt, H, v_sig, 0.0, p), 0.0);
  // Neighbours with alpha = 1.5 of alpha_max = 2 allow at most 0.25; with alpha_max none.
  EXPECT_EQ(updated_diffusion_alpha(0.9, 0.0, u, 0.0, H, v_sig, 1.5, p), 0.25);
  EXPECT_EQ(updated_diffusion_alpha(0.9, 1e6, u, dt, H, v_sig, 2.0, p), 0.0);
}

// A small 3D Sod tube (equal-mass lattices, density ratio 8) for the run-level tests.
GasParticles sod_tube(int nx) {
  GasParticles g;
  auto add_lattice = [&](double x0, double x1, int n_per_unit, double rho, double P) {
    const double dx = 1.0 / n_per_unit;
    const int nx_ = static_cast<int>(std::lround((x1 - x0) * n_per_unit));
    const int ny = n_per_unit / 2;
    const double m = rho * dx * dx * dx;
    for (int i = 0; i < nx_; ++i)
      for (int j = 0; j < ny; ++j)
        for (int k = 0; k < ny; ++k) {
          g.x.push_back(x0 + (i + 0.5) * dx);
          g.y.push_back((j + 0.5) * dx);
          g.z.push_back((k + 0.5) * dx);
          g.vx.push_back(0);
          g.vy.push_back(0);
          g.vz.push_back(0);
          g.mass.push_back(m);
          g.h.push_back(1.2348 * dx);
          g.u.push_back(P / ((5.0 / 3.0 - 1.0) * rho));
          g.id.push_back(g.id.size() + 1);
        }
  };
  add_lattice(0.0, 1.0, nx, 1.0, 1.0);
  add_lattice(1.0, 2.0, nx / 2, 0.125, 0.1);
  return g;
}

SphSolverSettings sod_settings() {
  SphSolverSettings s;
  s.box.size = {2.0, 0.5, 0.5};
  s.box.periodic = true;
  s.box.dimension = 3;
  s.tree.task_cell_size = 100;
  s.tree.leaf_size = 16;
  return s;
}

double total_energy(const GasParticles& g) {
  double e = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    e += g.mass[i] * (0.5 * (g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i] + g.vz[i] * g.vz[i]) + g.u[i]);
  return e;
}

// Runs `steps` steps (global or individual); returns the final gas, predicted to the time
// reached.
GasParticles run_sod(int threads, int steps, bool global, double* energy_change = nullptr,
                     std::array<double, 4>* momentum = nullptr,
                     SphScheme scheme = SphScheme::classic) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  GasParticles initial = sod_tube(16);
  const double e0 = total_energy(initial);
  SphSolverSettings settings = sod_settings();
  settings.time.global_time_step = global;
  settings.sph.set_scheme(scheme);
  auto solver = make_sph_solver(initial, settings);
  solver->initialise();
  for (int s = 1; s <= steps; ++s) solver->step(s);
  GasParticles gas;
  solver->predict(settings.time.timeline.physical_time(solver->current_time()), gas);
  if (energy_change) *energy_change = (total_energy(gas) - e0) / e0;
  if (momentum) {
    std::array<double, 4> p{0, 0, 0, 0};
    for (std::size_t i = 0; i < gas.size(); ++i) {
      p[0] += gas.mass[i] * gas.vx[i];
      p[1] += gas.mass[i] * gas.vy[i];
      p[2] += gas.mass[i] * gas.vz[i];
      p[3] += gas.mass[i] * std::sqrt(gas.vx[i] * gas.vx[i] + gas.vy[i] * gas.vy[i] +
                                      gas.vz[i] * gas.vz[i]);
    }
    *momentum = p;
  }
  return gas;
}

TEST(SphRun, BitwiseIdenticalForOneAndTwoThreads) {
  const GasParticles one = run_sod(1, 15, false);
  const GasParticles two = run_sod(2, 15, false);
  test_support::expect_same_gas(one, two);
}

// Sod: linear momentum stays zero to round-off (measured |p_x| / sum m|v| = 6.8e-16); total
// energy changes by less than the bound measured for this setup (-5.5e-5 after 40 steps with
// CFL 0.1; bound 2e-4, docs/accuracy.md).
TEST(SphRun, SodConservesMomentumToRoundOffAndEnergyWithinBound) {
  double de = 0;
  std::array<double, 4> p{};
  run_sod(2, 40, true, &de, &p);
  EXPECT_GT(p[3], 0.0);
  EXPECT_LT(std::abs(p[0]), 1e-13 * p[3]);
  EXPECT_LT(std::abs(p[1]), 1e-13 * p[3]);
  EXPECT_LT(std::abs(p[2]), 1e-13 * p[3]);
  std::printf("Sod 16: relative energy change after 40 steps %.3e, |p_x|/sum m|v| %.3e\n", de,
              std::abs(p[0]) / p[3]);
  EXPECT_LT(std::abs(de), 2e-4);
}

TEST(SphRun, SphenixBitwiseIdenticalForOneAndTwoThreads) {
  const GasParticles one = run_sod(1, 15, false, nullptr, nullptr, SphScheme::sphenix);
  const GasParticles two = run_sod(2, 15, false, nullptr, nullptr, SphScheme::sphenix);
  test_support::expect_same_gas(one, two);
}

// SPHENIX on the same Sod tube: momentum to round-off; energy within the bound measured for
// this setup (-5.4e-5 after 40 steps; bound 1e-4, docs/accuracy.md). Conduction conserves
// energy exactly pair by pair, so the change is the time integration's.
TEST(SphRun, SphenixSodConservesMomentumToRoundOffAndEnergyWithinBound) {
  double de = 0;
  std::array<double, 4> p{};
  run_sod(2, 40, true, &de, &p, SphScheme::sphenix);
  EXPECT_GT(p[3], 0.0);
  EXPECT_LT(std::abs(p[0]), 1e-13 * p[3]);
  EXPECT_LT(std::abs(p[1]), 1e-13 * p[3]);
  EXPECT_LT(std::abs(p[2]), 1e-13 * p[3]);
  std::printf("Sod 16, SPHENIX: relative energy change after 40 steps %.3e, |p_x|/sum m|v| %.3e\n",
              de, std::abs(p[0]) / p[3]);
  EXPECT_LT(std::abs(de), 1e-4);
}

}  // namespace
