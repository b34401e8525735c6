// The SPH solver's implementation, SphSolverImpl<Kernel>: rebuilds of the cell tree, the task
// graph of each step, and the task bodies. Included only by tasks/sph_solver_{1,2,3}d.cpp, which
// instantiate it for the kernels of one dimension each (three translation units, so that a
// build compiles them in parallel).
// The bodies call the neighbour loops (src/traversal) with the pair functions of
// src/physics/hydro; every task writes only the particles of its own task cell.
//
// Time integration (docs/physics.md, "Individual time steps"): every particle steps on the
// integer timeline in its own power-of-two bin with kick-drift-kick. A step of the solver goes
// to the earliest end of a particle's step, `now`. The cells holding particles whose step ends
// at `now` are active; they and their neighbour cells are drifted to `now` (lazily: a cell
// nobody reads stays where it was); the active particles get densities and forces, the second
// half kick of the step that ended, a new bin, and the first half kick of the next step.
// Velocities and energies of every particle are predicted from the kicked values,
//   v(t) = v_kicked + a (t - t_mid),  t_mid = (t_begin + t_end) / 2,
// so an inactive neighbour is read at the current time without being touched. Its h, density,
// pressure and force factors stay those of its last density loop, the ones its own du/dt was
// computed with: the pair terms an active particle gets from it then match what it gave
// itself, which conserves energy far better than predicting them (docs/physics.md). What a
// neighbour with a shorter step took of the pair with those old factors for most of the step,
// the particle's own second half kick takes too (the neighbour-consistent kick,
// kick_correction; TimeIntegration:neighbour_consistent_kick).
// The time-step limiter (Saitoh & Makino 2009): an active particle's bin is at most L above
// its neighbours' smallest (L = 2 by default, TimeIntegration:time_step_limiter_ratio = 2^L),
// and a sleeping neighbour whose bin is more than W <= L above an active particle's new bin is
// woken (W = 1 by default, time_step_limiter_wake_up_ratio = 2^W): its step is cut to end at
// the active particle's next step end, with its kick corrected (the half kick it got was for
// the longer step).
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "core/error.hpp"
#include "tasks/parallel_permute.hpp"
#include "tasks/sph_solver.hpp"
#include "tasks/task_graph.hpp"
#include "tasks/task_kinds.hpp"
#include "traversal/neighbour_loops.hpp"

namespace kestrel::sph_detail {

namespace kinds = task_kinds;

template <class Kind>
constexpr int kind_of = kinds::index<Kind>;

// What a task cell found during a step; read after the graph in cell order, so messages and
// the first error do not depend on scheduling.
struct CellReport {
  std::string error;
  std::vector<std::string> warnings;
  bool tree_limited = false;  // some h wanted to grow beyond what the tree was built for
  std::uint64_t interactions = 0;
  std::uint64_t active = 0, woken = 0;
  std::uint64_t few_neighbours = 0;   // particles below min_neighbours
  std::string first_few_neighbours;   // the first of them
  int min_bin = max_time_bin + 1, max_bin = -1;  // of the steps that ended

  void reset() { *this = CellReport{}; }
};

// What each task cell knows about its particles, written only by the cell's own tasks.
struct CellState {
  IntegerTime ti_drift = 0;    // its particles' positions are at this time
  IntegerTime ti_end_min = 0;  // the earliest end of its particles' steps
  int min_new_bin = max_time_bin + 1;  // smallest bin given to its active particles this step
  // For the rebuild check of cells nobody reads: a bound on how far its particles are from
  // where their leaves were last refreshed, max_drift + max_speed (t - t_drift) + max_pending.
  double max_drift = 0;    // largest drift since its leaf's refresh, at ti_drift
  double max_speed = 0;    // largest drift speed |v + eps xsph|
  double max_pending = 0;  // largest limiter position correction owed
  double drift_allowed = 0;  // smallest allowance among its leaves
};

// The limiter's wake-up requests are the only values tasks of different cells write and read
// at once (push_wake_ups): atomics with no ordering, since the graph's edges order the rest.
inline constexpr std::memory_order relaxed = std::memory_order_relaxed;

// A time bin as a non-negative "depth" max_time_bin - bin, so that the smallest bin among
// neighbours is a maximum over doubles, taken by the gather along with its sums (0: none).
inline double bin_depth(int bin) { return static_cast<double>(max_time_bin - bin); }
inline int bin_of_depth(double depth) { return max_time_bin - static_cast<int>(depth); }

// The force sums (ForceIncrement or SphenixForceIncrement) and, for the limiter, the smallest
// neighbour bin (as a depth) and the largest sleeping neighbour's (as a bin; 0: none), in one
// gather.
template <class Force>
struct ForceAndNeighbourBin {
  Force force;
  double neighbour_bin_depth = 0;
  double neighbour_max_bin = 0;
};
template <class Force>
inline void accumulate(ForceAndNeighbourBin<Force>& sum, const ForceAndNeighbourBin<Force>& f) {
  accumulate(sum.force, f.force);
  sum.neighbour_bin_depth = std::max(sum.neighbour_bin_depth, f.neighbour_bin_depth);
  sum.neighbour_max_bin = std::max(sum.neighbour_max_bin, f.neighbour_max_bin);
}

// The neighbour-consistent kick's correction of a particle's second half kick: acceleration
// and du/dt.
struct KickCorrection {
  double ax = 0, ay = 0, az = 0, du_dt = 0;
};
inline void accumulate(KickCorrection& sum, const KickCorrection& k) {
  sum.ax += k.ax;
  sum.ay += k.ay;
  sum.az += k.az;
  sum.du_dt += k.du_dt;
}

// Which parts of a step a graph holds.
enum Phase : unsigned {
  drift_phase = 1u,
  density_phase = 2u,  // density and ghost
  force_phase = 4u,    // force, second half kick, time step, first half kick
  limiter_phase = 8u,  // wake-ups
};

template <SphKernel K>
class SphSolverImpl final : public HydroSolver {
 public:
  static constexpr int nu = K::dimension;

  SphSolverImpl(GasParticles& gas, const SphSolverSettings& settings)
      : gas_(gas), settings_(settings), timeline_(settings.time.timeline) {
    const SphParameters& sp = settings_.sph;
    sphenix_ = sp.scheme == SphScheme::sphenix;
    gravity_ = settings_.gravity.on;
    consistent_kick_ =
        settings_.time.neighbour_consistent_kick && !settings_.time.global_time_step;
    limiter_ = settings_.time.limiter && !settings_.time.global_time_step;
    fields_.resize(gas_.size(), sphenix_, gravity_, consistent_kick_,
                   settings_.sph.xsph_epsilon > 0.0, limiter_);
    std::fill(fields_.wake_bin.begin(), fields_.wake_bin.end(), TimeBin{max_time_bin + 1});
    for (std::size_t i = 0; i < fields_.ic_index.size(); ++i)
      fields_.ic_index[i] = static_cast<std::uint32_t>(i);
    visc_.alpha = sp.viscosity_alpha;
    visc_.beta = sp.viscosity_beta;
    switches_ = {sp.viscosity_alpha_min, sp.viscosity_alpha_max, sp.viscosity_length,
                 sp.diffusion_beta,      sp.diffusion_alpha_min, sp.diffusion_alpha_max};
    if (sphenix_) {
      std::fill(fields_.alpha_visc.begin(), fields_.alpha_visc.end(), sp.viscosity_alpha);
      std::fill(fields_.alpha_visc_max_neighbours.begin(),
                fields_.alpha_visc_max_neighbours.end(), sp.viscosity_alpha);
      std::fill(fields_.alpha_diff.begin(), fields_.alpha_diff.end(), sp.diffusion_alpha);
    }
    limits_.CFL = settings_.sph.CFL_condition;
    limits_.log_max_volume_change = std::log(settings_.sph.max_volume_change);
    target_neighbours_ = target_neighbour_number<K>(settings_.sph.resolution_eta);
    min_neighbours_ = settings_.min_neighbours >= 0
                          ? settings_.min_neighbours
                          : std::max(2, static_cast<int>(target_neighbours_ / 4.0));
    limiter_bins_ = settings_.time.limiter_bins;
    // Never above limiter_bins_ (io/parameters.cpp rejects a larger wake-up ratio): bins of
    // neighbours must stay within the limiter's ratio.
    wake_up_bins_ = std::min(settings_.time.wake_up_bins, limiter_bins_);
    // A d-dimensional problem lives in the first d coordinates.
    for (std::size_t i = 0; i < gas_.size(); ++i) {
      if (nu < 3) gas_.z[i] = gas_.vz[i] = 0.0;
      if (nu < 2) gas_.y[i] = gas_.vy[i] = 0.0;
    }
  }

  void initialise() override {
    now_ = 0;
    for (std::size_t i = 0; i < gas_.size(); ++i) {
      fields_.vx_pred[i] = gas_.vx[i];
      fields_.vy_pred[i] = gas_.vy[i];
      fields_.vz_pred[i] = gas_.vz[i];
      fields_.u_pred[i] = settings_.eos.internal_energy(gas_.u[i]);
      // Every particle is active at the start, with a step of zero length.
      fields_.ti_begin[i] = fields_.ti_end[i] = 0;
      fields_.time_bin[i] = max_time_bin;
    }
    rebuild();
    // The initial h can be far from the converged one: rebuild until no h is held back by the
    // tree's planned reach.
    for (int attempt = 0;; ++attempt) {
      select_cells();
      run_step_graph(density_phase);
      if (!collect_reports(0) || attempt == 20) break;
      rebuild();
    }
    run_step_graph(force_phase);
    collect_reports(0);
    finish_step();
    every_trajectory_changed_ = true;  // every particle was kicked
    changed_trajectories_.clear();
  }

  IntegerTime next_end() const override { return next_end_; }
  IntegerTime current_time() const override { return now_; }

  void step(std::int64_t step_number, const CoScheduledTasks& with) override {
    if (next_end_ > max_integer_time || next_end_ <= now_)
      throw PhysicsError("step " + std::to_string(step_number) +
                         ": no particle has a step ending after the current time");
    now_ = next_end_;
    stats_ = StepStatistics{};
    select_cells();
    // The drift first: its tasks find whether a particle left what its leaf's neighbour list
    // allows, or an h outgrew the leaf's planned radius; then the tree is rebuilt (drifting
    // the other cells it needs to now) before any neighbour loop runs.
    run_step_graph(drift_phase);
    bool rebuild_due = force_rebuild_ || sleeping_cells_need_rebuild();
    for (std::int32_t c : needed_cells_) rebuild_due = rebuild_due || reports_[c].tree_limited;
    if (rebuild_due) {
      rebuild();
      select_cells();
      stats_.rebuilt = true;
    }
    force_rebuild_ = false;
    co_scheduled_ = with ? &with : nullptr;
    run_step_graph(density_phase | force_phase | (limiter_ ? limiter_phase : 0u));
    co_scheduled_ = nullptr;
    force_rebuild_ = collect_reports(step_number);
    finish_step();
    record_changed_trajectories();
  }

  const StepStatistics& last_step() const override { return stats_; }

  // The task cell holding particle i.
  std::size_t cell_of(std::size_t i) const {
    return static_cast<std::size_t>(tree_.leaves()[tree_.leaf_of(i)].task_cell);
  }

  void predict(double t, GasParticles& gas) const override {
    gas = gas_;  // mass and id as they are
    const auto cells = tree_.task_cells();
    tbb::parallel_for(std::size_t{0}, cells.size(), [&](std::size_t c) {
      const double dt = t - timeline_.physical_time(cell_state_[c].ti_drift);
      for (std::int32_t ii = cells[c].begin; ii < cells[c].end; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        const PredictedParticle p = predicted(i, t, dt);
        gas.x[i] = p.x;
        gas.y[i] = p.y;
        gas.z[i] = p.z;
        gas.vx[i] = p.vx;
        gas.vy[i] = p.vy;
        gas.vz[i] = p.vz;
        gas.u[i] = p.u;
        gas.h[i] = drifted_h(i, t);
      }
    });
  }

