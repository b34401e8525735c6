// Individual time steps: two populations stepping in their own bins, active-only steps against
// a brute-force evaluation of everything at the current time, the limiter's invariant, and
// independence of the thread count.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <utility>

#include "gas_comparison.hpp"
#include "physics/conserved_quantities.hpp"
#include "physics/hydro/sph_equations.hpp"
#include "tasks/sph_solver.hpp"
#include "tasks/task_kinds.hpp"
#include "traversal/neighbour_loops.hpp"

using namespace kestrel;

namespace {

using Kernel = CubicSpline<3>;

// A slightly perturbed cubic lattice in the unit periodic box moving with bulk_velocity: hot
// (u_hot) where x < 0.25 and cold (u_cold) elsewhere, or hot only within `hot_radius` of the
// centre when that is positive.
GasParticles two_temperature_box(int n_side, double u_hot, double u_cold, double hot_radius = 0,
                                 std::array<double, 3> bulk_velocity = {0, 0, 0}) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.1, 0.1);
  GasParticles g;
  const std::size_t n = static_cast<std::size_t>(n_side) * n_side * n_side;
  g.resize(n);
  const double dx = 1.0 / n_side;
  std::size_t k = 0;
  for (int a = 0; a < n_side; ++a)
    for (int b = 0; b < n_side; ++b)
      for (int c = 0; c < n_side; ++c, ++k) {
        g.x[k] = (a + 0.5 + jitter(rng)) * dx;
        g.y[k] = (b + 0.5 + jitter(rng)) * dx;
        g.z[k] = (c + 0.5 + jitter(rng)) * dx;
        g.vx[k] = bulk_velocity[0];
        g.vy[k] = bulk_velocity[1];
        g.vz[k] = bulk_velocity[2];
        g.mass[k] = 1.0 / static_cast<double>(n);
        g.h[k] = 1.2348 * dx;
        const double rx = g.x[k] - 0.5, ry = g.y[k] - 0.5, rz = g.z[k] - 0.5;
        const bool hot = hot_radius > 0 ? rx * rx + ry * ry + rz * rz < hot_radius * hot_radius
                                        : g.x[k] < 0.25;
        g.u[k] = hot ? u_hot : u_cold;
        g.id[k] = k + 1;
      }
  return g;
}

SphSolverSettings box_settings(bool limiter, int task_cell_size = 64) {
  SphSolverSettings s;
  s.box.size = {1.0, 1.0, 1.0};
  s.box.periodic = true;
  s.box.dimension = 3;
  s.tree.task_cell_size = task_cell_size;
  s.tree.leaf_size = std::min(16, task_cell_size);
  s.tree.max_top_level_cells = 4;
  s.time.timeline = Timeline(0.0, 1.0);
  s.time.dt_max = 1.0;
  s.time.limiter = limiter;
  return s;
}

double now_of(const HydroSolver& solver, const SphSolverSettings& s) {
  return s.time.timeline.physical_time(solver.current_time());
}

// Density and force of the particles marked `active`, summed over every particle and periodic
// image at the positions and velocities of `g` (the state predicted to now), with the
// solver's own smoothing lengths `h` and density-loop results (for inactive partners: those of
// their last density loop, which the solver uses by design).
// With `ended_step` (each particle's step in ticks before the step: for the active ones the
// step that ended), also the neighbour-consistent kick's correction of the second half kick:
// sum over the active j of (1 - min(1, step_j / step_i)) (F(i as its neighbours saw it, j) -
// F(i now, j)).
struct Reference {
  std::vector<double> rho, ax, ay, az, du_dt;
  std::vector<double> kick_ax, kick_ay, kick_az, kick_du_dt;
};

