// Time integration of gravity-only particles (see gravity_solver.hpp).
//
// Kick-drift-kick in each particle's own bin: a particle active at t (its step [t_b, t_e] ends
// there) gets v += a(t) (t_e - t_b) / 2 (the second half kick of the step that ended), a new
// step dt = min(sqrt(2 eta eps / |a_self|), external criterion, dt_max) rounded down to a
// power-of-two bin allowed at t, and v += a(t) dt_new / 2 (the first half kick). Between
// kicks positions drift with the half-kicked velocity, which makes the scheme the symplectic
// leapfrog for a global step; outputs predict v(t) = v + a (t - t_mid), corrected to second
// order with the acceleration at t when the output computes it (snapshots, statistics).
#include "tasks/gravity_solver.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "tasks/task_kinds.hpp"
#include "physics/gravity/softened_gravity.hpp"

namespace kestrel {

namespace {

struct GravityParticles {
  std::vector<double> x, y, z, vx, vy, vz, mass, support, softening;
  std::vector<double> ax, ay, az;              // total, at the particle's last kick
  std::vector<double> self_ax, self_ay, self_az, self_potential, external_potential;
  std::vector<double> a_self_norm;             // |a_self| of the last force (adaptive MAC)
  std::vector<IntegerTime> ti_begin, ti_end;
  std::vector<TimeBin> bin;
  std::vector<std::uint8_t> type;              // ParticleType as int
  std::vector<std::uint32_t> index;            // in the store's arrays of its type
  std::vector<std::uint64_t> id;               // ParticleIDs

  template <class F>
  void for_each_array(F&& f) {
    f(x); f(y); f(z); f(vx); f(vy); f(vz); f(mass); f(support); f(softening);
    f(ax); f(ay); f(az); f(self_ax); f(self_ay); f(self_az); f(self_potential);
    f(external_potential); f(a_self_norm); f(ti_begin); f(ti_end); f(bin); f(type); f(index); f(id);
  }
  void resize(std::size_t n) {
    for_each_array([n](auto& a) { a.resize(n); });
  }
  std::size_t size() const { return x.size(); }
};

std::string type_name(std::uint8_t t) {
  return std::string(particle_type_name(static_cast<ParticleType>(t)));
}

class GravitySolverImpl final : public GravitySolver {
 public:
  GravitySolverImpl(const ParticleStore& store, const GravitySolverSettings& s)
      : settings_(s), timeline_(s.time.timeline) {
    std::size_t n = 0;
    for (ParticleType t : all_particle_types) n += store.count(t);
    p_.resize(n);
    std::size_t k = 0;
    for (ParticleType t : all_particle_types) {
      const KinematicArrays& a = store.kinematics(t);
      const double eps =
          t == ParticleType::gas ? s.softening_baryons : s.softening_dark_matter;
      for (std::size_t i = 0; i < a.size(); ++i, ++k) {
        p_.x[k] = a.x[i];
        p_.y[k] = a.y[i];
        p_.z[k] = a.z[i];
        p_.vx[k] = a.vx[i];
        p_.vy[k] = a.vy[i];
        p_.vz[k] = a.vz[i];
        p_.mass[k] = a.mass[i];
        p_.softening[k] = eps;
        p_.support[k] = gravity::plummer_to_support * eps;
        p_.type[k] = static_cast<std::uint8_t>(t);
        p_.index[k] = static_cast<std::uint32_t>(i);
        p_.id[k] = a.id[i];
        p_.ti_begin[k] = p_.ti_end[k] = 0;
        p_.bin[k] = 0;
      }
    }
    if (s.self_gravity) forces_ = make_gravity_forces(s.forces);
    gas_count_ = store.gas.size();
    own_count_ = n - (s.gas_from_hydro ? gas_count_ : 0);
    active_.assign(n, 1);
    rebuild();
  }

  std::string description() const override {
    std::string d;
    const auto& f = settings_.forces;
    char buf[200];
    if (settings_.self_gravity) {
      if (f.direct)
        std::snprintf(buf, sizeof buf, "self-gravity by direct summation");
      else if (f.mac == MultipoleAcceptance::adaptive)
        std::snprintf(buf, sizeof buf,
                      "self-gravity FMM (order %d, adaptive MAC epsilon_fmm %g)", f.order,
                      f.epsilon_fmm);
      else
        std::snprintf(buf, sizeof buf, "self-gravity FMM (order %d, geometric MAC theta_cr %g)",
                      f.order, f.theta_cr);
      d = buf;
    }
    if (settings_.external.enabled()) {
      if (!d.empty()) d += ", ";
      d += "external potential";
    }
    return d;
  }

