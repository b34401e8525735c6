// A Kestrel run: start-up checks, the time loop, snapshots and logs.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>

#include "app/command_line.hpp"
#include "core/timeline.hpp"
#include "tasks/gravity_solver.hpp"
#include "tasks/sph_solver.hpp"
#include "app/output_schedule.hpp"
#include "domain/top_level_grid.hpp"
#include "io/initial_conditions.hpp"
#include "io/parameters.hpp"
#include "io/run_logs.hpp"
#include "io/snapshot.hpp"

namespace kestrel {

struct RunSummary {
  std::int64_t steps = 0;
  std::uint64_t particle_updates = 0;
  int snapshots_written = 0;
  double wall_seconds = 0;
};

class Simulation {
 public:
  // Reads and checks everything (parameters were read already); writes nothing.
  Simulation(RunParameters params, int threads);
  ~Simulation();

  const RunParameters& parameters() const { return params_; }
  const InitialConditions& state() const { return state_; }
  int threads() const { return threads_; }

  const HydroSolver* hydro() const { return hydro_.get(); }
  const GravitySolver* gravity() const { return gravity_.get(); }

  // Runs from time_begin to time_end, writing snapshots, timesteps.txt, statistics.txt and
  // used_parameters.yml into the current directory. With `task_dump_step`, writes the task
  // graph and timings of that step.
  RunSummary run(std::optional<long> task_dump_step = std::nullopt);

 private:
  void check_enabled_physics() const;
  void prepare_gas();
  void prepare_gravity();
  void write_snapshot_at(double time);
  SnapshotContent snapshot_content(double time) const;
  // The state at `time` (every particle drifted there, velocities and energies predicted),
  // for outputs between steps; the run's state is not touched.
  ParticleStore predicted_state(double time,
                                GravityOutputFields* gravity_fields = nullptr) const;
  void drift_collisionless(ParticleStore& particles, double dt) const;
  void drift_all(ParticleStore& particles, double dt) const;
  ConservedQuantities totals_at(double time) const;
  // The SPH solver's gas at integer time ti for the gravity solver: the particles whose
  // trajectory changed since the last call, and those whose step ends at ti (every particle
  // with `all_active`).
  HydroGas gas_for_gravity(IntegerTime ti, bool all_active);

  RunParameters params_;
  int threads_ = 1;
  InitialConditions state_;
  TopLevelGrid grid_;
  std::unique_ptr<HydroSolver> hydro_;
  std::unique_ptr<GravitySolver> gravity_;  // self-gravity and external potentials
  // The totals of the last snapshot (with gravity: its potentials cost a full force
  // evaluation), reused by a statistics output at the same time from the same state.
  struct SnapshotTotals {
    double state_time = 0, time = 0;
    ConservedQuantities totals;
  };
  std::optional<SnapshotTotals> snapshot_totals_;
  ParticleTrajectories gas_changed_;  // gas_for_gravity's arrays
  std::vector<std::uint32_t> gas_active_;
  double time_ = 0;
  int next_snapshot_number_ = 0;
};

// Everything main() does, for tests: returns the exit code.
int kestrel_main(int argc, char** argv);

}  // namespace kestrel