Reference brute_force_active(const GasParticles& g, const std::vector<double>& h,
                             const SphFields& f, const std::vector<char>& active,
                             const SphSolverSettings& s,
                             const std::vector<IntegerTime>& ended_step = {}) {
  const std::size_t n = g.size();
  Reference r;
  for (auto* a : {&r.rho, &r.ax, &r.ay, &r.az, &r.du_dt, &r.kick_ax, &r.kick_ay, &r.kick_az,
                  &r.kick_du_dt})
    a->assign(n, 0.0);
  const ViscosityParameters visc{s.sph.viscosity_alpha, s.sph.viscosity_beta};
  auto fp = [&](std::size_t i) {
    return force_particle<Kernel>(h[i], f.rho[i], f.P[i], f.omega[i], f.c[i], f.balsara[i]);
  };
  // The velocities at now: for active particles as the drift predicted them (they have been
  // kicked since), for the others from their kicked velocities.
  auto vx = [&](std::size_t j) { return active[j] ? f.vx_pred[j] : g.vx[j]; };
  auto vy = [&](std::size_t j) { return active[j] ? f.vy_pred[j] : g.vy[j]; };
  auto vz = [&](std::size_t j) { return active[j] ? f.vz_pred[j] : g.vz[j]; };
  for (std::size_t i = 0; i < n; ++i) {
    if (!active[i]) continue;
    const double H = Kernel::gamma * h[i];
    DensityIncrement d{};
    ForceIncrement a{}, kick{};
    const auto pi = fp(i);
    const bool correct = !ended_step.empty() && ended_step[i] > 0;
    const double seen_h = correct ? 1.0 / f.seen_h_inv[i] : h[i];
    const ForceParticle<Kernel> seen{KernelScale<Kernel>::from_h(seen_h),
                                     Kernel::gamma * Kernel::gamma * seen_h * seen_h,
                                     0.5 * Kernel::gamma * seen_h,
                                     correct ? f.seen_pressure_term[i] : 0.0,
                                     correct ? f.seen_rho[i] : 0.0,
                                     correct ? f.seen_c[i] : 0.0,
                                     correct ? f.seen_balsara[i] : 0.0};
    for (int sx = -1; sx <= 1; ++sx)
      for (int sy = -1; sy <= 1; ++sy)
        for (int sz = -1; sz <= 1; ++sz)
          for (std::size_t j = 0; j < n; ++j) {
            const double dx = g.x[i] - (g.x[j] + sx), dy = g.y[i] - (g.y[j] + sy),
                         dz = g.z[i] - (g.z[j] + sz);
            const PairSeparation sep{dx, dy, dz, dx * dx + dy * dy + dz * dz};
            const RelativeVelocity v{vx(i) - vx(j), vy(i) - vy(j), vz(i) - vz(j)};
            accumulate(d, density_pair<Kernel>(sep, KernelScale<Kernel>::from_h(h[i]), H * H,
                                               g.mass[j], v));
            const ForceIncrement now = force_pair<Kernel>(sep, pi, fp(j), g.mass[j], v, visc);
            accumulate(a, now);
            if (correct) {
              const double stale =
                  active[j] ? 1.0 - std::min(1.0, static_cast<double>(ended_step[j]) /
                                                      static_cast<double>(ended_step[i]))
                            : 0.0;
              const ForceIncrement then = force_pair<Kernel>(sep, seen, fp(j), g.mass[j], v, visc);
              kick.ax += stale * (then.ax - now.ax);
              kick.ay += stale * (then.ay - now.ay);
              kick.az += stale * (then.az - now.az);
              kick.du_dt += stale * (then.du_dt - now.du_dt);
            }
          }
    r.rho[i] = d.rho;
    r.ax[i] = a.ax;
    r.ay[i] = a.ay;
    r.az[i] = a.az;
    r.du_dt[i] = a.du_dt;
    r.kick_ax[i] = kick.ax;
    r.kick_ay[i] = kick.ay;
    r.kick_az[i] = kick.az;
    r.kick_du_dt[i] = kick.du_dt;
  }
  return r;
}