  void initialise(const HydroGas* gas) override {
    std::fill(active_.begin(), active_.end(), 1);
    ti_now_ = 0;
    gas_ = gas;
    if (gas) {
      take_changed_trajectories(*gas);
      take_active_gas(*gas, nullptr);
    }
    active_nodes_.resize(tree_.task_nodes().size());
    for (std::size_t k = 0; k < active_nodes_.size(); ++k)
      active_nodes_[k] = static_cast<std::int32_t>(k);
    if (settings_.self_gravity) {
      // The adaptive criterion needs |a|: a first pass with the geometric one gives it.
      if (settings_.forces.mac == MultipoleAcceptance::adaptive && !settings_.forces.direct) {
        const GravitySources src{p_.x, p_.y, p_.z, p_.mass, p_.support};
        forces_->compute(tree_, src, {}, {},
                         GravityResults{p_.self_ax, p_.self_ay, p_.self_az, p_.self_potential});
        for (std::size_t i = 0; i < p_.size(); ++i) p_.a_self_norm[i] = self_norm(i);
        have_norms_ = true;
      }
    }
    first_ = true;
    rebuilt_ = false;
    drift_ = SourceDrift{p_.vx, p_.vy, p_.vz, 0.0, false};
    prepare_active();
    run_own_graph();
    finish_step();
  }

  IntegerTime next_end() const override { return next_end_; }
  const StepStatistics& last_step() const override { return last_; }
  std::int64_t rebuild_count() const override { return rebuilds_; }
  const TaskTimes& own_graph_times() const override { return own_graph_times_; }

  void step(std::int64_t step) override { step_to(step, next_end_, nullptr); }

  void step_to(std::int64_t step, IntegerTime ti_next, const HydroGas* gas) override {
    begin_step(step, ti_next, gas);
    run_own_graph();
    finish_step();
  }

  void begin_step(std::int64_t step, IntegerTime ti_next, const HydroGas* gas) override {
    step_ = step;
    if (ti_next > next_end_ || ti_next <= ti_now_)
      throw PhysicsError("step " + std::to_string(step) +
                         ": the gravity solver was asked to step to a time it cannot reach");
    since_forces_ = timeline_.physical_time(ti_next) - timeline_.physical_time(ti_now_);
    ti_now_ = ti_next;
    gas_ = gas;
    // Particles are drifted per task node when a task reads them (make_current); only the
    // task nodes with particles due now are scanned.
    for (std::size_t k = 0; k < node_drift_.size(); ++k)
      node_state_[k].store(node_drift_[k] == ti_now_ ? current : stale, std::memory_order_relaxed);
    if (gas) take_changed_trajectories(*gas);
    mark_active(false);
    std::size_t count = 0;
    for (std::int32_t k : active_nodes_) {
      const OctreeNode& node = tree_.nodes()[tree_.task_nodes()[k]];
      for (std::int32_t i = node.begin; i < node.end; ++i) count += active_[i];
    }
    rebuilt_ = false;
    if (static_cast<double>(count) >
        settings_.rebuild_frequency * static_cast<double>(p_.size())) {
      drift_every_node();
      rebuild();
      rebuilt_ = true;
      mark_active(true);
    }
    // Since the last forces every particle moved on a straight line with its velocity (the SPH
    // gas with its drift velocity), except the particles active then (kicked since) and the
    // SPH gas whose line changed (the task nodes in moved_nodes_).
    drift_ = SourceDrift{p_.vx, p_.vy, p_.vz, since_forces_, !rebuilt_, moved_nodes_};
    first_ = false;
    prepare_active();
  }