  ConservedQuantities predicted_totals(double t) const override {
    ConservedQuantities q;
    // The blocks of add_totals, summed in parallel: dt is that of particle i's task cell
    // (before the first tree the particles are at time_begin, undrifted).
    const bool no_tree = tree_.task_cells().empty();
    auto state = [&](std::size_t i) {
      const double dt =
          no_tree ? 0.0 : t - timeline_.physical_time(cell_state_[cell_of(i)].ti_drift);
      const PredictedParticle p = predicted(i, t, dt);
      return ParticleState{gas_.mass[i], p.x, p.y, p.z, p.vx, p.vy, p.vz, p.u};
    };
    const std::size_t n = gas_.size();
    std::vector<BlockTotals> blocks(totals_blocks(n));
    tbb::parallel_for(std::size_t{0}, blocks.size(),
                      [&](std::size_t b) { blocks[b] = block_totals(b, n, state); });
    for (const BlockTotals& b : blocks) add_block(b, q, q.mass_gas);
    return q;
  }

  void take_changed_trajectories(double t, ParticleTrajectories& out) override {
    out.clear();
    const Box& box = settings_.box;
    const auto cells = tree_.task_cells();
    auto add = [&](std::size_t i) {
      // Before the first tree (initialise) the particles are at time_begin, undrifted.
      const double dt =
          cells.empty()
              ? 0.0
              : t - timeline_.physical_time(cell_state_[cell_of(i)].ti_drift);
      const auto w = drift_velocity(i);
      double x = gas_.x[i] + w[0] * dt + fields_.pending_dx[i];
      double y = gas_.y[i] + w[1] * dt + fields_.pending_dy[i];
      double z = gas_.z[i] + w[2] * dt + fields_.pending_dz[i];
      if (box.periodic) {
        x = box.wrap(x, 0);
        if (nu > 1) y = box.wrap(y, 1);
        if (nu > 2) z = box.wrap(z, 2);
      }
      out.index.push_back(static_cast<std::uint32_t>(i));
      out.x.push_back(x);
      out.y.push_back(y);
      out.z.push_back(z);
      out.wx.push_back(w[0]);
      out.wy.push_back(w[1]);
      out.wz.push_back(w[2]);
    };
    if (every_trajectory_changed_) {
      for (std::size_t i = 0; i < gas_.size(); ++i) add(i);
    } else {
      for (std::uint32_t i : changed_trajectories_) add(i);
    }
    every_trajectory_changed_ = false;
    changed_trajectories_.clear();
  }

  void active_particles(std::vector<std::uint32_t>& out) const override {
    out.clear();
    const auto cells = tree_.task_cells();
    for (std::int32_t c : active_cells_)
      for (std::int32_t i = cells[c].begin; i < cells[c].end; ++i)
        if (is_active(static_cast<std::size_t>(i))) out.push_back(static_cast<std::uint32_t>(i));
  }

  std::array<std::span<double>, 3> gravity_accelerations() override {
    return {fields_.gravity_ax, fields_.gravity_ay, fields_.gravity_az};
  }

  const SphFields& fields() const override { return fields_; }
  const CellTree& tree() const override { return tree_; }
  std::int64_t rebuild_count() const override { return rebuilds_; }
  const TaskTimes& task_times() const override { return graph_.times(); }
  double rebuild_seconds() const override { return rebuild_seconds_; }
  void dump_next_step(const std::filesystem::path& prefix) override { dump_prefix_ = prefix; }
  std::string kernel_name() const override { return K::name; }
  double kernel_gamma() const override { return K::gamma; }
  double target_neighbours() const override { return target_neighbours_; }

 private:
  // --- Time ---------------------------------------------------------------------------------

  bool is_active(std::size_t i) const { return fields_.ti_end[i] == now_; }
  // After the time-step task: the particles that were active start a step at now_.
  bool was_active(std::size_t i) const { return fields_.ti_begin[i] == now_; }
  double begin_time(std::size_t i) const { return timeline_.physical_time(fields_.ti_begin[i]); }
  // Particle i at time t, dt after its cell's last drift (t - its ti_drift), without changing
  // it: drifted (with the pending displacement of a wake-up), v and u predicted (h: drifted_h).
  struct PredictedParticle {
    double x, y, z, vx, vy, vz, u;
  };
  PredictedParticle predicted(std::size_t i, double t, double dt) const {
    const Box& box = settings_.box;
    const auto w = drift_velocity(i);
    PredictedParticle p;
    p.x = gas_.x[i] + (w[0] * dt + fields_.pending_dx[i]);
    p.y = gas_.y[i] + (w[1] * dt + fields_.pending_dy[i]);
    p.z = gas_.z[i] + (w[2] * dt + fields_.pending_dz[i]);
    if (box.periodic) {
      p.x = box.wrap(p.x, 0);
      if (nu > 1) p.y = box.wrap(p.y, 1);
      if (nu > 2) p.z = box.wrap(p.z, 2);
    }
    const double since_mid = t - mid_time(i);
    p.vx = gas_.vx[i] + since_mid * fields_.ax[i];
    p.vy = gas_.vy[i] + since_mid * fields_.ay[i];
    p.vz = gas_.vz[i] + since_mid * fields_.az[i];
    p.u = predicted_internal_energy(i, t);
    return p;
  }

  // The h of particle i at time t after its last density loop (drifted_log_h_change: its
  // volume's change to second order in t - t_0). The density loop starts its Newton
  // iteration there; predict() reports it for sleeping particles. In the 64^3 Sedov blast 71 %
  // of the density passes then converge at the first sum, 52 % to first order
  // (docs/physics.md; tested: DriftedSmoothingLengthFollowsTheVolumeChange).
  double drifted_h(std::size_t i, double t) const {
    return gas_.h[i] * std::exp(drifted_log_h_change(fields_.div_v[i], fields_.div_v_rate[i],
                                                     t - begin_time(i), nu,
                                                     limits_.log_max_volume_change));
  }
  double mid_time(std::size_t i) const {
    return 0.5 * (timeline_.physical_time(fields_.ti_begin[i]) +
                  timeline_.physical_time(fields_.ti_end[i]));
  }
  double half_step(std::size_t i) const {
    return 0.5 * (timeline_.physical_time(fields_.ti_end[i]) -
                  timeline_.physical_time(fields_.ti_begin[i]));
  }
  double predicted_internal_energy(std::size_t i, double t) const {
    if (settings_.eos.isothermal()) return settings_.eos.u_isothermal;
    return std::max(gas_.u[i] + (t - mid_time(i)) * fields_.du_dt[i], settings_.u_min);
  }
  // XSPH moves particles with a locally smoothed velocity (Monaghan 1989, eq. 2.6); without
  // it (SPH:xsph_epsilon 0, the default) its arrays are not allocated.
  std::array<double, 3> drift_velocity(std::size_t i) const {
    const double eps = settings_.sph.xsph_epsilon;
    if (!(eps > 0.0)) return {gas_.vx[i], gas_.vy[i], gas_.vz[i]};
    return {gas_.vx[i] + eps * fields_.xsph_x[i], gas_.vy[i] + eps * fields_.xsph_y[i],
            gas_.vz[i] + eps * fields_.xsph_z[i]};
  }

  // The active cells (a particle's step ends now) and the cells they read (drifted and
  // checked by the limiter), both in cell order.
  void select_cells() {
    const auto cells = tree_.task_cells();
    const std::size_t nc = cells.size();
    std::fill(cell_active_.begin(), cell_active_.end(), 0);
    std::fill(cell_needed_.begin(), cell_needed_.end(), 0);
    for (std::int32_t c : active_cells_)
      for (std::int32_t l = cells[c].leaf_begin; l < cells[c].leaf_end; ++l) leaf_active_[l] = 0;
    active_cells_.clear();
    needed_cells_.clear();
    for (std::size_t c = 0; c < nc; ++c) {
      if (cells[c].owner_rank != local_rank_ || cell_state_[c].ti_end_min != now_) continue;
      cell_active_[c] = 1;
      active_cells_.push_back(static_cast<std::int32_t>(c));
      // The leaves holding active particles: the only ones the limiter's search visits.
      for (std::int32_t l = cells[c].leaf_begin; l < cells[c].leaf_end; ++l) {
        const Leaf& leaf = tree_.leaves()[l];
        for (std::int32_t i = leaf.begin; i < leaf.end && !leaf_active_[l]; ++i)
          leaf_active_[l] = fields_.ti_end[i] == now_ ? 1 : 0;
      }
      for (std::int32_t n : tree_.task_cell_neighbours(cells[c])) cell_needed_[n] = 1;
    }
    for (std::size_t c = 0; c < nc; ++c)
      if (cell_needed_[c] && cells[c].owner_rank == local_rank_)
        needed_cells_.push_back(static_cast<std::int32_t>(c));
  }

  // After a step's graph: the global bin (with TimeIntegration:global_time_step), then the
  // earliest step end over the cells and the step's statistics.
  void finish_step() {
    const auto cells = tree_.task_cells();
    if (settings_.time.global_time_step) {
      int bin = max_time_bin;
      for (std::int32_t c : active_cells_) bin = std::min(bin, cell_state_[c].min_new_bin);
      tbb::parallel_for(std::size_t{0}, active_cells_.size(), [&](std::size_t k) {
        const auto c = static_cast<std::size_t>(active_cells_[k]);
        for (std::int32_t ii = cells[c].begin; ii < cells[c].end; ++ii) {
          const auto i = static_cast<std::size_t>(ii);
          fields_.time_bin[i] = static_cast<TimeBin>(bin);
          fields_.ti_end[i] = now_ + ticks_of_bin(bin);
        }
        kick_first_half(c);
      });
    }
    next_end_ = max_integer_time + 1;
    for (std::size_t c = 0; c < cells.size(); ++c)
      next_end_ = std::min(next_end_, cell_state_[c].ti_end_min);
  }

  // --- Rebuild ------------------------------------------------------------------------------

  // Whether a cell nobody reads in this step may have particles beyond what the neighbour
  // lists allow. Such cells are not drifted, but their particles move all the same: a fast
  // particle in a sleeping cell must not get into reach of an active particle without the
  // lists knowing. (The cells that are drifted check their particles in the drift itself.)
  bool sleeping_cells_need_rebuild() const {
    const double t = timeline_.physical_time(now_);
    for (std::size_t c = 0; c < cell_state_.size(); ++c) {
      const CellState& st = cell_state_[c];
      if (cell_needed_[c] || st.ti_drift == now_) continue;
      if (drift_bound(st, t) > st.drift_allowed) return true;
    }
    return false;
  }

  // A bound on how far a cell's particles are at time t from where their leaves were last
  // refreshed (CellState): max_drift + max_speed (t - t_drift) + max_pending.
  double drift_bound(const CellState& st, double t) const {
    const double dt = t - timeline_.physical_time(st.ti_drift);
    return st.max_drift + st.max_speed * dt + st.max_pending;
  }