// A hot slab (u = 100, a quarter of the box) next to cold gas (u = 1): sound speeds differ by 10, so the bins by
// about 3. Small task cells, so that many cells only hold sleeping particles. Without the
// limiter each population keeps its own bins; every step updates exactly
// the particles whose step ends, leaves the others' kicked velocities and energies untouched,
// and gives the active ones the density and force that a brute-force sum over all particles
// at the current time gives. The whole box moves (Galilean invariance), so a sleeping
// neighbour read where it was, not where it is, shows.
TEST(IndividualSteps, PopulationsStepInTheirOwnBinsAndActiveStepsMatchBruteForce) {
  GasParticles gas = two_temperature_box(12, 100.0, 1.0, 0.0, {2.0, -1.5, 1.0});
  SphSolverSettings s = box_settings(false, 16);
  // Every Newton step on h sums again, so that rho is the summation at the final h, to
  // round-off (the linearised steps' rho: the next test).
  s.sph.h_tolerance_linearised = 0.0;
  auto solver = make_sph_solver(gas, s);
  solver->initialise();
  const SphFields& f = solver->fields();
  auto bins_of = [&](bool hot) {
    int lo = max_time_bin, hi = 0;
    for (std::size_t i = 0; i < gas.size(); ++i)
      if ((gas.u[i] > 10.0) == hot) {
        lo = std::min(lo, int{f.time_bin[i]});
        hi = std::max(hi, int{f.time_bin[i]});
      }
    return std::pair{lo, hi};
  };
  const auto [hot_lo, hot_hi] = bins_of(true);
  const auto [cold_lo, cold_hi] = bins_of(false);
  std::printf("bins: hot %d..%d, cold %d..%d\n", hot_lo, hot_hi, cold_lo, cold_hi);
  EXPECT_LE(hot_hi + 2, cold_hi);  // the cold far side steps at least 4 times longer

  int checked_with_cold_active = 0, steps = 0, corrected = 0;
  std::uint64_t updates = 0;
  while (checked_with_cold_active < 2 && steps < 100) {
    // What should happen, by particle ID.
    std::map<std::uint64_t, bool> will_be_active, slow;
    std::map<std::uint64_t, std::array<double, 4>> kicked;
    std::map<std::uint64_t, IntegerTime> step_before;
    const IntegerTime next = solver->next_end();
    for (std::size_t i = 0; i < gas.size(); ++i) {
      will_be_active[gas.id[i]] = f.ti_end[i] == next;
      step_before[gas.id[i]] = f.ti_end[i] - f.ti_begin[i];
      slow[gas.id[i]] = f.time_bin[i] >= hot_hi + 2;
      kicked[gas.id[i]] = {gas.vx[i], gas.vy[i], gas.vz[i], gas.u[i]};
    }
    solver->step(++steps);
    ASSERT_EQ(solver->current_time(), next);
    std::vector<char> active(gas.size());
    std::vector<IntegerTime> ended_step(gas.size());
    bool cold_active = false;
    std::uint64_t n_active = 0;
    for (std::size_t i = 0; i < gas.size(); ++i) {
      active[i] = will_be_active.at(gas.id[i]);
      ended_step[i] = step_before.at(gas.id[i]);
      n_active += active[i] ? 1 : 0;
      if (active[i]) {
        ASSERT_EQ(f.ti_begin[i], next) << "particle " << gas.id[i];
        ASSERT_EQ(f.ti_end[i], next + ticks_of_bin(f.time_bin[i]));
        cold_active = cold_active || slow.at(gas.id[i]);
      } else {
        const auto& k = kicked.at(gas.id[i]);
        ASSERT_EQ(gas.vx[i], k[0]);
        ASSERT_EQ(gas.vy[i], k[1]);
        ASSERT_EQ(gas.vz[i], k[2]);
        ASSERT_EQ(gas.u[i], k[3]);
        ASSERT_GT(f.ti_end[i], next);
      }
    }
    ASSERT_EQ(n_active, solver->last_step().active);
    updates += n_active;
    // Brute force on the first step and whenever the slow (far cold) particles are active.
    if (steps == 1 || cold_active) {
      GasParticles now;
      solver->predict(now_of(*solver, s), now);
      const Reference r = brute_force_active(now, gas.h, f, active, s, ended_step);
      double a_scale = 0, du_scale = 0;
      for (std::size_t i = 0; i < gas.size(); ++i) {
        a_scale = std::max({a_scale, std::abs(r.ax[i]), std::abs(r.ay[i]), std::abs(r.az[i])});
        du_scale = std::max(du_scale, std::abs(r.du_dt[i]));
      }
      for (std::size_t i = 0; i < gas.size(); ++i) {
        if (!active[i]) continue;
        ASSERT_NEAR(f.rho[i], r.rho[i], 1e-12 * r.rho[i]) << "step " << steps << " ID " << gas.id[i];
        ASSERT_NEAR(f.ax[i], r.ax[i], 1e-11 * a_scale) << "step " << steps << " ID " << gas.id[i];
        ASSERT_NEAR(f.ay[i], r.ay[i], 1e-11 * a_scale) << "step " << steps << " ID " << gas.id[i];
        ASSERT_NEAR(f.az[i], r.az[i], 1e-11 * a_scale) << "step " << steps << " ID " << gas.id[i];
        ASSERT_NEAR(f.du_dt[i], r.du_dt[i], 1e-11 * du_scale) << "step " << steps << " ID " << gas.id[i];
        // The neighbour-consistent kick's correction (zero where no neighbour has a shorter
        // step, and on the first step).
        ASSERT_NEAR(f.kick_correction_ax[i], r.kick_ax[i], 1e-11 * a_scale) << "step " << steps << " ID " << gas.id[i];
        ASSERT_NEAR(f.kick_correction_ay[i], r.kick_ay[i], 1e-11 * a_scale) << "step " << steps << " ID " << gas.id[i];
        ASSERT_NEAR(f.kick_correction_az[i], r.kick_az[i], 1e-11 * a_scale) << "step " << steps << " ID " << gas.id[i];
        ASSERT_NEAR(f.kick_correction_du_dt[i], r.kick_du_dt[i], 1e-11 * du_scale) << "step " << steps << " ID " << gas.id[i];
        const double k = std::max({std::abs(r.kick_ax[i]), std::abs(r.kick_ay[i]),
                                   std::abs(r.kick_az[i])});
        if (k > 1e-6 * a_scale) ++corrected;
      }
      if (cold_active) ++checked_with_cold_active;
    }
  }
  // The slow particles' first step ends at 2^(hot bin + 2 or more); the expansion of the hot
  // half then shortens most of their steps.
  EXPECT_GE(checked_with_cold_active, 1);
  // Cold particles next to the hot ones step longer than their hot neighbours: their second
  // half kicks are corrected.
  std::printf("%d second half kicks corrected in the checked steps\n", corrected);
  EXPECT_GT(corrected, 0);
  // The hot half steps every time, the cold half rarely: well under N x steps.
  const double fraction =
      static_cast<double>(updates) / (static_cast<double>(steps) * static_cast<double>(gas.size()));
  std::printf("%d steps, %llu updates (%.3f of N x steps)\n", steps,
              static_cast<unsigned long long>(updates), fraction);
  EXPECT_LT(fraction, 0.75);
}