  TaskId add_step_tasks(TaskGraph& graph) override {
    auto kick = [this](std::int32_t t) { kick_node(t, errors_, slot_of_[t]); };
    if (settings_.self_gravity) {
      const GravitySources src{p_.x, p_.y, p_.z, p_.mass, p_.support,
                               [this](std::int32_t t) { make_current(slot_of_[t]); }};
      const GravityResults out{p_.self_ax, p_.self_ay, p_.self_az, p_.self_potential};
      const TaskId done = forces_->add_tasks(
          graph, tree_, src, active_,
          have_norms_ ? std::span<const double>(p_.a_self_norm) : std::span<const double>(),
          out, kick, &drift_);
      have_norms_ = true;
      return done;
    }
    // An external potential alone: a kick task per task node with active particles.
    const TaskId done = graph.add(task_kinds::index<task_kinds::GravityDone>, 0, {});
    for (std::int32_t k : active_nodes_) {
      const std::int32_t t = tree_.task_nodes()[k];
      const TaskId kick_task = graph.add(task_kinds::index<task_kinds::KickGravity>, t,
                                         [this, kick, k, t] {
                                           make_current(k);
                                           kick(t);
                                         });
      graph.add_dependency(kick_task, done);
    }
    return done;
  }

  void finish_step() override {
    for (const auto& e : errors_)
      if (!e.empty()) throw PhysicsError(e);
    if (settings_.time.global_time_step) {
      int bin = max_time_bin;
      for (std::size_t i = 0; i < p_.size(); ++i)
        if (!is_hydro_gas(i)) bin = std::min<int>(bin, p_.bin[i]);
      for (std::size_t i = 0; i < p_.size(); ++i) p_.bin[i] = static_cast<TimeBin>(bin);
    }
    for (std::int32_t k : active_nodes_) {
      const OctreeNode& node = tree_.nodes()[tree_.task_nodes()[k]];
      for (std::int32_t i = node.begin; i < node.end; ++i)
        if (active_[i] && !is_hydro_gas(i)) first_half_kick(i);
      node_end_[k] = earliest_end(node);
    }
    // Without particles of its own to kick, the solver never ends a step before the run does.
    IntegerTime next = max_integer_time;
    for (IntegerTime e : node_end_) next = std::min(next, e);
    next_end_ = own_count_ > 0 ? next : std::numeric_limits<IntegerTime>::max();
    const GravityWorkCounts counts = settings_.self_gravity ? forces_->counts() : GravityWorkCounts{};
    last_ = StepStatistics{};
    last_.active = active_count_;
    last_.min_bin = first_ ? 0 : min_bin_;
    last_.max_bin = first_ ? 0 : max_bin_;
    last_.interactions = counts.particle_pairs + counts.multipole_to_local;
    last_.rebuilt = rebuilt_;
    gas_ = nullptr;
  }