  // The largest drift speed in a cell (after its kicks or wake-ups change velocities).
  double max_drift_speed(std::size_t c) const {
    const TaskCell& cell = tree_.task_cells()[c];
    double v2 = 0.0;
    for (std::int32_t ii = cell.begin; ii < cell.end; ++ii) {
      const auto w = drift_velocity(static_cast<std::size_t>(ii));
      v2 = std::max(v2, w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    }
    return std::sqrt(v2);
  }

  // The largest drift since its leaf's last refresh among a cell's particles.
  double max_drift_since_refresh(std::size_t c) const {
    const TaskCell& cell = tree_.task_cells()[c];
    double d = 0.0;
    for (std::int32_t i = cell.begin; i < cell.end; ++i)
      d = std::max(d, fields_.drift_since_rebuild[i]);
    return d;
  }

  void drift_every_cell() {
    tbb::parallel_for(std::size_t{0}, tree_.task_cells().size(),
                      [&](std::size_t c) { drift(c); });
  }

  // After a step: the particles it kicked (new v and XSPH velocity) and those of the cells
  // where the limiter woke some (a superset of the woken), for take_changed_trajectories.
  // Only gravity on the gas follows them (SphSolverSettings::gravity).
  void record_changed_trajectories() {
    if (!gravity_ || every_trajectory_changed_) return;
    const auto cells = tree_.task_cells();
    for (std::int32_t c : active_cells_)
      for (std::int32_t i = cells[c].begin; i < cells[c].end; ++i)
        if (was_active(static_cast<std::size_t>(i)))
          changed_trajectories_.push_back(static_cast<std::uint32_t>(i));
    for (std::int32_t c : needed_cells_) {
      if (!reports_[c].woken) continue;
      for (std::int32_t i = cells[c].begin; i < cells[c].end; ++i)
        if (!was_active(static_cast<std::size_t>(i)))
          changed_trajectories_.push_back(static_cast<std::uint32_t>(i));
    }
  }

  // A new tree, or the same one with fresh lists (sort_due). A sort drifts every particle to
  // now_ first, a refresh only the cells whose leaves it may redo (refresh_moved_leaves): h
  // changes only in the cells read in the step, which are drifted already. Between sorts
  // positions are not wrapped into a periodic box (outputs and the gravity solver wrap their
  // copies).
  void rebuild() {
    const auto start = std::chrono::steady_clock::now();
    const Box& box = settings_.box;
    const std::size_t n = gas_.size();
    std::vector<double>& radius = rebuild_radius_;
    radius.resize(n);
    const double max_radius = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n), 0.0,
        [&](const tbb::blocked_range<std::size_t>& r, double m) {
          for (std::size_t i = r.begin(); i != r.end(); ++i) {
            radius[i] = K::gamma * gas_.h[i];
            m = std::max(m, radius[i]);
          }
          return m;
        },
        [](double a, double b) { return std::max(a, b); });
    const bool sort = sort_due(max_radius);
    if (sort) {
      drift_every_cell();
      if (box.periodic)
        tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
          gas_.x[i] = box.wrap(gas_.x[i], 0);
          if (nu > 1) gas_.y[i] = box.wrap(gas_.y[i], 1);
          if (nu > 2) gas_.z[i] = box.wrap(gas_.z[i], 2);
        });
      std::vector<std::size_t>& order = rebuild_order_;
      tree_ = CellTree::build(box, gas_.x, gas_.y, gas_.z, radius, settings_.tree, order,
                              std::move(tree_));
      permute_in_parallel(gas_, order, permute_scratch_);
      permute_in_parallel(fields_, order, permute_scratch_);
      if (!changed_trajectories_.empty()) {  // to the new order
        std::vector<std::uint32_t> new_index(n);
        for (std::size_t k = 0; k < n; ++k) new_index[order[k]] = static_cast<std::uint32_t>(k);
        for (std::uint32_t& i : changed_trajectories_) i = new_index[i];
      }
      tbb::parallel_for(std::size_t{0}, n,
                        [&](std::size_t i) { radius[i] = K::gamma * gas_.h[i]; });
      tree_.finish(gas_.x, gas_.y, gas_.z, radius);
      entries_after_sort_ = tree_.neighbour_entries();
      std::fill(fields_.drift_since_rebuild.begin(), fields_.drift_since_rebuild.end(), 0.0);
    } else {
      refresh_moved_leaves(radius);
    }
    const std::size_t nl = tree_.leaves().size();
    leaf_box_.resize(nl);
    leaf_reach_squared_.resize(nl);
    leaf_reach_bound_squared_.resize(nl);
    tbb::parallel_for(std::size_t{0}, nl, [&](std::size_t l) {
      // A kept tree's boxes and reaches are those of the leaves' last drift (which updates
      // them), and the particles of a leaf not drifted to now are read by no task before
      // their drift.
      if (sort) {
        update_leaf_box(l);
        update_leaf_reach(l);
      }
      const double planned = tree_.leaves()[l].radius;
      leaf_reach_bound_squared_[l] = reach_bound_squared(planned * planned);
    });
    const auto cells = tree_.task_cells();
    const std::size_t nc = cells.size();
    reports_.assign(nc, CellReport{});
    cell_state_.resize(nc);  // a refresh keeps the tree, and so the cells
    const auto leaves = tree_.leaves();
    tbb::parallel_for(std::size_t{0}, nc, [&](std::size_t c) {
      CellState& st = cell_state_[c];
      // A cell the refresh did not drift keeps its state: its particles and leaves are as
      // they were at its last drift.
      if (!sort && st.ti_drift != now_) return;
      st = CellState{};
      st.ti_drift = now_;
      st.ti_end_min = earliest_end(c);
      st.max_speed = max_drift_speed(c);
      st.max_drift = max_drift_since_refresh(c);
      st.drift_allowed = INFINITY;
      for (std::int32_t l = cells[c].leaf_begin; l < cells[c].leaf_end; ++l)
        st.drift_allowed = std::min(st.drift_allowed, leaves[l].drift_allowed);
    });
    cell_active_.assign(nc, 0);
    cell_needed_.assign(nc, 0);
    leaf_active_.assign(nl, 0);
    listed_.resize(nc);
    listed_begin_.resize(n);
    listed_size_.resize(n);
    if (consistent_kick_) {
      leaf_shortest_step_.assign(nl, INFINITY);
      active_step_.assign(n, INFINITY);
    }
    if (limiter_) leaf_wake_pending_.assign(nl, 0);
    active_cells_.clear();
    needed_cells_.clear();
    ids_.assign(nc, CellTasks{});
    ++rebuilds_;
    rebuild_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
                            .count();
  }

  // A rebuild that keeps the tree refreshes only the leaves whose particles drifted more than
  // `unchanged_fraction` of the leaf's allowance since their last refresh, or whose planned
  // radius changed at all; the others keep their boxes, radii and neighbour lists, and their
  // particles' drift since then still counts against the allowance (so a kept box is as good
  // as a new one: the lists were made with it, and its particles stay within the allowance
  // of it). A kept radius is exactly the one a full refresh would give, since it is also the
  // ghost's cap on h (one kept within 0.1 % changed Noh 2D's first h iteration at round-off);
  // so runs are bitwise those of a full refresh. In a blast wave most of the box is at rest:
  // in the 64^3 Sedov blast a refresh keeps 60-99.7 % of the leaves (89 % on average), and
  // 28-98 % of the task cells keep their lists (76 %; those around a refreshed leaf are
  // redone too): the lists' time falls from 0.83 to 0.45 s of the run (docs/performance.md,
  // 2026-12-21 evening).
  //
  // A cell not drifted to now (no task reads it in this step) is drifted first only if one of
  // its leaves may be refreshed: if its bound on the drift since the refresh (CellState)
  // passes the fraction of the smallest allowance, or a leaf's planned radius changed. The
  // others stay where they were; their drift goes on counting. In the 128^3 Sedov blast that
  // drift of the whole box before each refresh cost 2.4 s of the run's 110 s of steps
  // (docs/performance.md, 2026-12-22 evening).
  void refresh_moved_leaves(std::span<const double> radius) {
    constexpr double unchanged_fraction = 1e-3;
    const auto leaves = tree_.leaves();
    const auto cells = tree_.task_cells();
    leaf_changed_.resize(leaves.size());
    const double t = timeline_.physical_time(now_);
    auto max_radius_of = [&](const Leaf& leaf) {
      double r = 0.0;
      for (std::int32_t i = leaf.begin; i < leaf.end; ++i) r = std::max(r, radius[i]);
      return r;
    };
    tbb::parallel_for(std::size_t{0}, cells.size(), [&](std::size_t c) {
      const TaskCell& cell = cells[c];
      const CellState& st = cell_state_[c];
      if (st.ti_drift != now_) {
        bool may_change = drift_bound(st, t) > unchanged_fraction * st.drift_allowed;
        for (std::int32_t l = cell.leaf_begin; l < cell.leaf_end && !may_change; ++l)
          may_change = tree_.planned_radius(max_radius_of(leaves[l])) != leaves[l].radius;
        if (!may_change) {
          for (std::int32_t l = cell.leaf_begin; l < cell.leaf_end; ++l) leaf_changed_[l] = 0;
          return;
        }
        drift(c);
      }
      for (std::int32_t l = cell.leaf_begin; l < cell.leaf_end; ++l) {
        const Leaf& leaf = leaves[l];
        double drifted = 0.0;
        for (std::int32_t i = leaf.begin; i < leaf.end; ++i)
          drifted = std::max(drifted, fields_.drift_since_rebuild[i]);
        const bool changed = drifted > unchanged_fraction * leaf.drift_allowed ||
                             tree_.planned_radius(max_radius_of(leaf)) != leaf.radius;
        leaf_changed_[l] = changed ? 1 : 0;
        if (changed)
          for (std::int32_t i = leaf.begin; i < leaf.end; ++i)
            fields_.drift_since_rebuild[i] = 0.0;
      }
    });
    tree_.refresh(gas_.x, gas_.y, gas_.z, radius, leaf_changed_);
  }

  // Whether a rebuild sorts the particles into a new tree, or keeps the tree (the same
  // particles in the same leaves, the same top-level grid) and redoes only what the drift and
  // the growth of h made stale: the boxes, radii and neighbour lists (CellTree::finish).
  // Keeping it saves the sort and the reordering of every particle array (40 % of a rebuild
  // at 64^3); its leaves loosen as particles move apart, which lengthens the lists and the
  // neighbour loops' searches. So it sorts once the lists (of the last rebuild) have grown by
  // 10 % since the last sort (the 64^3 Sedov blast, when this came in: 1.2 s less in 17-18 s;
  // growths of 20 % and 30 % were 0.3-0.5 s slower, docs/performance.md), or when the current
  // radii want a coarser top-level grid than the tree's. A finer grid is not worth a sort of
  // its own: the largest radius moves up and down, and in that blast 6 of 15 sorts were the
  // grid going one cell finer and, a few rebuilds later, back; now it sorts 8 times
  // (docs/performance.md, 2026-12-24). The next sort for the lists' growth takes the finer grid.
  bool sort_due(double max_radius) const {
    if (tree_.task_cells().empty()) return true;
    constexpr double list_growth = 1.1;
    if (static_cast<double>(tree_.neighbour_entries()) >
        list_growth * static_cast<double>(entries_after_sort_))
      return true;
    const TopLevelGrid grid = TopLevelGrid::make(settings_.box,
                                                 max_radius * settings_.tree.radius_margin,
                                                 settings_.tree.max_top_level_cells);
    for (int d = 0; d < 3; ++d)
      if (grid.cells_per_dim()[d] < tree_.grid().cells_per_dim()[d]) return true;
    return false;
  }

  IntegerTime earliest_end(std::size_t c) const {
    const TaskCell& cell = tree_.task_cells()[c];
    IntegerTime t = max_integer_time + 1;
    for (std::int32_t i = cell.begin; i < cell.end; ++i) t = std::min(t, fields_.ti_end[i]);
    return t;
  }

  // A bound on the squared reaches that may equal `squared` up to rounding (an h clamped to a
  // planned radius over gamma, then squared), for the recorded entries (ListedEntries).
  static double reach_bound_squared(double squared) { return squared * (1.0 + 1e-9); }
  // The entries of i's leaf's neighbour list that its density walk recorded for this step.
  SomeEntries listed_entries(std::size_t c, std::size_t i) const {
    return SomeEntries(listed_[c].index.data() + listed_begin_[i], listed_size_[i]);
  }

  // The current bounding box of a leaf's particles (after a drift).
  void update_leaf_box(std::size_t l) {
    const Leaf& leaf = tree_.leaves()[l];
    BoundingBox b;
    b.lo = {gas_.x[leaf.begin], gas_.y[leaf.begin], gas_.z[leaf.begin]};
    b.hi = b.lo;
    for (std::int32_t i = leaf.begin + 1; i < leaf.end; ++i) {
      b.lo[0] = std::min(b.lo[0], gas_.x[i]);
      b.lo[1] = std::min(b.lo[1], gas_.y[i]);
      b.lo[2] = std::min(b.lo[2], gas_.z[i]);
      b.hi[0] = std::max(b.hi[0], gas_.x[i]);
      b.hi[1] = std::max(b.hi[1], gas_.y[i]);
      b.hi[2] = std::max(b.hi[2], gas_.z[i]);
    }
    leaf_box_[l] = b;
  }
  // The largest squared kernel support in a leaf (after its drift or ghost).
  void update_leaf_reach(std::size_t l) {
    const Leaf& leaf = tree_.leaves()[l];
    double r2 = 0.0;
    for (std::int32_t i = leaf.begin; i < leaf.end; ++i)
      r2 = std::max(r2, K::gamma * K::gamma * gas_.h[i] * gas_.h[i]);
    leaf_reach_squared_[l] = r2;
  }

  // --- The graph ----------------------------------------------------------------------------

  struct CellTasks {
    TaskId drift = -1, density = -1, ghost = -1, force = -1, kick2 = -1, time_step = -1,
           kick1 = -1, limiter = -1;
  };

  // The graph of one step, made for the cells that have work in it. Per active cell c:
  //   drift(n) -> density(c) for every neighbour n (density reads drifted positions),
  //   density(c) -> ghost(c),  ghost(n) -> force(c) for active neighbours n,
  //   force(c) -> kick2(c) -> time_step(c) -> kick1(c),
  //   force(n) -> time_step(c) (the force loop of n reads c's bins, which time_step writes);
  // per cell c read in the step (active or neighbour of one):
  //   drift(c) -> limiter(c), time_step(n) -> limiter(c) for active neighbours n (the
  //   limiter reads their new bins), kick1(c) -> limiter(c).
  void build_graph(unsigned phases) {
    graph_.clear();
    const auto cells = tree_.task_cells();
    const bool drifting = phases & drift_phase, density = phases & density_phase,
               force = phases & force_phase, limiter = phases & limiter_phase;
    pushing_wake_ups_ = limiter;
    for (std::int32_t c : needed_cells_) {
      const auto cu = static_cast<std::size_t>(c);
      CellTasks& t = ids_[cu];
      t = CellTasks{};
      if (drifting)
        t.drift = graph_.add(kind_of<kinds::DriftParticles>, c, [this, cu] { drift(cu); });
      if (!cell_active_[cu]) continue;
      if (density) {
        t.density = graph_.add(kind_of<kinds::ComputeDensity>, c,
                               [this, cu] { compute_density(cu); });
        t.ghost = graph_.add(kind_of<kinds::FinishDensity>, c,
                             [this, cu] { finish_density(cu); });
      }
      if (force) {
        t.force = graph_.add(kind_of<kinds::ComputeForce>, c, [this, cu] { compute_force(cu); });
        t.kick2 = graph_.add(kind_of<kinds::KickSecondHalf>, c,
                             [this, cu] { kick_second_half(cu); });
        t.time_step = graph_.add(kind_of<kinds::ComputeTimeStep>, c,
                                 [this, cu] { compute_time_step(cu); });
        if (!settings_.time.global_time_step)
          t.kick1 = graph_.add(kind_of<kinds::KickFirstHalf>, c,
                               [this, cu] { kick_first_half(cu); });
      }
    }
    // Another solver's tasks (gravity on the gas): the second half kicks wait for them.
    if (force && co_scheduled_) {
      const TaskId done = (*co_scheduled_)(graph_);
      for (std::int32_t c : active_cells_) graph_.add_dependency(done, ids_[c].kick2);
    }
    if (limiter)
      for (std::int32_t c : needed_cells_) {
        const auto cu = static_cast<std::size_t>(c);
        ids_[cu].limiter = graph_.add(kind_of<kinds::LimitTimeStep>, c,
                                      [this, cu] { limit_time_step(cu); });
      }
    for (std::int32_t c : needed_cells_) {
      const auto cu = static_cast<std::size_t>(c);
      const CellTasks& t = ids_[cu];
      const auto neighbours = tree_.task_cell_neighbours(cells[cu]);
      if (cell_active_[cu]) {
        if (density) {
          if (drifting)
            for (std::int32_t n : neighbours) graph_.add_dependency(ids_[n].drift, t.density);
          graph_.add_dependency(t.density, t.ghost);
        }
        if (force) {
          if (density)
            for (std::int32_t n : neighbours)
              if (cell_active_[n]) graph_.add_dependency(ids_[n].ghost, t.force);
          graph_.add_dependency(t.force, t.kick2);
          graph_.add_dependency(t.kick2, t.time_step);
          for (std::int32_t n : neighbours)
            if (cell_active_[n] && n != c) graph_.add_dependency(ids_[n].force, t.time_step);
          if (t.kick1 >= 0) graph_.add_dependency(t.time_step, t.kick1);
        }
      }
      if (limiter) {
        if (drifting) graph_.add_dependency(t.drift, t.limiter);
        if (t.kick1 >= 0) graph_.add_dependency(t.kick1, t.limiter);
        for (std::int32_t n : neighbours)
          if (cell_active_[n] && n != c) graph_.add_dependency(ids_[n].time_step, t.limiter);
      }
    }
    graph_.finalize();
  }

  void run_step_graph(unsigned phases) {
    for (std::int32_t c : needed_cells_) reports_[c].reset();
    build_graph(phases);
    constexpr std::uint32_t all_kinds = (1u << kinds::count) - 1u;
    if (dump_prefix_ && (phases & force_phase)) {
      std::vector<TaskTiming> timings;
      graph_.run(all_kinds, {}, &timings);
      graph_.write_dot(dump_prefix_->string() + ".dot");
      graph_.write_timings(dump_prefix_->string() + "_timings.txt", timings);
      dump_prefix_.reset();
    } else {
      graph_.run(all_kinds);
    }
  }

  // Prints warnings and throws the first error, both in cell order; sums the step's
  // statistics; returns whether some cell was held back by the tree (a rebuild is due).
  bool collect_reports(std::int64_t step_number) {
    bool limited = false;
    stats_.interactions = 0;
    stats_.active = stats_.woken = 0;
    stats_.min_bin = max_time_bin + 1;
    stats_.max_bin = -1;
    std::uint64_t few = 0;
    const std::string* first_few = nullptr;
    for (std::int32_t c : needed_cells_) {
      const CellReport& r = reports_[c];
      for (const std::string& w : r.warnings) std::cerr << "kestrel: warning: " << w << "\n";
      if (r.few_neighbours && !first_few) first_few = &r.first_few_neighbours;
      few += r.few_neighbours;
      limited = limited || r.tree_limited;
      stats_.interactions += r.interactions;
      stats_.active += r.active;
      stats_.woken += r.woken;
      stats_.min_bin = std::min(stats_.min_bin, r.min_bin);
      stats_.max_bin = std::max(stats_.max_bin, r.max_bin);
    }
    if (stats_.active == 0) stats_.min_bin = stats_.max_bin = 0;
    if (few)
      std::cerr << "kestrel: warning: step " << step_number << ": " << few
                << " particle(s) with fewer than " << min_neighbours_
                << " neighbours inside the kernel; the first, " << *first_few << "\n";
    for (std::int32_t c : needed_cells_)
      if (!reports_[c].error.empty())
        throw PhysicsError("step " + std::to_string(step_number) + ": " + reports_[c].error);
    return limited;
  }

  // --- Task bodies --------------------------------------------------------------------------

  PositionView positions() const { return {gas_.x.data(), gas_.y.data(), gas_.z.data()}; }

  std::string describe(std::size_t i, std::size_t cell) const {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "particle ID %llu (index %zu) at (%.9g, %.9g, %.9g) in task cell %zu "
                  "(top-level cell %d)",
                  static_cast<unsigned long long>(gas_.id[i]), i, gas_.x[i], gas_.y[i],
                  gas_.z[i], cell, tree_.task_cells()[cell].top_level_cell);
    return buf;
  }

  // v <- v + a dt and u <- u + du/dt dt (above the floor) for one particle, with a and du/dt
  // changed by `correction` (the neighbour-consistent kick's, for a second half kick).
  void kick_particle(std::size_t i, double dt, const KickCorrection& correction = {}) {
    gas_.vx[i] += dt * (fields_.ax[i] + correction.ax);
    gas_.vy[i] += dt * (fields_.ay[i] + correction.ay);
    gas_.vz[i] += dt * (fields_.az[i] + correction.az);
    if (!settings_.eos.isothermal())
      gas_.u[i] =
          std::max(gas_.u[i] + dt * (fields_.du_dt[i] + correction.du_dt), settings_.u_min);
  }

  // The second half kick of the step that ends now, with the accelerations just computed.
  void kick_second_half(std::size_t c) {
    const TaskCell& cell = tree_.task_cells()[c];
    CellReport& report = reports_[c];
    for (std::int32_t ii = cell.begin; ii < cell.end; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      if (!is_active(i)) continue;
      if (gravity_) {  // written by the gravity solver's tasks, which this task waits for
        fields_.ax[i] += fields_.gravity_ax[i];
        fields_.ay[i] += fields_.gravity_ay[i];
        fields_.az[i] += fields_.gravity_az[i];
      }
      if (consistent_kick_)
        kick_particle(i, half_step(i),
                      {fields_.kick_correction_ax[i], fields_.kick_correction_ay[i],
                       fields_.kick_correction_az[i], fields_.kick_correction_du_dt[i]});
      else
        kick_particle(i, half_step(i));
      ++report.active;
      // The bin of the step that ended, from its length (a woken step is shorter than 2^bin;
      // the step of length zero at the start counts as bin 0).
      const auto ticks = static_cast<std::uint64_t>(fields_.ti_end[i] - fields_.ti_begin[i]);
      const int ended_bin = ticks ? static_cast<int>(std::bit_width(ticks)) - 1 : 0;
      report.min_bin = std::min(report.min_bin, ended_bin);
      report.max_bin = std::max(report.max_bin, ended_bin);
    }
    check_cell(c);
  }

  // The first half kick of the step that starts now (after the time-step task).
  void kick_first_half(std::size_t c) {
    const TaskCell& cell = tree_.task_cells()[c];
    for (std::int32_t ii = cell.begin; ii < cell.end; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      if (was_active(i)) kick_particle(i, half_step(i));
    }
    cell_state_[c].ti_end_min = earliest_end(c);
    cell_state_[c].max_speed = max_drift_speed(c);
  }

  // Drifts the cell from its drift time to now_: positions with the half-step (XSPH)
  // velocity; velocities and energies predicted from the kicked values; h of the active
  // particles predicted from their last density loop (inactive ones keep theirs, see the
  // file's head); the leaves' boxes and reaches updated.
  void drift(std::size_t c) {
    CellState& state = cell_state_[c];
    if (state.ti_drift == now_) return;
    const TaskCell& cell = tree_.task_cells()[c];
    CellReport& report = reports_[c];
    const double t = timeline_.physical_time(now_);
    const double dt = t - timeline_.physical_time(state.ti_drift);
    const auto leaves = tree_.leaves();
    const bool xsph = settings_.sph.xsph_epsilon > 0.0;
    for (std::int32_t l = cell.leaf_begin; l < cell.leaf_end; ++l) {
      const Leaf& leaf = leaves[l];
      const double cap = leaf.radius / K::gamma;
      const bool too_far = xsph ? drift_leaf<true>(leaf, dt, t)
                                : drift_leaf<false>(leaf, dt, t);
      if (too_far) report.tree_limited = true;
      for (std::int32_t ii = leaf.begin; ii < leaf.end; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        if (!is_active(i)) continue;
        if (consistent_kick_) save_seen_factors(i);
        // h of a particle starting its density loop follows the volume since its last one
        // (drifted_h), as the start of the ghost's iteration. Within 5 % of the leaf's planned
        // radius (the ghost may want more) the tree is due for a rebuild.
        const double h_free = drifted_h(i, t);
        gas_.h[i] = std::min(h_free, cap);
        if (1.05 * h_free > cap) report.tree_limited = true;
      }
      update_leaf_box(static_cast<std::size_t>(l));
      update_leaf_reach(static_cast<std::size_t>(l));
    }
    state.max_drift = max_drift_since_refresh(c);
    state.max_pending = 0.0;
    state.ti_drift = now_;
  }

  // The drift of a leaf's particles by dt to time t: positions (with the wake-ups' pending
  // shifts), the drift since the last refresh, and the predicted v and u (what drift_velocity,
  // mid_time and predicted_internal_energy give, written out so that the compiler vectorises
  // the loop: the arrays are distinct, `ivdep` tells it so). Returns whether a particle
  // drifted further than its leaf allows.
  template <bool with_xsph>
  bool drift_leaf(const Leaf& leaf, double dt, double t) {
    double* x = gas_.x.data();
    double* y = gas_.y.data();
    double* z = gas_.z.data();
    const double* vx = gas_.vx.data();
    const double* vy = gas_.vy.data();
    const double* vz = gas_.vz.data();
    const double* u = gas_.u.data();
    double* pending_dx = fields_.pending_dx.data();
    double* pending_dy = fields_.pending_dy.data();
    double* pending_dz = fields_.pending_dz.data();
    double* drifted = fields_.drift_since_rebuild.data();
    double* vx_pred = fields_.vx_pred.data();
    double* vy_pred = fields_.vy_pred.data();
    double* vz_pred = fields_.vz_pred.data();
    double* u_pred = fields_.u_pred.data();
    const double* ax = fields_.ax.data();
    const double* ay = fields_.ay.data();
    const double* az = fields_.az.data();
    const double* du_dt = fields_.du_dt.data();
    const double* xsph_x = fields_.xsph_x.data();
    const double* xsph_y = fields_.xsph_y.data();
    const double* xsph_z = fields_.xsph_z.data();
    const IntegerTime* ti_begin = fields_.ti_begin.data();
    const IntegerTime* ti_end = fields_.ti_end.data();
    const double eps = settings_.sph.xsph_epsilon;
    const double u_min = settings_.u_min, allowed = leaf.drift_allowed;
    const Timeline timeline = timeline_;
    int too_far = 0;
#pragma GCC ivdep
    for (std::int32_t i = leaf.begin; i < leaf.end; ++i) {
      double wx = vx[i], wy = vy[i], wz = vz[i];
      if constexpr (with_xsph) {
        wx = vx[i] + eps * xsph_x[i];
        wy = vy[i] + eps * xsph_y[i];
        wz = vz[i] + eps * xsph_z[i];
      }
      const double dx = wx * dt + pending_dx[i];
      const double dy = wy * dt + pending_dy[i];
      const double dz = wz * dt + pending_dz[i];
      x[i] += dx;
      y[i] += dy;
      z[i] += dz;
      drifted[i] += std::sqrt(dx * dx + dy * dy + dz * dz);
      pending_dx[i] = pending_dy[i] = pending_dz[i] = 0.0;
      const double mid =
          0.5 * (timeline.physical_time(ti_begin[i]) + timeline.physical_time(ti_end[i]));
      const double since_mid = t - mid;
      vx_pred[i] = vx[i] + since_mid * ax[i];
      vy_pred[i] = vy[i] + since_mid * ay[i];
      vz_pred[i] = vz[i] + since_mid * az[i];
      u_pred[i] = std::max(u[i] + (t - mid) * du_dt[i], u_min);
      too_far += drifted[i] > allowed ? 1 : 0;
    }
    if (settings_.eos.isothermal())
      std::fill(u_pred + leaf.begin, u_pred + leaf.end, settings_.eos.u_isothermal);
    return too_far > 0;
  }

  // What the neighbours of active particle i read of it during the step that ends now: the
  // factors of its last density loop, before this step's density loop and ghost replace them.
  void save_seen_factors(std::size_t i) {
    fields_.seen_h_inv[i] = fields_.h_inv[i];
    fields_.seen_pressure_term[i] = fields_.pressure_term[i];
    fields_.seen_rho[i] = fields_.rho[i];
    fields_.seen_c[i] = fields_.c[i];
    fields_.seen_balsara[i] = fields_.balsara[i];
    fields_.seen_P[i] = fields_.P[i];
    if (sphenix_) {
      fields_.seen_alpha_visc[i] = fields_.alpha_visc[i];
      fields_.seen_alpha_diff[i] = fields_.alpha_diff[i];
    }
  }

  // The density sums of particle i (with the SPHENIX Laplacian of u `with_switches`) over the
  // collected candidates (for a reach of at least i's support).
  template <bool with_switches>
  auto density_sum(std::size_t i, const NeighbourCandidates& candidates) const {
    const double h = gas_.h[i];
    const auto scale = KernelScale<K>::from_h(h);
    const double H = K::gamma * h;
    const double H2 = H * H;
    const double vxi = fields_.vx_pred[i], vyi = fields_.vy_pred[i], vzi = fields_.vz_pred[i];
    const double* m = gas_.mass.data();
    const double* vx = fields_.vx_pred.data();
    const double* vy = fields_.vy_pred.data();
    const double* vz = fields_.vz_pred.data();
    if constexpr (with_switches) {
      const double* u = fields_.u_pred.data();
      const double ui = u[i];
      return gather_candidates<SphenixDensityIncrement>(
          candidates, i, H2, [&](std::size_t, std::size_t j, const PairSeparation& s) {
            return sphenix_density_pair<K>(
                s, scale, H2, m[j], RelativeVelocity{vxi - vx[j], vyi - vy[j], vzi - vz[j]},
                ui - u[j]);
          });
    } else {
      return gather_candidates<DensityIncrement>(
          candidates, i, H2, [&](std::size_t, std::size_t j, const PairSeparation& s) {
            return density_pair<K>(s, scale, H2, m[j],
                                   RelativeVelocity{vxi - vx[j], vyi - vy[j], vzi - vz[j]});
          });
    }
  }

  // Runs particle i's density loop and stores its sums. The candidates are collected for a
  // support 3 % larger than i's, so that the Newton steps on h that follow (nearly all of them
  // smaller than that, with the drifted first guess) sum over them again instead of over the
  // leaf's neighbour list; a larger h collects them again. The same neighbours in the same
  // order either way: the margin changes only the cost. (64^3 Sedov, 2 threads: a margin of
  // 3 % instead of 10 % took 1.9 % less time with individual steps, 2.8 % with the global
  // step; docs/performance.md.)
  static constexpr double candidate_margin = 1.03;
  // With `later`, the collection also records the entries of the leaf's list that i's force
  // walk and push need test (ListedEntries). `entries`: those of the list to test.
  template <class Entries>
  void compute_particle_density(std::size_t c, const Leaf& leaf, std::size_t i,
                                NeighbourCandidates& candidates, const Entries& entries,
                                ListedEntries* later = nullptr) {
    const double H = K::gamma * gas_.h[i];
    if (H * H > candidates.reach_squared)
      collect_candidates(tree_, leaf, i, positions(),
                         candidate_margin * candidate_margin * H * H, leaf_box_.data(),
                         candidates, later, entries);
    if (sphenix_) {
      const SphenixDensityIncrement d = density_sum<true>(i, candidates);
      fields_.laplace_u[i] = d.laplace_sum;  // raw sum until the ghost finishes it
      store_density(c, i, d.density);
    } else {
      store_density(c, i, density_sum<false>(i, candidates));
    }
  }

  void store_density(std::size_t c, std::size_t i, const DensityIncrement& d) {
    reports_[c].interactions += static_cast<std::uint64_t>(d.count);
    fields_.rho[i] = d.rho;
    fields_.drho_dh[i] = d.drho_dh;
    fields_.div_v[i] = d.div_sum;  // raw sums until the ghost finishes them
    fields_.curl_v[i] = std::sqrt(d.curl_x * d.curl_x + d.curl_y * d.curl_y + d.curl_z * d.curl_z);
    fields_.neighbours[i] = static_cast<std::int32_t>(d.count);
  }

  // The density loop of the cell's active particles, each iterated to its h: Newton-Raphson
  // on ln h, re-running the density loop until the step is below SPH:h_tolerance, or taking a
  // step below SPH:h_tolerance_linearised without one (iterate_smoothing_length).
  // In a leaf with several active particles, the entries of its list that any of them may
  // need in this step (collected for a support up to its planned radius or its own, or
  // recorded for the force) are found once against the leaf's box (NearEntries), and each
  // particle's walks test only those, in one vectorised loop; the same leaves are visited,
  // in the same order.
  // (Filled for every active leaf instead, the 64^3 Sedov run took the same time.)
  static constexpr std::int32_t active_for_leaf_entries = 2;
  void compute_density(std::size_t c) {
    const TaskCell& cell = tree_.task_cells()[c];
    const auto leaves = tree_.leaves();
    thread_local NeighbourCandidates candidates;
    thread_local NearEntries near_entries;
    CellListedEntries& listed = listed_[c];
    listed.used = 0;
    constexpr double margin_squared = candidate_margin * candidate_margin;
    for (std::int32_t l = cell.leaf_begin; l < cell.leaf_end; ++l) {
      const Leaf& leaf = leaves[l];
      const auto neighbours = tree_.leaf_neighbours(leaf);
      const std::size_t list_size = neighbours.size();
      // The bounds on an active particle's reaches in this step's force and push: its leaf's
      // planned radius (the ghost keeps its h below it) and the support of its previous
      // density loop (the kick correction's).
      auto record_bound = [&](std::size_t i) {
        const double seen_squared = corrects_kick(i) ? seen_support_squared(i) : 0.0;
        return reach_bound_squared(std::max(leaf.radius * leaf.radius, seen_squared));
      };
      std::int32_t active = 0;
      double bound_squared = margin_squared * leaf.radius * leaf.radius;
      for (std::int32_t ii = leaf.begin; ii < leaf.end; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        if (!is_active(i)) continue;
        ++active;
        const double H = K::gamma * gas_.h[i];
        bound_squared = std::max({bound_squared, margin_squared * H * H, record_bound(i)});
      }
      if (active == 0) continue;
      auto walk = [&](const auto& entries) {
        for (std::int32_t ii = leaf.begin; ii < leaf.end; ++ii) {
          const auto i = static_cast<std::size_t>(ii);
          if (!is_active(i)) continue;
          candidates.reach_squared = -1.0;  // none collected for i yet
          if (listed.index.size() < listed.used + list_size)
            listed.index.resize(std::max(listed.used + list_size, 2 * listed.index.size()));
          ListedEntries later{record_bound(i), leaf_reach_bound_squared_.data(),
                              listed.index.data() + listed.used};
          compute_particle_density(c, leaf, i, candidates, entries, &later);
          listed_begin_[i] = static_cast<std::uint32_t>(listed.used);
          listed_size_[i] = static_cast<std::uint32_t>(later.size);
          listed.used += later.size;
          if (settings_.iterate_h) iterate_smoothing_length(c, leaf, i, candidates, entries);
        }
      };
      if (active < active_for_leaf_entries) {
        walk(AllEntries{});
      } else {
        near_entries.fill(neighbours, leaf_box_[l], leaf_box_.data(), bound_squared,
                          leaf_reach_bound_squared_.data());
        walk(&near_entries);
      }
    }
  }

  template <class Entries>
  void iterate_smoothing_length(std::size_t c, const Leaf& leaf, std::size_t i,
                                NeighbourCandidates& candidates, const Entries& entries) {
    CellReport& report = reports_[c];
    const SphParameters& sp = settings_.sph;
    const double cap = leaf.radius / K::gamma;
    for (int it = 0; it < sp.max_ghost_iterations; ++it) {
      const double h = gas_.h[i];
      double h_new = newton_smoothing_length(h, fields_.rho[i], fields_.drho_dh[i],
                                             gas_.mass[i], sp.resolution_eta, nu);
      bool held = false;  // the step wanted more than h_max or the cap allow
      if (h_new >= sp.h_max) {
        held = true;
        h_new = sp.h_max;
        if (h >= sp.h_max) {
          report.warnings.push_back(describe(i, c) + ": h reached SPH:h_max = " +
                                    std::to_string(sp.h_max));
          return;
        }
      }
      if (h_new > cap) {
        held = true;
        h_new = cap;
        if (h >= cap) {  // the tree was planned for smaller h: rebuild next step
          report.tree_limited = true;
          return;
        }
      }
      const double step = std::abs(h_new - h);
      if (step < sp.h_tolerance * h) return;
      // A small step is taken without another sum: rho follows h to first order, so the two
      // agree to about (dh/h)^2 (1e-6 at the default 1e-3, closer than a converged iteration
      // leaves them); the other sums (div v, curl v, the Laplacian of u, drho/dh) stay those
      // at the last h, less than h_tolerance_linearised away. With individual steps a
      // particle's first guess comes from further back: in the 64^3 Sedov blast 26 % of the
      // updates took a second sum for a first step between 1e-4 and 1e-3 (the global step:
      // 0.35 %), and the density tasks took about 10 % less time without it, for the same L1
      // norms and energy to 3-4 digits (docs/physics.md, docs/performance.md). A step held
      // at h_max or the cap sums again, so that the next iteration warns or asks for the
      // rebuild as before.
      if (!held && step < sp.h_tolerance_linearised * h) {
        fields_.rho[i] += fields_.drho_dh[i] * (h_new - h);
        gas_.h[i] = h_new;
        return;
      }
      gas_.h[i] = h_new;
      compute_particle_density(c, leaf, i, candidates, entries);
    }
    report.warnings.push_back(describe(i, c) + ": h did not converge in " +
                              std::to_string(sp.max_ghost_iterations) +
                              " iterations (SPH:max_ghost_iterations); carrying on with h = " +
                              std::to_string(gas_.h[i]));
  }

  // The ghost: Omega, div v, curl v, P, c and the switches of the cell's active particles from
  // their converged density sums; the leaves' reaches for the force loops.
  void finish_density(std::size_t c) {
    const TaskCell& cell = tree_.task_cells()[c];
    const auto leaves = tree_.leaves();
    for (std::int32_t l = cell.leaf_begin; l < cell.leaf_end; ++l) {
      const Leaf& leaf = leaves[l];
      double shortest = INFINITY;
      for (std::int32_t ii = leaf.begin; ii < leaf.end; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        if (consistent_kick_)
          active_step_[i] = is_active(i)
                                ? static_cast<double>(fields_.ti_end[i] - fields_.ti_begin[i])
                                : INFINITY;
        if (!is_active(i)) continue;
        finish_particle(i, c);
        if (consistent_kick_) shortest = std::min(shortest, active_step_[i]);
      }
      if (consistent_kick_) leaf_shortest_step_[l] = shortest;
      update_leaf_reach(static_cast<std::size_t>(l));
    }
  }

  void finish_particle(std::size_t i, std::size_t c) {
    const double h = gas_.h[i];
    const double rho = fields_.rho[i];
    CellReport& report = reports_[c];
    if (!(rho > 0.0) || !std::isfinite(rho)) {
      if (report.error.empty())
        report.error = describe(i, c) + ": density rho = " + std::to_string(rho) +
                       " is not positive and finite";
      return;
    }
    // A converged h with few particles inside the support means a few particles sit very
    // close (particle penetration in strong shocks): worth a warning. With none but itself
    // the density is meaningless.
    if (fields_.neighbours[i] < 2 && min_neighbours_ > 0 && report.error.empty())
      report.error = describe(i, c) + ": no neighbour inside the kernel (h = " +
                     std::to_string(h) + ")";
    else if (fields_.neighbours[i] < min_neighbours_ && report.few_neighbours++ == 0)
      report.first_few_neighbours = describe(i, c) + " has " +
                                    std::to_string(fields_.neighbours[i]) +
                                    " (h = " + std::to_string(h) + ")";
    const double omega = grad_h_factor(h, rho, fields_.drho_dh[i], nu);
    fields_.omega[i] = omega;
    DensityIncrement sums;
    sums.div_sum = fields_.div_v[i];
    fields_.div_v[i] = velocity_divergence(sums, rho, omega);
    fields_.curl_v[i] = fields_.curl_v[i] / (omega * rho);
    const double u = fields_.u_pred[i];
    fields_.P[i] = settings_.eos.pressure(rho, u);
    fields_.c[i] = settings_.eos.sound_speed(u);
    fields_.balsara[i] = settings_.sph.balsara_switch
                             ? balsara_switch(fields_.div_v[i], fields_.curl_v[i], fields_.c[i],
                                              0.5 * K::gamma * h)
                             : 1.0;
    const double since_last_loop = timeline_.physical_time(now_) - begin_time(i);
    if (sphenix_) update_switches(i, since_last_loop);
    fields_.div_v_rate[i] =
        velocity_divergence_rate(fields_.div_v[i], fields_.div_v_previous[i], since_last_loop);
    fields_.div_v_previous[i] = fields_.div_v[i];
    fields_.pressure_term[i] = fields_.P[i] / (omega * rho * rho);
    fields_.support_squared[i] = K::gamma * K::gamma * h * h;
    fields_.h_inv[i] = 1.0 / h;
    if (!std::isfinite(fields_.P[i]) || !std::isfinite(omega) || !std::isfinite(fields_.c[i])) {
      if (report.error.empty())
        report.error = describe(i, c) + ": non-finite pressure P = " +
                       std::to_string(fields_.P[i]) + " or grad-h term Omega = " +
                       std::to_string(omega) + " (u = " + std::to_string(u) + ")";
    }
  }

  // The SPHENIX viscosity and conduction alphas over the step that ends now (dt, the time
  // since the particle's last density loop; zero at the start), from this density loop's div v
  // and Laplacian of u and the last force loop's signal velocity and neighbours' alphas.
  void update_switches(std::size_t i, double dt) {
    const double H = K::gamma * gas_.h[i];
    const double c = fields_.c[i];
    fields_.alpha_visc[i] = updated_viscosity_alpha(fields_.alpha_visc[i], fields_.div_v[i],
                                                    fields_.div_v_previous[i], dt, H, c,
                                                    switches_);
    fields_.laplace_u[i] *= 2.0 / fields_.rho[i];
    fields_.alpha_diff[i] = updated_diffusion_alpha(
        fields_.alpha_diff[i], fields_.laplace_u[i], fields_.u_pred[i], dt, H,
        std::max(fields_.v_sig[i], 2.0 * c), fields_.alpha_visc_max_neighbours[i], switches_);
  }

  DissipationParticle dissipation_particle_of(std::size_t i) const {
    return {fields_.alpha_visc[i], fields_.alpha_diff[i], fields_.u_pred[i], fields_.P[i]};
  }

  ForceParticle<K> force_particle_of(std::size_t i) const {
    return ForceParticle<K>{KernelScale<K>::from_h_inv(fields_.h_inv[i]),
                            fields_.support_squared[i], 0.5 * K::gamma * gas_.h[i],
                            fields_.pressure_term[i], fields_.rho[i], fields_.c[i],
                            fields_.balsara[i]};
  }

  void compute_force(std::size_t c) {
    const bool xsph = settings_.sph.xsph_epsilon > 0.0;
    if (sphenix_)
      xsph ? compute_force_with<true, true>(c) : compute_force_with<false, true>(c);
    else
      xsph ? compute_force_with<true, false>(c) : compute_force_with<false, false>(c);
  }

  template <bool with_xsph, bool with_switches>
  void compute_force_with(std::size_t c) {
    const TaskCell& cell = tree_.task_cells()[c];
    const auto leaves = tree_.leaves();
    const double* m = gas_.mass.data();
    const double* vx = fields_.vx_pred.data();
    const double* vy = fields_.vy_pred.data();
    const double* vz = fields_.vz_pred.data();
    const TimeBin* bin = fields_.time_bin.data();
    const IntegerTime* ti_begin = fields_.ti_begin.data();
    const IntegerTime* ti_end = fields_.ti_end.data();
    const double* support_squared = fields_.support_squared.data();
    thread_local NeighbourCandidates kick_pairs;
    for (std::int32_t l = cell.leaf_begin; l < cell.leaf_end; ++l) {
      const Leaf& leaf = leaves[l];
      // The neighbour-consistent kick: the shortest step among the active particles of the
      // leaves in this leaf's neighbour list. An active particle whose step is not longer
      // has no pairs to correct (shorter_step_leaf below admits none of its leaves), so its
      // walk skips the collection: 23 % of the walks in the 64^3 Sedov blast, and the force
      // tasks 1-7 % less time (docs/performance.md, 2026-12-25, midday). The same test
      // per particle, over its listed entries, skipped 9 % more and cost more than that.
      double shortest_nearby = INFINITY;
      if (consistent_kick_ && leaf_active_[l])
        for (const LeafNeighbour& nb : tree_.leaf_neighbours(leaf))
          shortest_nearby = std::min(shortest_nearby, active_shortest_step(nb.leaf));
      for (std::int32_t ii = leaf.begin; ii < leaf.end; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        if (!is_active(i)) continue;
        const ForceParticle<K> pi = force_particle_of(i);
        const double vxi = vx[i], vyi = vy[i], vzi = vz[i];
        const Reach reach{pi.H_squared, support_squared};
        const LeafExtents extents{leaf_box_.data(), leaf_reach_squared_.data()};
        // The neighbour's bin, within the current supports (bin[j] read for every pair and
        // multiplied by 0 or 1: a load under a condition would keep the lanes scalar), as a
        // depth for the smallest and as itself for the largest among the sleeping neighbours
        // (those whose step does not end now: the limiter's wake-ups). Written out in both
        // pair functions below: a helper that built the sum from the force (tried 2026-12-21)
        // left 5-10 of tasks/sph_solver_3d.cpp's 42 vectorised lane loops scalar.
        auto in_reach = [&](std::size_t j, const PairSeparation& s) {
          return s.r2 < std::max(pi.H_squared, support_squared[j]) ? 1.0 : 0.0;
        };
        const IntegerTime now = now_;
        auto sleeping = [&](std::size_t j) { return ti_end[j] != now ? 1.0 : 0.0; };
        // The neighbour-consistent kick: only an active neighbour with a shorter step read
        // i's old factors for longer than i's own trapezoid gives them, so only such pairs
        // have something to correct. The force's walk over the neighbour list collects them
        // (kick_pairs): from the active leaves holding a step shorter than i's, the particles
        // active with a shorter step within the support of i's previous density loop too
        // (whose pairs its neighbours took during the step; outside both current supports a
        // pair adds no force now, so the force's own sum keeps to those).
        const IntegerTime step_i = ti_end[i] - ti_begin[i];
        const auto step = static_cast<double>(step_i);
        const bool correct_kick = corrects_kick(i) && shortest_nearby < step;
        const double seen_squared = correct_kick ? seen_support_squared(i) : 0.0;
        const Reach seen_reach{std::max(pi.H_squared, seen_squared), support_squared};
        auto shorter_step_leaf = [&](std::int32_t n) { return active_shortest_step(n) < step; };
        auto gather = [&]<class Sum>(auto&& pair) {
          return correct_kick
                     ? gather_particle_and_collect<Sum>(
                           tree_, tree_.leaf_neighbours(leaf), listed_entries(c, i), i,
                           positions(), reach, extents, pair, seen_reach, shorter_step_leaf,
                           active_step_.data(), step, kick_pairs)
                     : gather_particle<Sum>(tree_, tree_.leaf_neighbours(leaf),
                                            listed_entries(c, i), i, positions(), reach,
                                            extents, pair);
        };
        ForceIncrement f;
        double neighbour_bin_depth = 0, neighbour_max_bin = 0;
        if constexpr (with_switches) {
          using Sum = ForceAndNeighbourBin<SphenixForceIncrement>;
          const DissipationParticle di = dissipation_particle_of(i);
          const double beta = visc_.beta;
          const Sum sum = gather.template operator()<Sum>(
              [&](std::size_t, std::size_t j, const PairSeparation& s) {
                return Sum{sphenix_force_pair<K, with_xsph>(
                               s, pi, di, force_particle_of(j), dissipation_particle_of(j),
                               m[j], RelativeVelocity{vxi - vx[j], vyi - vy[j], vzi - vz[j]},
                               beta),
                           bin_depth(bin[j]) * in_reach(j, s),
                           bin[j] * in_reach(j, s) * sleeping(j)};
              });
          f = sum.force.force;
          fields_.alpha_visc_max_neighbours[i] = sum.force.alpha_visc_max;
          neighbour_bin_depth = sum.neighbour_bin_depth;
          neighbour_max_bin = sum.neighbour_max_bin;
        } else {
          using Sum = ForceAndNeighbourBin<ForceIncrement>;
          const Sum sum = gather.template operator()<Sum>(
              [&](std::size_t, std::size_t j, const PairSeparation& s) {
                return Sum{force_pair<K, with_xsph>(
                               s, pi, force_particle_of(j), m[j],
                               RelativeVelocity{vxi - vx[j], vyi - vy[j], vzi - vz[j]}, visc_),
                           bin_depth(bin[j]) * in_reach(j, s),
                           bin[j] * in_reach(j, s) * sleeping(j)};
              });
          f = sum.force;
          neighbour_bin_depth = sum.neighbour_bin_depth;
          neighbour_max_bin = sum.neighbour_max_bin;
        }
        fields_.ax[i] = f.ax;
        fields_.ay[i] = f.ay;
        fields_.az[i] = f.az;
        fields_.du_dt[i] = settings_.eos.isothermal() ? 0.0 : f.du_dt;
        fields_.v_sig[i] = f.v_sig;
        if constexpr (with_xsph) {
          fields_.xsph_x[i] = f.xsph_x;
          fields_.xsph_y[i] = f.xsph_y;
          fields_.xsph_z[i] = f.xsph_z;
        }
        if (limiter_) {
          fields_.min_neighbour_bin[i] = static_cast<TimeBin>(bin_of_depth(neighbour_bin_depth));
          fields_.max_neighbour_bin[i] = static_cast<TimeBin>(neighbour_max_bin);
        }
        reports_[c].interactions += static_cast<std::uint64_t>(f.count);
        if (consistent_kick_) {
          // No pairs (half the active particles of the 64^3 Sedov blast): a sum of nothing.
          const KickCorrection k = correct_kick && kick_pairs.size > 0
                                       ? kick_correction<with_switches>(i, kick_pairs, pi, step)
                                       : KickCorrection{};
          fields_.kick_correction_ax[i] = k.ax;
          fields_.kick_correction_ay[i] = k.ay;
          fields_.kick_correction_az[i] = k.az;
          fields_.kick_correction_du_dt[i] = settings_.eos.isothermal() ? 0.0 : k.du_dt;
        }
      }
    }
  }

  // Whether active particle i's force corrects its kick (a step of nonzero length with the
  // neighbour-consistent kick): its force walk then reaches the support of its previous
  // density loop too, which the entries its density walk records must cover.
  bool corrects_kick(std::size_t i) const {
    return consistent_kick_ && fields_.ti_end[i] > fields_.ti_begin[i];
  }

  // The shortest step among leaf n's particles active now (infinite if none is): what the
  // kick correction's search admits a leaf by, and the force task's skip tests.
  double active_shortest_step(std::int32_t n) const {
    return leaf_active_[n] ? leaf_shortest_step_[n] : INFINITY;
  }

  double seen_support_squared(std::size_t i) const {
    const double H = K::gamma / fields_.seen_h_inv[i];
    return H * H;
  }

  // The neighbour-consistent kick (docs/physics.md): during the step of active particle i,
  // which ends now, a neighbour j read i's factors of its previous density loop ("seen"); j's
  // kicks took the pair with them for all of i's step but the last half of j's own, while
  // i's trapezoid gives the new factors ("now") half of i's step. So i's second half kick
  // takes the pair with w F_now + (1 - w) F_seen, w = min(1, step_j / step_i), F being what
  // j adds to i's acceleration and du/dt with i's factors (j's are the same in both): the
  // correction is the sum of (1 - w) (F_seen - F_now) over the active neighbours.
  // `pairs`: those neighbours, collected by the force's walk (compute_force_with).
  template <bool with_switches>
  KickCorrection kick_correction(std::size_t i, const NeighbourCandidates& pairs,
                                 const ForceParticle<K>& now_i, double step) const {
    const double* m = gas_.mass.data();
    const double* vx = fields_.vx_pred.data();
    const double* vy = fields_.vy_pred.data();
    const double* vz = fields_.vz_pred.data();
    const double h_seen = 1.0 / fields_.seen_h_inv[i];
    const ForceParticle<K> seen_i{KernelScale<K>::from_h_inv(fields_.seen_h_inv[i]),
                                  seen_support_squared(i),
                                  0.5 * K::gamma * h_seen,
                                  fields_.seen_pressure_term[i],
                                  fields_.seen_rho[i],
                                  fields_.seen_c[i],
                                  fields_.seen_balsara[i]};
    const double vxi = vx[i], vyi = vy[i], vzi = vz[i];
    const DissipationParticle now_d =
        sphenix_ ? dissipation_particle_of(i) : DissipationParticle{};
    const DissipationParticle seen_d{sphenix_ ? fields_.seen_alpha_visc[i] : 0.0,
                                     sphenix_ ? fields_.seen_alpha_diff[i] : 0.0, now_d.u,
                                     fields_.seen_P[i]};
    return gather_candidates<KickCorrection>(
        pairs, i, std::numeric_limits<double>::infinity(),
        [&](std::size_t, std::size_t j, const PairSeparation& s) {
          // Only neighbours whose steps end now (a neighbour woken earlier may have a
          // shorter step that runs on: it is left out) and are shorter than i's were
          // collected (by active_step_): j tiles i's step.
          const double stale = 1.0 - active_step_[j] / step;
          const RelativeVelocity v{vxi - vx[j], vyi - vy[j], vzi - vz[j]};
          const ForceParticle<K> pj = force_particle_of(j);
          ForceIncrement f_now, f_seen;
          if constexpr (with_switches) {
            const DissipationParticle dj = dissipation_particle_of(j);
            f_now = sphenix_force_pair<K>(s, now_i, now_d, pj, dj, m[j], v, visc_.beta).force;
            f_seen =
                sphenix_force_pair<K>(s, seen_i, seen_d, pj, dj, m[j], v, visc_.beta).force;
          } else {
            f_now = force_pair<K>(s, now_i, pj, m[j], v, visc_);
            f_seen = force_pair<K>(s, seen_i, pj, m[j], v, visc_);
          }
          // j == i (r = 0) adds nothing to either.
          return KickCorrection{stale * (f_seen.ax - f_now.ax), stale * (f_seen.ay - f_now.ay),
                                stale * (f_seen.az - f_now.az),
                                stale * (f_seen.du_dt - f_now.du_dt)};
        });
  }

  // After the second half kick: nothing may be NaN, infinite, or a negative energy.
  void check_cell(std::size_t c) {
    const TaskCell& cell = tree_.task_cells()[c];
    CellReport& report = reports_[c];
    if (!report.error.empty()) return;
    for (std::int32_t ii = cell.begin; ii < cell.end; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      if (!is_active(i)) continue;
      const double values[] = {gas_.x[i], gas_.y[i], gas_.z[i], gas_.vx[i], gas_.vy[i],
                               gas_.vz[i], fields_.ax[i], fields_.ay[i], fields_.az[i],
                               gas_.u[i], fields_.du_dt[i], gas_.h[i]};
      bool finite = true;
      for (double v : values) finite = finite && std::isfinite(v);
      if (!finite || gas_.u[i] < 0.0) {
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      ": v = (%g, %g, %g), a = (%g, %g, %g), u = %g, du/dt = %g, h = %g, "
                      "rho = %g, P = %g",
                      gas_.vx[i], gas_.vy[i], gas_.vz[i], fields_.ax[i], fields_.ay[i],
                      fields_.az[i], gas_.u[i], fields_.du_dt[i], gas_.h[i], fields_.rho[i],
                      fields_.P[i]);
        report.error = describe(i, c) +
                       (finite ? ": negative internal energy" : ": non-finite value") + buf;
        return;
      }
    }
  }

  // The new bin of every active particle: its time step (CFL and volume change) capped by
  // TimeIntegration:dt_max, rounded down to a power of two, no larger than the timeline allows
  // at now_ (a particle moves to a larger bin only at a multiple of the larger step), and with
  // the limiter at most limiter_bins_ above its neighbours' smallest bin.
  void compute_time_step(std::size_t c) {
    const TaskCell& cell = tree_.task_cells()[c];
    CellReport& report = reports_[c];
    const TimeSteppingSettings& ts = settings_.time;
    const int allowed = largest_bin_allowed_at(now_);
    int cell_min = max_time_bin + 1;
    for (std::int32_t ii = cell.begin; ii < cell.end; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      if (!is_active(i)) continue;
      double dt =
          sph_time_step(K::gamma * gas_.h[i], fields_.v_sig[i], fields_.div_v[i], limits_);
      if (gravity_) {  // dt = sqrt(2 eta eps / |a_gravity|)
        const double a2 = fields_.gravity_ax[i] * fields_.gravity_ax[i] +
                          fields_.gravity_ay[i] * fields_.gravity_ay[i] +
                          fields_.gravity_az[i] * fields_.gravity_az[i];
        if (a2 > 0.0)
          dt = std::min(dt, std::sqrt(2.0 * settings_.gravity.eta * settings_.gravity.softening /
                                      std::sqrt(a2)));
      }
      if (dt < ts.dt_min && report.error.empty()) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      ": its time step %.6g is below TimeIntegration:dt_min = %.6g (v_sig = "
                      "%.6g, div v = %.6g, h = %.6g)",
                      dt, ts.dt_min, fields_.v_sig[i], fields_.div_v[i], gas_.h[i]);
        report.error = describe(i, c) + buf;
      }
      int bin = std::min(timeline_.bin_for_time_step(std::min(dt, ts.dt_max)), allowed);
      if (limiter_) bin = std::min(bin, fields_.min_neighbour_bin[i] + limiter_bins_);
      bin = std::max(bin, 0);
      // Atomic (relaxed) stores: the wake-up pushes of neighbouring cells read them meanwhile.
      std::atomic_ref(fields_.time_bin[i]).store(static_cast<TimeBin>(bin), relaxed);
      cell_min = std::min(cell_min, bin);
      // With a global step the bin is the smallest over all particles, set after the graph.
      std::atomic_ref(fields_.ti_begin[i]).store(now_, relaxed);
      if (!ts.global_time_step)
        std::atomic_ref(fields_.ti_end[i]).store(now_ + ticks_of_bin(bin), relaxed);
      // Only a sleeping neighbour more than wake_up_bins_ above the new bin needs waking.
      if (pushing_wake_ups_ && far_above(fields_.max_neighbour_bin[i], bin))
        push_wake_ups(c, i, bin);
    }
    cell_state_[c].min_new_bin = cell_min;
  }

  // The wake-ups that active particle i, in its new bin b, asks of its sleeping neighbours j
  // more than wake_up_bins_ above b (within r < max(H_i, H_j): the force's neighbours): j's
  // wake-up bin is lowered to b (an atomic minimum, so the result is the smallest such b
  // whatever the order), and j's leaf is flagged for its limiter task (limit_time_step).
  // Pushed from the active side: only the active particles whose force loop met a sleeping
  // neighbour that far above (max_neighbour_bin) walk their neighbours again, 8 % of the
  // updates in the 64^3 Sedov blast. Pulled from the sleeping side, as this was until
  // 2026-12-21, every leaf near an active one was scanned and its sleeping particles searched
  // their active neighbours: the same wake-ups, 3.6 % slower (docs/performance.md).
  // The neighbours' bins and steps are read as their own cells' time-step tasks may be
  // writing them (atomic relaxed loads): a neighbour seen as sleeping here may be active,
  // and limit_time_step checks again once every step near it is set.
  void push_wake_ups(std::size_t c, std::size_t i, int b) {
    thread_local NeighbourCandidates found;
    const PositionView pos = positions();
    const double reach_i = fields_.support_squared[i];
    const auto leaves = tree_.leaves();
    const LeafExtents extents{leaf_box_.data(), leaf_reach_squared_.data()};
    for_each_leaf_in_reach(
        tree_, tree_.leaf_neighbours(leaves[tree_.leaf_of(i)]), listed_entries(c, i), i, pos,
        reach_i, extents,
        [&](double sx, double sy, double sz, const Leaf& other) {
          found.make_room(static_cast<std::size_t>(other.end - other.begin) + filter_slack);
          const std::size_t kept = filter_within_reach(
              sx, sy, sz, pos, other.begin, other.end, reach_i, fields_.support_squared.data(),
              found.index.data(), found.dx.data(), found.dy.data(), found.dz.data(),
              found.r2.data(), 0);
          bool pushed = false;
          for (std::size_t k = 0; k < kept; ++k) {
            const std::size_t j = found.index[k];
            if (!far_above(std::atomic_ref(fields_.time_bin[j]).load(relaxed), b) ||
                std::atomic_ref(fields_.ti_begin[j]).load(relaxed) == now_ ||
                std::atomic_ref(fields_.ti_end[j]).load(relaxed) == now_)
              continue;
            std::atomic_ref wake_bin(fields_.wake_bin[j]);
            TimeBin current = wake_bin.load(relaxed);
            while (b < current && !wake_bin.compare_exchange_weak(current, b, relaxed)) {
            }
            pushed = true;
          }
          if (pushed)
            std::atomic_ref(leaf_wake_pending_[static_cast<std::size_t>(&other - leaves.data())])
                .store(std::uint8_t{1}, relaxed);
        });
  }

  // The wake-up of Saitoh & Makino (2009): a sleeping particle j whose bin is more than
  // wake_up_bins_ above the new bin b of an active neighbour ends its step at the neighbour's
  // next step end, now + 2^b, instead of its own later end. (With wake_up_bins_ = 1 rather
  // than limiter_bins_ = 2 the 64^3 Sedov blast's L1_rho is 0.2098 instead of 0.2112 (one
  // global step: 0.2090) and its largest total-energy error 1.3e-3 instead of 1.9e-3 with
  // the plain kick, for 9 % more updates; waking at 0 would change nothing, since bins nest:
  // a particle one bin above b ends its step by now + 2^b anyway. docs/accuracy.md.) Its
  // first half kick was for the longer step, so v and u are corrected by a (dt_new - dt_old)/2;
  // the part of the step already drifted used the old half-step velocity, so the position owes
  // dv (now - t_begin), which its next drift adds.
  void limit_time_step(std::size_t c) {
    const TaskCell& cell = tree_.task_cells()[c];
    CellReport& report = reports_[c];
    const auto leaves = tree_.leaves();
    const TimeBin* bin = fields_.time_bin.data();
    const IntegerTime now = now_;
    bool woke = false;
    for (std::int32_t l = cell.leaf_begin; l < cell.leaf_end; ++l) {
      if (!leaf_wake_pending_[l]) continue;
      leaf_wake_pending_[l] = 0;
      for (std::int32_t jj = leaves[l].begin; jj < leaves[l].end; ++jj) {
        const auto j = static_cast<std::size_t>(jj);
        const int b = fields_.wake_bin[j];
        if (b > max_time_bin) continue;
        fields_.wake_bin[j] = max_time_bin + 1;
        // Pushed on what the neighbour's time-step task saw: j may have been active.
        if (was_active(j) || !far_above(bin[j], b)) continue;
        const IntegerTime wake_at = now + ticks_of_bin(b);
        if (wake_at >= fields_.ti_end[j]) continue;
        wake(j, wake_at);
        ++report.woken;
        woke = true;
      }
    }
    if (woke) {
      CellState& st = cell_state_[c];
      st.ti_end_min = earliest_end(c);
      st.max_speed = max_drift_speed(c);
      for (std::int32_t i = cell.begin; i < cell.end; ++i) {
        const double p2 = fields_.pending_dx[i] * fields_.pending_dx[i] +
                          fields_.pending_dy[i] * fields_.pending_dy[i] +
                          fields_.pending_dz[i] * fields_.pending_dz[i];
        st.max_pending = std::max(st.max_pending, std::sqrt(p2));
      }
    }
  }

  // Whether a sleeping particle in bin `sleeping_bin` is woken by an active neighbour whose
  // new bin is `active_bin` (more than wake_up_bins_ above it).
  bool far_above(int sleeping_bin, int active_bin) const {
    return sleeping_bin > active_bin + wake_up_bins_;
  }

  // (The bin itself is left alone: the particle's next bin is chosen when it is active,
  // limited by its neighbours' bins.)
  void wake(std::size_t j, IntegerTime wake_at) {
    const double t_begin = timeline_.physical_time(fields_.ti_begin[j]);
    const double delta = 0.5 * (timeline_.physical_time(wake_at) -
                                timeline_.physical_time(fields_.ti_end[j]));
    kick_particle(j, delta);
    // The part of the step already drifted owes the velocity change a delta times its length.
    const double drifted = timeline_.physical_time(now_) - t_begin;
    fields_.pending_dx[j] += delta * fields_.ax[j] * drifted;
    fields_.pending_dy[j] += delta * fields_.ay[j] * drifted;
    fields_.pending_dz[j] += delta * fields_.az[j] * drifted;
    fields_.ti_end[j] = wake_at;
  }

  GasParticles& gas_;
  SphSolverSettings settings_;
  Timeline timeline_;
  SphFields fields_;
  CellTree tree_;
  std::vector<BoundingBox> leaf_box_;         // written by the drift of the leaf's cell
  std::vector<double> leaf_reach_squared_;    // written by the drift and ghost of its cell
  std::vector<double> leaf_reach_bound_squared_;  // its reaches' bound until the next rebuild
  // Per task cell, the entries its active particles' density walks recorded (ListedEntries;
  // written by its density task, read by its force and time-step tasks), and per particle
  // where its own are.
  struct CellListedEntries {
    std::vector<std::uint32_t> index;
    std::size_t used = 0;
  };
  std::vector<CellListedEntries> listed_;
  std::vector<std::uint32_t> listed_begin_, listed_size_;
  TaskGraph graph_;
  const CoScheduledTasks* co_scheduled_ = nullptr;  // during step(): another solver's tasks
  // Not yet taken by take_changed_trajectories: the particles whose trajectory changed
  // (current order), or every particle.
  std::vector<std::uint32_t> changed_trajectories_;
  bool every_trajectory_changed_ = true;
  bool gravity_ = false;  // gravity on the gas (SphSolverSettings::gravity)
  std::vector<CellTasks> ids_;
  std::vector<CellReport> reports_;
  std::vector<CellState> cell_state_;
  // The rebuild's storage, kept for the next one (a fresh array of every particle costs its
  // allocation and first touch at every rebuild): the reordering, the radii, the order.
  PermuteScratch permute_scratch_;
  std::vector<double> rebuild_radius_;
  std::vector<std::size_t> rebuild_order_;
  std::vector<std::uint8_t> cell_active_, cell_needed_, leaf_active_;
  std::vector<std::uint8_t> leaf_changed_;  // refresh_moved_leaves' flags
  // Per leaf, the shortest step (ticks) among its active particles (written by the ghost of
  // its cell; read with leaf_active_): the neighbour-consistent kick's search.
  std::vector<double> leaf_shortest_step_;
  // Per particle, with the consistent kick: its step if active, else infinite (set by the
  // ghost of the step's active cells, the only ones the kick correction's gather visits).
  std::vector<double> active_step_;
  // Per leaf, with the limiter: some particle's wake_bin was lowered this step (set by the
  // pushes of push_wake_ups, cleared by the limiter task of the leaf's cell).
  std::vector<std::uint8_t> leaf_wake_pending_;
  bool pushing_wake_ups_ = false;  // the step's graph has the limiter's tasks
  std::vector<std::int32_t> active_cells_, needed_cells_;
  ViscosityParameters visc_;
  bool sphenix_ = false;  // SPH:scheme: sphenix (the switches are allocated and evolved)
  SphenixSwitchParameters switches_;
  TimeStepLimits limits_;
  double target_neighbours_ = 0;
  int min_neighbours_ = 2;
  bool limiter_ = true;
  int limiter_bins_ = 2;  // the largest bin difference between neighbours
  int wake_up_bins_ = 1;  // a sleeping particle further above an active one's new bin wakes
  bool consistent_kick_ = false;  // the neighbour-consistent second half kick
  IntegerTime now_ = 0, next_end_ = 0;
  int local_rank_ = 0;  // every cell is local until the MPI layer partitions them
  bool force_rebuild_ = false;
  std::int64_t rebuilds_ = 0;
  double rebuild_seconds_ = 0.0;  // wall time in rebuild()
  std::size_t entries_after_sort_ = 0;  // the neighbour-list entries of the last sort's tree
  StepStatistics stats_;
  std::optional<std::filesystem::path> dump_prefix_;
};

// The solver for the kernel `choice` in Dim dimensions (one instantiation per
// tasks/sph_solver_<Dim>d.cpp).
template <int Dim>
std::unique_ptr<HydroSolver> make_sph_solver_in(GasParticles& gas,
                                                const SphSolverSettings& settings) {
  return dispatch_kernel<Dim>(settings.sph.kernel,
                              [&](auto kernel) -> std::unique_ptr<HydroSolver> {
                                return std::make_unique<SphSolverImpl<decltype(kernel)>>(
                                    gas, settings);
                              });
}

}  // namespace kestrel::sph_detail