// The same box with the default SPH:h_tolerance_linearised: a Newton step on h below it is
// taken without another density sum, rho following h to first order. Each active particle's
// rho then differs from the summation at its h by the step's second-order term only: at
// most 1e-5 of rho for steps below 1e-3 (measured 2026-12-25: at most 5.3e-7, in the 1,040
// of the 1,872 active densities of three steps that came from such a step), and some do (or
// the test could not fail).
TEST(IndividualSteps, LinearisedSmoothingLengthStepsKeepRhoToSecondOrder) {
  GasParticles gas = two_temperature_box(12, 100.0, 1.0, 0.0, {2.0, -1.5, 1.0});
  const SphSolverSettings s = box_settings(false, 16);
  ASSERT_GT(s.sph.h_tolerance_linearised, s.sph.h_tolerance);
  auto solver = make_sph_solver(gas, s);
  solver->initialise();
  const SphFields& f = solver->fields();
  double largest = 0.0;
  int linearised = 0, checked = 0;
  for (int step = 1; step <= 3; ++step) {
    const IntegerTime next = solver->next_end();
    std::vector<char> active(gas.size());
    for (std::size_t i = 0; i < gas.size(); ++i) active[i] = f.ti_end[i] == next;
    solver->step(step);
    GasParticles now;
    solver->predict(now_of(*solver, s), now);
    const Reference r = brute_force_active(now, gas.h, f, active, s);
    for (std::size_t i = 0; i < gas.size(); ++i) {
      if (!active[i]) continue;
      const double error = std::abs(f.rho[i] - r.rho[i]) / r.rho[i];
      largest = std::max(largest, error);
      linearised += error > 1e-12 ? 1 : 0;
      ++checked;
    }
  }
  std::printf("MEASURED %d of %d active densities from a linearised step, largest relative "
              "difference %.3g\n", linearised, checked, largest);
  EXPECT_GT(linearised, 0);
  EXPECT_LT(largest, 1e-5);
}