  void predict(double t, ParticleStore& out, GravityOutputFields* fields,
               std::span<const std::uint32_t> gas_ic_index) const override {
    const std::size_t n = p_.size();
    // Each task node's particles were drifted last at its own time.
    std::vector<double> since_drift(n);
    for (std::size_t k = 0; k < node_drift_.size(); ++k) {
      const OctreeNode& node = tree_.nodes()[tree_.task_nodes()[k]];
      const double dt = t - timeline_.physical_time(node_drift_[k]);
      std::fill(since_drift.begin() + node.begin, since_drift.begin() + node.end, dt);
    }
    GravityParticles q;  // predicted positions in tree order (for the fields)
    if (fields) {
      q.x.resize(n);
      q.y.resize(n);
      q.z.resize(n);
    }
    const std::vector<std::uint32_t> gas_position = inverse(gas_ic_index);
    // The index in `out` of entry i.
    auto out_index = [&](std::size_t i) -> std::size_t {
      return is_hydro_gas(i) ? gas_position[p_.index[i]] : p_.index[i];
    };
    for (std::size_t i = 0; i < n; ++i) {
      KinematicArrays& a = out.kinematics(static_cast<ParticleType>(p_.type[i]));
      const std::size_t j = out_index(i);
      if (is_hydro_gas(i)) {
        if (fields) {
          q.x[i] = a.x[j];
          q.y[i] = a.y[j];
          q.z[i] = a.z[j];
        }
        continue;
      }
      const double t_mid =
          0.5 * (timeline_.physical_time(p_.ti_begin[i]) + timeline_.physical_time(p_.ti_end[i]));
      const double dt = since_drift[i];
      a.x[j] = p_.x[i] + p_.vx[i] * dt;
      a.y[j] = p_.y[i] + p_.vy[i] * dt;
      a.z[j] = p_.z[i] + p_.vz[i] * dt;
      a.vx[j] = p_.vx[i] + p_.ax[i] * (t - t_mid);
      a.vy[j] = p_.vy[i] + p_.ay[i] * (t - t_mid);
      a.vz[j] = p_.vz[i] + p_.az[i] * (t - t_mid);
      if (fields) {
        q.x[i] = a.x[j];
        q.y[i] = a.y[j];
        q.z[i] = a.z[j];
      }
    }
    if (!fields) return;
    for (ParticleType type : all_particle_types) {
      GravityFieldsOfType& f = fields->of(type);
      const std::size_t m = out.count(type);
      for (auto* v : {&f.potential, &f.self_potential, &f.external_potential, &f.ax, &f.ay,
                      &f.az})
        v->assign(m, 0.0);
    }
    std::vector<double> ax(n, 0.0), ay(n, 0.0), az(n, 0.0), pot(n, 0.0);
    if (settings_.self_gravity) {
      auto forces = make_gravity_forces(settings_.forces);
      const GravitySources src{q.x, q.y, q.z, p_.mass, p_.support};
      forces->compute(tree_, src, {}, p_.a_self_norm, GravityResults{ax, ay, az, pot});
    }
    double energy = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const gravity::ExternalField e = settings_.external.at(q.x[i], q.y[i], q.z[i]);
      GravityFieldsOfType& f = fields->of(static_cast<ParticleType>(p_.type[i]));
      const std::size_t j = out_index(i);
      f.self_potential[j] = pot[i];
      f.external_potential[j] = e.potential;
      f.potential[j] = pot[i] + e.potential;
      f.ax[j] = ax[i] + e.ax;
      f.ay[j] = ay[i] + e.ay;
      f.az[j] = az[i] + e.az;
      energy += p_.mass[i] * (0.5 * pot[i] + e.potential);
      if (!is_hydro_gas(i)) {
        // With the acceleration at t known, the velocity to second order (trapezoidal rule
        // from the step's start): v(t) = v + a_b (t - t_mid) + (a_t - a_b) (t - t_b) / 2.
        KinematicArrays& k = out.kinematics(static_cast<ParticleType>(p_.type[i]));
        const double since_begin = t - timeline_.physical_time(p_.ti_begin[i]);
        k.vx[j] += 0.5 * (f.ax[j] - p_.ax[i]) * since_begin;
        k.vy[j] += 0.5 * (f.ay[j] - p_.ay[i]) * since_begin;
        k.vz[j] += 0.5 * (f.az[j] - p_.az[i]) * since_begin;
      }
    }
    fields->potential_energy = energy;
  }

 private:
  bool is_hydro_gas(std::size_t i) const {
    return settings_.gas_from_hydro && p_.type[i] == static_cast<std::uint8_t>(ParticleType::gas);
  }

  // position[ic] = the index of the gas particle with initial-conditions index ic.
  std::vector<std::uint32_t> inverse(std::span<const std::uint32_t> ic_index) const {
    std::vector<std::uint32_t> position(ic_index.size());
    for (std::size_t j = 0; j < ic_index.size(); ++j)
      position[ic_index[j]] = static_cast<std::uint32_t>(j);
    return position;
  }

  // The SPH gas whose trajectory changed since the last step: the task nodes holding it are
  // drifted to now first (the others' particles move on), then take its positions and drift
  // velocities, and recompute their multipoles (moved_nodes_).
  void take_changed_trajectories(const HydroGas& gas) {
    if (gas.ic_index.size() != gas_count_)
      throw std::logic_error("gravity solver: the SPH solver's gas count changed");
    for (std::int32_t k : moved_node_list_) moved_nodes_[k] = 0;
    moved_node_list_.clear();
    const ParticleTrajectories& c = *gas.changed;
    for (std::size_t m = 0; m < c.index.size(); ++m) {
      const std::size_t i = entry_of_gas_[gas.ic_index[c.index[m]]];
      const std::int32_t k = slot_of_entry_[i];
      make_current(static_cast<std::size_t>(k));
      p_.x[i] = c.x[m];
      p_.y[i] = c.y[m];
      p_.z[i] = c.z[m];
      p_.vx[i] = c.wx[m];
      p_.vy[i] = c.wy[m];
      p_.vz[i] = c.wz[m];
      if (!moved_nodes_[k]) {
        moved_nodes_[k] = 1;
        moved_node_list_.push_back(k);
      }
    }
  }

