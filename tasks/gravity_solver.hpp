// Time integration of particles that feel only gravity (dark matter, stars, and gas when the
// scene has no hydro): self-gravity from the FMM (tasks/gravity_forces.hpp) and/or an external
// potential, each particle in its own power-of-two bin on the integer timeline with
// kick-drift-kick (docs/physics.md, "Gravity").
//
// The solver keeps its own copies of the particles (positions, velocities, masses, softening,
// accelerations, potentials, bins), sorted into the gravity octree; `predict` writes the state
// at any time back in the store's order. A step goes to the earliest end of a particle's step:
// particles are drifted per task node when a task first reads them, the tree is rebuilt
// when more than Gravity:rebuild_frequency of the particles are active (otherwise task nodes
// with active particles, now or at the last forces, or whose velocities changed otherwise,
// recompute their multipoles from the drifted positions and the quiet ones drift theirs:
// tasks/gravity_forces.hpp, SourceDrift), forces are computed for the active particles only,
// and those get the second half kick, a new bin and the first half kick. SPH gas is drifted
// here too, with the SPH solver's drift velocities (HydroGas), and kicked by the SPH solver;
// its force and kick tasks run in the SPH step's graph (begin_step, add_step_tasks,
// finish_step).
#pragma once

#include <memory>
#include <span>
#include <string>

#include "domain/octree.hpp"
#include "domain/particles.hpp"
#include "physics/gravity/external_potentials.hpp"
#include "tasks/gravity_forces.hpp"
#include "tasks/task_graph.hpp"
#include "tasks/time_stepping.hpp"

namespace kestrel {

struct GravitySolverSettings {
  bool self_gravity = true;
  // Gas is moved by the SPH solver (Physics:hydro: sph): its particles are sources and targets
  // here, their trajectories come in with each step (HydroGas) and their accelerations go
  // out to the SPH solver, which kicks them.
  bool gas_from_hydro = false;
  GravityForceSettings forces;
  gravity::ExternalPotential external;
  double eta = 0.025;                 // dt = sqrt(2 eta eps / |a|)
  double softening_dark_matter = 0.0; // Plummer-equivalent eps of PartType1 and PartType4
  double softening_baryons = 0.0;     // of PartType0
  double rebuild_frequency = 0.01;
  OctreeParameters tree;
  TimeSteppingSettings time;
};

// Per particle type, in the store's order: what snapshots and statistics need.
struct GravityFieldsOfType {
  std::vector<double> potential;           // self-gravity + external, specific
  std::vector<double> self_potential;      // self-gravity only
  std::vector<double> external_potential;  // external only
  std::vector<double> ax, ay, az;          // total acceleration
};
struct GravityOutputFields {
  GravityFieldsOfType gas, dark_matter, stars;
  GravityFieldsOfType& of(ParticleType t) {
    return t == ParticleType::gas ? gas : t == ParticleType::dark_matter ? dark_matter : stars;
  }
  double potential_energy = 0;  // 1/2 sum m phi_self + sum m phi_ext
};

// The gas of the SPH solver at a step, by its index in the SPH solver's current order. The
// gravity solver drifts the gas itself, on the straight lines the SPH solver drifts it on
// (HydroSolver::take_changed_trajectories), and takes only the particles whose line changed.
struct HydroGas {
  // Every particle at the first step; then those kicked or woken since the last step: their
  // positions at the step's time and their drift velocities.
  const ParticleTrajectories* changed = nullptr;
  std::span<const std::uint32_t> ic_index;  // each particle's index in the initial conditions
  std::span<const std::uint32_t> active;    // the particles whose force is due now
  std::span<double> ax, ay, az;             // gravity, written for the active ones
};

class GravitySolver {
 public:
  virtual ~GravitySolver() = default;
  // At time_begin: forces of every particle, first bins and first half kicks (`gas` with
  // gas_from_hydro: every gas particle active).
  virtual void initialise(const HydroGas* gas = nullptr) = 0;
  // The earliest end of a step of the particles this solver kicks.
  virtual IntegerTime next_end() const = 0;
  virtual void step(std::int64_t step) = 0;
  // A step to `ti` (<= next_end()), with the SPH solver's gas (gas_from_hydro): begin_step,
  // the tasks of add_step_tasks in a graph of their own, finish_step.
  virtual void step_to(std::int64_t step, IntegerTime ti, const HydroGas* gas) = 0;
  // The same step in three parts, so that its tasks can run in another solver's graph (the
  // SPH step's, alongside its density and force tasks). begin_step drifts, takes the gas
  // (which must stay valid until finish_step) and rebuilds the tree if due; add_step_tasks
  // adds the force and kick tasks and returns the task after which every acceleration of the
  // step is written (gas ones included); finish_step, once the graph has run, reports the
  // first error, and gives the next step's first half kicks and the next end.
  virtual void begin_step(std::int64_t step, IntegerTime ti, const HydroGas* gas) = 0;
  virtual TaskId add_step_tasks(TaskGraph& graph) = 0;
  virtual void finish_step() = 0;
  virtual const StepStatistics& last_step() const = 0;
  virtual std::int64_t rebuild_count() const = 0;
  // The time of the tasks of the graphs this solver ran on its own (its steps without the SPH
  // solver's; tasks it adds to the SPH step's graph are in that solver's times).
  virtual const TaskTimes& own_graph_times() const = 0;
  // The state at physical time t: positions drifted and velocities predicted to t, written
  // into `out` (which has the store's layout); with `fields`, the potentials and accelerations
  // of every particle at t (a full force evaluation on the predicted positions). With
  // gas_from_hydro, out.gas must hold the gas predicted to t already (in the SPH solver's
  // order, whose initial-conditions indices are `gas_ic_index`); it is only read.
  virtual void predict(double t, ParticleStore& out, GravityOutputFields* fields,
                       std::span<const std::uint32_t> gas_ic_index = {}) const = 0;
  virtual std::string description() const = 0;  // for the banner
};

// Takes copies of the particles of `store` (every type it holds).
std::unique_ptr<GravitySolver> make_gravity_solver(const ParticleStore& store,
                                                   const GravitySolverSettings& settings);

}  // namespace kestrel