// A hot sphere in a cold box (sound speeds differ by 30): after every step, no particle that
// was just active has a sleeping neighbour in a bin more than W above its own (the wake-up
// bins: W = 1, the default, and W = 2, with the limiter's L = 2, and W = L = 1; that is
// TimeIntegration:time_step_limiter_wake_up_ratio 2 and 4, time_step_limiter_ratio 4 and 2),
// unless that neighbour was woken to end its step no later than the active particle's next
// step end; and some neighbours sit exactly W bins above (the limit is reached, not stricter
// than asked). Fails for W = 1 if the wake-up follows L = 2 instead.
TEST(IndividualSteps, LimiterWakesSleepingNeighbours) {
  for (auto [limiter, wake_up] : {std::pair{2, 1}, std::pair{2, 2}, std::pair{1, 1}}) {
    GasParticles gas = two_temperature_box(12, 900.0, 1.0, 0.15);
    SphSolverSettings s = box_settings(true);
    s.time.limiter_bins = limiter;
    s.time.wake_up_bins = wake_up;
    auto solver = make_sph_solver(gas, s);
    solver->initialise();
    const SphFields& f = solver->fields();
    std::uint64_t woken = 0, at_limit = 0;
    for (int step = 1; step <= 40; ++step) {
      solver->step(step);
      woken += solver->last_step().woken;
      const IntegerTime now = solver->current_time();
      GasParticles at;
      solver->predict(now_of(*solver, s), at);
      for (std::size_t i = 0; i < gas.size(); ++i) {
        if (f.ti_begin[i] != now) continue;  // only the particles just active
        const double H2 = Kernel::gamma * Kernel::gamma * at.h[i] * at.h[i];
        for (std::size_t j = 0; j < gas.size(); ++j) {
          double dx = std::remainder(at.x[i] - at.x[j], 1.0);
          double dy = std::remainder(at.y[i] - at.y[j], 1.0);
          double dz = std::remainder(at.z[i] - at.z[j], 1.0);
          if (dx * dx + dy * dy + dz * dz >= H2 || f.ti_begin[j] == now) continue;
          const bool limited = f.time_bin[j] <= f.time_bin[i] + wake_up;
          const bool wakes_in_time = f.ti_end[j] <= now + ticks_of_bin(f.time_bin[i]);
          at_limit += f.time_bin[j] == f.time_bin[i] + wake_up;
          ASSERT_TRUE(limited || wakes_in_time)
              << "L = " << limiter << ", W = " << wake_up << ", step " << step << ": ID "
              << gas.id[j] << " in bin " << int{f.time_bin[j]} << " (step end " << f.ti_end[j]
              << ") next to ID " << gas.id[i] << " in bin " << int{f.time_bin[i]} << " at "
              << now;
        }
      }
    }
    std::printf("L = %d, W = %d: limiter woke %llu particles in 40 steps; %llu neighbour "
                "pairs at the limit\n",
                limiter, wake_up, static_cast<unsigned long long>(woken),
                static_cast<unsigned long long>(at_limit));
    EXPECT_GT(woken, 0u);
    EXPECT_GT(at_limit, 0u);
  }
}

GasParticles run_hot_sphere(int threads, int steps) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  GasParticles gas = two_temperature_box(12, 900.0, 1.0, 0.15);
  const SphSolverSettings s = box_settings(true);
  auto solver = make_sph_solver(gas, s);
  solver->initialise();
  for (int step = 1; step <= steps; ++step) solver->step(step);
  return gas;
}