  // The SPH gas whose force is due: active, with its SPH index for the results; `node_flag`
  // (if given) marks the task nodes holding it.
  void take_active_gas(const HydroGas& gas, std::vector<std::uint8_t>* node_flag) {
    for (std::uint32_t j : gas.active) {
      const std::size_t i = entry_of_gas_[gas.ic_index[j]];
      active_[i] = 1;
      sph_index_[i] = j;
      if (node_flag) (*node_flag)[slot_of_entry_[i]] = 1;
    }
  }

  double self_norm(std::size_t i) const {
    return std::sqrt(p_.self_ax[i] * p_.self_ax[i] + p_.self_ay[i] * p_.self_ay[i] +
                     p_.self_az[i] * p_.self_az[i]);
  }

  void rebuild() {
    std::vector<std::size_t> order;
    tree_ = Octree::build(p_.x, p_.y, p_.z, settings_.tree, order);
    p_.for_each_array([&](auto& a) {
      auto copy = a;
      for (std::size_t i = 0; i < order.size(); ++i) a[i] = copy[order[i]];
    });
    {
      auto copy = active_;
      for (std::size_t i = 0; i < order.size(); ++i) active_[i] = copy[order[i]];
    }
    const auto task_nodes = tree_.task_nodes();
    slot_of_.assign(tree_.nodes().size(), -1);
    node_drift_.assign(task_nodes.size(), ti_now_);  // every particle was drifted to now
    node_state_ = std::make_unique<std::atomic<std::uint8_t>[]>(task_nodes.size());
    node_end_.resize(task_nodes.size());
    slot_of_entry_.resize(p_.size());
    for (std::size_t k = 0; k < task_nodes.size(); ++k) {
      const OctreeNode& node = tree_.nodes()[task_nodes[k]];
      slot_of_[task_nodes[k]] = static_cast<std::int32_t>(k);
      node_state_[k].store(current);
      node_end_[k] = earliest_end(node);
      std::fill(slot_of_entry_.begin() + node.begin, slot_of_entry_.begin() + node.end,
                static_cast<std::int32_t>(k));
    }
    entry_of_gas_.resize(gas_count_);
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (is_hydro_gas(i)) entry_of_gas_[p_.index[i]] = static_cast<std::uint32_t>(i);
    sph_index_.resize(p_.size());
    moved_nodes_.assign(task_nodes.size(), 0);
    moved_node_list_.clear();
    gas_node_.assign(task_nodes.size(), 0);
    active_nodes_.clear();
    ++rebuilds_;
  }

  // The earliest step end of the particles this solver kicks in a task node.
  IntegerTime earliest_end(const OctreeNode& node) const {
    IntegerTime e = std::numeric_limits<IntegerTime>::max();
    for (std::int32_t i = node.begin; i < node.end; ++i)
      if (!is_hydro_gas(static_cast<std::size_t>(i))) e = std::min(e, p_.ti_end[i]);
    return e;
  }

  // The active flags of the step: the particles this solver kicks whose step ends now, and
  // (with the SPH solver's gas) the gas it marks. Scans the task nodes with particles due now
  // (all of them with `all`).
  void mark_active(bool all) {
    const auto nodes = tree_.nodes();
    const auto task_nodes = tree_.task_nodes();
    for (std::int32_t k : active_nodes_) {
      const OctreeNode& node = nodes[task_nodes[k]];
      std::fill(active_.begin() + node.begin, active_.begin() + node.end, 0);
    }
    active_nodes_.clear();
    if (gas_) take_active_gas(*gas_, &gas_node_);
    for (std::size_t k = 0; k < task_nodes.size(); ++k) {
      if (!all && !gas_node_[k] && node_end_[k] != ti_now_) continue;
      gas_node_[k] = 0;
      const OctreeNode& node = nodes[task_nodes[k]];
      bool any = false;
      for (std::int32_t i = node.begin; i < node.end; ++i) {
        if (!is_hydro_gas(i)) active_[i] = p_.ti_end[i] == ti_now_;
        any = any || active_[i];
      }
      if (any) active_nodes_.push_back(static_cast<std::int32_t>(k));
    }
  }

