// The SPH engine against brute force, the symmetry of the pair forces, conservation and
// thread-count independence.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "gas_comparison.hpp"
#include "physics/hydro/sph_equations.hpp"
#include "tasks/sph_solver.hpp"
#include "traversal/neighbour_loops.hpp"

using namespace kestrel;

namespace {

// Random particles with h spread over a factor of 10.
GasParticles random_gas(std::size_t n, int dim, double box_size, unsigned seed) {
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
    g.h[i] = spacing * std::pow(10.0, unit(rng));  // 1 to 10 mean spacings
    g.u[i] = 1.0 + unit(rng);
    g.id[i] = i + 1;
  }
  return g;
}

struct BruteForce {
  std::vector<double> rho, omega, div_v, P, ax, ay, az, du_dt;
};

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
  std::vector<double> c(n), balsara(n), curl(n);
  auto density = [&](std::size_t i, std::size_t j, const PairSeparation& sep) {
    const double H = K::gamma * g.h[i];
    return density_pair<K>(sep, KernelScale<K>::from_h(g.h[i]), H * H, g.mass[j],
                           RelativeVelocity{g.vx[i] - g.vx[j], g.vy[i] - g.vy[j],
                                            g.vz[i] - g.vz[j]});
  };
  double h_max = 0;
  for (double h : g.h) h_max = std::max(h_max, h);
  const int images = box.periodic ? static_cast<int>(std::ceil(K::gamma * h_max / box.size[0])) : 0;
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
  gather_brute_force<ForceIncrement>(box, images, n, pos, force, [&](std::size_t i, const ForceIncrement& f) {
    b.ax[i] = f.ax;
    b.ay[i] = f.ay;
    b.az[i] = f.az;
    b.du_dt[i] = f.du_dt;
  });
  return b;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

template <SphKernel K>
void compare_with_brute_force(bool periodic) {
  constexpr int dim = K::dimension;
  SCOPED_TRACE(std::string(K::name) + " in " + std::to_string(dim) + "D, " +
               (periodic ? "periodic" : "open"));
  const std::size_t n = dim == 1 ? 100 : dim == 2 ? 150 : 180;
  GasParticles gas = random_gas(n, dim, 1.0, 42u + dim);
  SphSolverSettings s;
  s.box.size = {1.0, 1.0, 1.0};
  s.box.periodic = periodic;
  s.box.dimension = dim;
  s.iterate_h = false;   // compare at the given h
  s.min_neighbours = 0;  // sparse random sets are fine here
  s.tree.task_cell_size = 64;
  s.tree.leaf_size = 8;
  s.tree.max_top_level_cells = 8;
  s.sph.kernel = K::choice;
  auto solver = make_sph_solver(gas, s);
  solver->initialise();  // sorts `gas` into tree order and gives it the first half kick
  const SphFields& f = solver->fields();
  GasParticles at_start;  // the state the forces were computed from
  solver->predict(0.0, at_start, nullptr);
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
                     std::array<double, 4>* momentum = nullptr) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  GasParticles initial = sod_tube(16);
  const double e0 = total_energy(initial);
  SphSolverSettings settings = sod_settings();
  settings.time.global_time_step = global;
  auto solver = make_sph_solver(initial, settings);
  solver->initialise();
  for (int s = 1; s <= steps; ++s) solver->step(s);
  GasParticles gas;
  solver->predict(settings.time.timeline.physical_time(solver->current_time()), gas, nullptr);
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

// Sod: linear momentum stays zero to round-off (measured |p_x| / sum m|v| = 8.7e-16); total
// energy changes by less than the bound measured for this setup (-6.2e-5 after 40 steps with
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

}  // namespace