TEST(IndividualSteps, BitwiseIdenticalForOneAndTwoThreads) {
  const GasParticles one = run_hot_sphere(1, 30);
  const GasParticles two = run_hot_sphere(2, 30);
  test_support::expect_same_gas(one, two);
}

// The statistics' totals (predicted_totals) are those of predict()'s gas at any time between
// steps, when the cells were last drifted at different times: the same sums in the same order
// (the angular momentum to round-off: the compiler may fuse its cross products differently).
// A moving hot sphere, so momentum and angular momentum are not zero, in cells small enough
// that some are not drifted in a step. With each cell's dt taken from the step's time instead
// of the cell's last drift, the angular momentum check fails (tried).
TEST(IndividualSteps, PredictedTotalsAreThoseOfThePredictedGas) {
  GasParticles gas = two_temperature_box(16, 900.0, 1.0, 0.1, {0.3, -0.2, 0.1});
  const SphSolverSettings s = box_settings(true, 16);
  auto solver = make_sph_solver(gas, s);
  solver->initialise();
  int checked_with_stale_cells = 0;
  for (int step = 1; step <= 12; ++step) {
    solver->step(step);
    const double now = now_of(*solver, s);
    const double t = 0.5 * (now + s.time.timeline.physical_time(solver->next_end()));
    ParticleStore predicted;
    solver->predict(t, predicted.gas);
    const ConservedQuantities want = conserved_quantities(predicted);
    const ConservedQuantities got = solver->predicted_totals(t);
    EXPECT_EQ(got.mass_gas, want.mass_gas);
    EXPECT_EQ(got.kinetic_energy, want.kinetic_energy);
    EXPECT_EQ(got.internal_energy, want.internal_energy);
    double l_scale = 0;  // sum of m |x| |v|
    for (std::size_t i = 0; i < predicted.gas.size(); ++i)
      l_scale += predicted.gas.mass[i] *
                 std::hypot(predicted.gas.x[i], predicted.gas.y[i], predicted.gas.z[i]) *
                 std::hypot(predicted.gas.vx[i], predicted.gas.vy[i], predicted.gas.vz[i]);
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(got.momentum[d], want.momentum[d]);
      EXPECT_NEAR(got.angular_momentum[d], want.angular_momentum[d], 1e-13 * l_scale);
    }
    checked_with_stale_cells += solver->last_step().active < gas.size() ? 1 : 0;
  }
  EXPECT_GT(checked_with_stale_cells, 0);  // some cells were not drifted to the step
}

// A smooth compression and expansion wave, v_x = A sin(2 pi x), global steps: between density
// loops a particle's h follows its volume, d ln h / dt = (div v) / nu (h ~ rho^(-1/nu)), with
// div v changing at the rate of its last two loops, and that drifted h, which predict()
// reports and the density loop starts from, is much closer to the h that loop converges to
// than the h of the loop before: ratio 0.004 measured (0.019 to first order in the step; 2.0
// with the sign of the drift wrong, as it was until 2026-12-18).
TEST(IndividualSteps, DriftedSmoothingLengthFollowsTheVolumeChange) {
  GasParticles gas = two_temperature_box(12, 1.0, 1.0);
  constexpr double pi = 3.14159265358979323846;
  for (std::size_t i = 0; i < gas.size(); ++i) gas.vx[i] = 0.3 * std::sin(2.0 * pi * gas.x[i]);
  SphSolverSettings s = box_settings(false, 16);
  s.time.global_time_step = true;
  auto solver = make_sph_solver(gas, s);
  solver->initialise();
  double drifted_error = 0, change = 0;
  for (int step = 1; step <= 5; ++step) {
    const std::vector<double> h_before = gas.h;
    GasParticles drifted;
    solver->predict(s.time.timeline.physical_time(solver->next_end()), drifted);
    solver->step(step);
    for (std::size_t i = 0; i < gas.size(); ++i) {
      drifted_error += std::abs(std::log(drifted.h[i] / gas.h[i]));
      change += std::abs(std::log(h_before[i] / gas.h[i]));
    }
  }
  const double samples = 5.0 * static_cast<double>(gas.size());
  std::printf("mean |ln h change| per step %.3e, of the drifted h %.3e (ratio %.3f)\n",
              change / samples, drifted_error / samples, drifted_error / change);
  EXPECT_GT(change / samples, 1e-3);  // the wave moves h measurably
  EXPECT_LT(drifted_error, 0.01 * change);  // fails to first order
}