  // Drifts task node k's particles from their drift time to now (the SPH gas with its drift
  // velocity: its line since its last change).
  void drift_node(std::size_t k) {
    const OctreeNode& node = tree_.nodes()[tree_.task_nodes()[k]];
    const double dt =
        timeline_.physical_time(ti_now_) - timeline_.physical_time(node_drift_[k]);
    for (std::int32_t i = node.begin; i < node.end; ++i) {
      p_.x[i] += p_.vx[i] * dt;
      p_.y[i] += p_.vy[i] * dt;
      p_.z[i] += p_.vz[i] * dt;
    }
    node_drift_[k] = ti_now_;
  }

  // Task node k at the current time: the first caller drifts it, others wait for that (a few
  // microseconds); every caller then reads the same positions, whoever drifted them.
  void make_current(std::size_t k) {
    std::atomic<std::uint8_t>& state = node_state_[k];
    if (state.load(std::memory_order_acquire) == current) return;
    std::uint8_t expected = stale;
    if (state.compare_exchange_strong(expected, drifting, std::memory_order_acq_rel)) {
      drift_node(k);
      state.store(current, std::memory_order_release);
      return;
    }
    while (state.load(std::memory_order_acquire) != current) std::this_thread::yield();
  }

  void drift_every_node() {
    tbb::parallel_for(std::size_t{0}, node_drift_.size(), [&](std::size_t k) {
      if (node_drift_[k] != ti_now_) drift_node(k);
      node_state_[k].store(current, std::memory_order_relaxed);
    });
  }

  // Kick, new bin and first half kick of the active particles of task node `t`.
  void kick_node(std::int32_t t, std::vector<std::string>& errors, std::size_t slot) {
    const OctreeNode& node = tree_.nodes()[t];
    const auto& ts = settings_.time;
    const double t_now = timeline_.physical_time(ti_now_);
    const int max_bin_now = largest_bin_allowed_at(ti_now_);
    for (std::int32_t i = node.begin; i < node.end; ++i) {
      if (!active_[i]) continue;
      const gravity::ExternalField e = settings_.external.at(p_.x[i], p_.y[i], p_.z[i]);
      double axi = e.ax, ayi = e.ay, azi = e.az;
      if (settings_.self_gravity) {
        axi += p_.self_ax[i];
        ayi += p_.self_ay[i];
        azi += p_.self_az[i];
        p_.a_self_norm[i] = self_norm(i);
      }
      p_.external_potential[i] = e.potential;
      if (!std::isfinite(axi) || !std::isfinite(ayi) || !std::isfinite(azi)) {
        if (errors[slot].empty())
          errors[slot] = particle_message(i) + ": its acceleration is not finite (" +
                         std::to_string(axi) + ", " + std::to_string(ayi) + ", " +
                         std::to_string(azi) +
                         "); coincident particles without softening?";
        continue;
      }
      if (is_hydro_gas(i)) {  // the SPH solver kicks it, with this acceleration added
        const std::size_t j = sph_index_[i];
        gas_->ax[j] = axi;
        gas_->ay[j] = ayi;
        gas_->az[j] = azi;
        continue;
      }
      const double dt_old =
          timeline_.physical_time(p_.ti_end[i]) - timeline_.physical_time(p_.ti_begin[i]);
      p_.vx[i] += 0.5 * dt_old * axi;
      p_.vy[i] += 0.5 * dt_old * ayi;
      p_.vz[i] += 0.5 * dt_old * azi;
      p_.ax[i] = axi;
      p_.ay[i] = ayi;
      p_.az[i] = azi;
      double dt = ts.dt_max;
      if (settings_.self_gravity && p_.a_self_norm[i] > 0.0)
        dt = std::min(dt, std::sqrt(2.0 * settings_.eta * p_.softening[i] / p_.a_self_norm[i]));
      dt = std::min(dt, settings_.external.time_step(p_.x[i], p_.y[i], p_.z[i]));
      if (dt < ts.dt_min) {
        if (errors[slot].empty()) {
          char buf[200];
          std::snprintf(buf, sizeof buf,
                        ": its time step %.6g is below TimeIntegration:dt_min = %.6g (|a| = "
                        "%.6g) at t = %.6g",
                        dt, ts.dt_min, std::sqrt(axi * axi + ayi * ayi + azi * azi), t_now);
          errors[slot] = particle_message(i) + buf;
        }
        continue;
      }
      const int bin = std::min(timeline_.bin_for_time_step(dt), max_bin_now);
      p_.bin[i] = static_cast<TimeBin>(std::max(bin, 0));
    }
  }