// What another solver that follows the gas (gravity) is told: after the first call (every
// particle) only the particles whose trajectory changed. A follower that keeps each particle's
// last reported position and drift velocity and moves it on that straight line must find every
// particle where predict() puts it, in the step (where the gravity solver takes them, in the
// co-scheduled tasks' call) and between steps (where it takes them for a step of collisionless
// particles alone), through kicks, wake-ups, a uniform gravitational field and rebuilds.
TEST(IndividualSteps, ChangedTrajectoriesAreAllAFollowerOfTheGasNeeds) {
  GasParticles gas = two_temperature_box(12, 900.0, 1.0, 0.15, {0.3, -0.2, 0.1});
  SphSolverSettings s = box_settings(true);
  s.gravity.on = true;
  s.gravity.softening = 0.01;
  auto solver = make_sph_solver(gas, s);
  const auto g = solver->gravity_accelerations();  // kept (nobody else writes them)
  std::fill(g[2].begin(), g[2].end(), -2.0);
  const SphFields& f = solver->fields();
  const std::size_t n = gas.size();
  struct Line {
    double t = -1, x = 0, y = 0, z = 0, wx = 0, wy = 0, wz = 0;
  };
  std::vector<Line> follower(n);  // by initial-conditions index
  ParticleTrajectories changed;
  auto take = [&](double t) {
    solver->take_changed_trajectories(t, changed);
    for (std::size_t m = 0; m < changed.index.size(); ++m)
      follower[f.ic_index[changed.index[m]]] = {t,           changed.x[m],  changed.y[m],
                                                changed.z[m], changed.wx[m], changed.wy[m],
                                                changed.wz[m]};
    return changed.index.size();
  };
  // The largest distance between the follower's particle and predict()'s (periodic box).
  auto largest_miss = [&](double t) {
    GasParticles at;
    solver->predict(t, at);
    double worst = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Line& l = follower[f.ic_index[i]];
      if (l.t < 0) return std::numeric_limits<double>::infinity();  // never reported
      const double dt = t - l.t;
      worst = std::max({worst, std::abs(std::remainder(l.x + l.wx * dt - at.x[i], 1.0)),
                        std::abs(std::remainder(l.y + l.wy * dt - at.y[i], 1.0)),
                        std::abs(std::remainder(l.z + l.wz * dt - at.z[i], 1.0))});
    }
    return worst;
  };
  EXPECT_EQ(take(0.0), n);
  solver->initialise();
  EXPECT_EQ(take(0.0), n);  // every particle was kicked
  std::uint64_t woken = 0, rebuilds = 0, sparse = 0;
  double worst = 0;
  for (int step = 1; step <= 40; ++step) {
    std::size_t taken = 0;
    const HydroSolver::CoScheduledTasks follow = [&](TaskGraph& graph) {
      const double t = now_of(*solver, s);
      taken = take(t);
      worst = std::max(worst, largest_miss(t));
      return graph.add(task_kinds::index<task_kinds::GravityDone>, 0, {});
    };
    solver->step(step, follow);
    woken += solver->last_step().woken;
    rebuilds += solver->last_step().rebuilt;
    sparse += taken < n / 4;
    if (step % 3 == 0) {  // between steps, halfway to the next
      const double t = 0.5 * (now_of(*solver, s) +
                              s.time.timeline.physical_time(solver->next_end()));
      take(t);
      worst = std::max(worst, largest_miss(t));
    }
  }
  std::printf("40 steps: %llu woken, %llu rebuilds, %llu steps with < N/4 changed, largest miss "
              "%.3g\n",
              static_cast<unsigned long long>(woken), static_cast<unsigned long long>(rebuilds),
              static_cast<unsigned long long>(sparse), worst);
  EXPECT_GT(woken, 0u);
  EXPECT_GT(sparse, 10u);
  EXPECT_LT(worst, 1e-13);
}

}  // namespace