  void first_half_kick(std::size_t i) {
    p_.ti_begin[i] = ti_now_;
    p_.ti_end[i] = ti_now_ + ticks_of_bin(p_.bin[i]);
    const double dt =
        timeline_.physical_time(p_.ti_end[i]) - timeline_.physical_time(p_.ti_begin[i]);
    p_.vx[i] += 0.5 * dt * p_.ax[i];
    p_.vy[i] += 0.5 * dt * p_.ay[i];
    p_.vz[i] += 0.5 * dt * p_.az[i];
  }

  std::string particle_message(std::size_t i) const {
    char buf[200];
    std::snprintf(buf, sizeof buf, " at (%.6g, %.6g, %.6g)", p_.x[i], p_.y[i], p_.z[i]);
    return type_name(p_.type[i]) + " particle with ID " + std::to_string(p_.id[i]) + buf + (step_ > 0 ? " in step " + std::to_string(step_)
                                                           : std::string(" at the start"));
  }

  // Before the force tasks of a step: the error slots of the task nodes and the bins of the
  // steps that end now (for the step log).
  void prepare_active() {
    errors_.assign(tree_.task_nodes().size(), std::string());
    min_bin_ = max_time_bin + 1;
    max_bin_ = -1;
    active_count_ = 0;
    for (std::int32_t k : active_nodes_) {
      const OctreeNode& node = tree_.nodes()[tree_.task_nodes()[k]];
      for (std::int32_t i = node.begin; i < node.end; ++i)
        if (active_[i] && !is_hydro_gas(i)) {
          ++active_count_;
          min_bin_ = std::min<int>(min_bin_, p_.bin[i]);
          max_bin_ = std::max<int>(max_bin_, p_.bin[i]);
        }
    }
  }

  // The force and kick tasks of a step in a graph of their own.
  void run_own_graph() {
    TaskGraph graph;
    add_step_tasks(graph);
    graph.finalize();
    graph.run(~0u);
    own_graph_times_.add(graph.times());
  }

  GravitySolverSettings settings_;
  Timeline timeline_;
  GravityParticles p_;
  std::vector<std::uint8_t> active_;
  Octree tree_;
  std::unique_ptr<GravityForces> forces_;
  IntegerTime ti_now_ = 0, next_end_ = 0;
  std::int64_t rebuilds_ = 0, step_ = 0;
  TaskTimes own_graph_times_;
  bool have_norms_ = false;
  StepStatistics last_;
  // Between begin_step and finish_step: an error message per task node (the first of its
  // particles), the slot of each task node, and the step log's counts.
  std::vector<std::string> errors_;
  std::vector<std::int32_t> slot_of_;
  std::uint64_t active_count_ = 0;
  int min_bin_ = 0, max_bin_ = 0;
  bool first_ = false, rebuilt_ = false;
  // Per task node (by its slot, the index in tree_.task_nodes()): the time its particles were
  // drifted to, whether they are current in this step, and their earliest step end; the task
  // nodes with particles active in this step.
  static constexpr std::uint8_t stale = 0, drifting = 1, current = 2;
  std::vector<IntegerTime> node_drift_, node_end_;
  std::unique_ptr<std::atomic<std::uint8_t>[]> node_state_;
  std::vector<std::int32_t> active_nodes_;
  std::size_t own_count_ = 0;   // particles this solver kicks (not the SPH solver's gas)
  double since_forces_ = 0.0;   // physical time since the last step's forces
  SourceDrift drift_;           // how the sources moved since then
  std::size_t gas_count_ = 0;
  const HydroGas* gas_ = nullptr;  // during a step with the SPH solver's gas
  // The SPH gas: the entry of each (by initial-conditions index), the task node (slot) of
  // each entry, the SPH index of the active ones in this step; the task nodes whose gas
  // changed its line since the last forces (flags and list), and those with active gas.
  std::vector<std::uint32_t> entry_of_gas_, sph_index_;
  std::vector<std::int32_t> slot_of_entry_, moved_node_list_;
  std::vector<std::uint8_t> moved_nodes_, gas_node_;
};

}  // namespace

std::unique_ptr<GravitySolver> make_gravity_solver(const ParticleStore& store,
                                                   const GravitySolverSettings& settings) {
  return std::make_unique<GravitySolverImpl>(store, settings);
}

}  // namespace kestrel
