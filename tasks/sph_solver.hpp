// The SPH solver: the cell tree, the task graph of a step and the task bodies, for the kernel
// and dimension chosen at start-up.
#pragma once

#include <array>
#include <cmath>
#include <span>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/timeline.hpp"
#include "domain/box.hpp"
#include "domain/cell_tree.hpp"
#include "domain/particles.hpp"
#include "physics/conserved_quantities.hpp"
#include "tasks/task_graph.hpp"
#include "tasks/time_stepping.hpp"
#include "physics/hydro/equation_of_state.hpp"
#include "physics/hydro/sph_equations.hpp"
#include "physics/hydro/sph_fields.hpp"
#include "physics/hydro/sph_parameters.hpp"

namespace kestrel {

struct SphSolverSettings {
  SphParameters sph;
  EquationOfState eos;
  TreeParameters tree;
  Box box;
  TimeSteppingSettings time;
  double u_min = 0.0;        // internal-energy floor (from SPH:minimal_temperature)
  int min_neighbours = -1;   // warn below this many neighbours; -1: a quarter of the target
                             // (a particle with none but itself is an error unless 0)
  bool iterate_h = true;     // false keeps the given h (brute-force comparisons)
  // Gravity on the gas (self-gravity or an external potential; tasks/gravity_solver.hpp): the
  // gravity solver writes each particle's gravitational acceleration before a step, the force
  // loop adds it to the hydrodynamic one, and the time step also obeys
  // dt = sqrt(2 eta eps / |a_gravity|).
  struct Gravity {
    bool on = false;
    double eta = 0.025;
    double softening = 0.0;  // Plummer-equivalent eps of the gas
  } gravity;
};

// Each gas particle steps in its own power-of-two bin (or all in one with
// TimeSteppingSettings::global_time_step) with kick-drift-kick: the second half kick of a step,
// the choice of the next bin and the first half kick of the next step happen together, when
// the particle is active. A step of the solver goes to the earliest end of a particle's step;
// only the cells holding active particles, and their neighbour cells (drifted lazily), get
// tasks.
class HydroSolver {
 public:
  virtual ~HydroSolver() = default;

  // At time_begin: densities (iterating h), forces, first bins and first half kicks.
  virtual void initialise() = 0;
  // The earliest end of a particle's step: the time the next step() goes to.
  virtual IntegerTime next_end() const = 0;
  virtual IntegerTime current_time() const = 0;
  // Work of another solver that runs in the graph of an SPH step (gravity on the gas). Called
  // once the step's particle order is final (after the drift and a rebuild, if one is due),
  // before the graph is frozen: adds its tasks and returns the task after which every
  // gravitational acceleration of the gas (gravity_accelerations()) is written. The second
  // half kicks wait on it; density and force tasks run alongside.
  using CoScheduledTasks = std::function<TaskId(TaskGraph&)>;
  // Advances to next_end(); `step` numbers the step in messages.
  virtual void step(std::int64_t step, const CoScheduledTasks& with = {}) = 0;
  virtual const StepStatistics& last_step() const = 0;

  // The gas state at physical time t (every particle drifted, velocities and energies
  // predicted to t), written into `gas`, in the order of fields(); the solver is not changed.
  virtual void predict(double t, GasParticles& gas) const = 0;
  // The gas's totals at physical time t, without predict()'s copy (the statistics' outputs):
  // the sums of conserved_quantities() over the gas of predict(t), in the same order. Bitwise
  // the same but for the angular momentum, whose cross products the compiler may fuse into
  // FMAs the other way round (its round-off: 1e-17 in the Noh 2D run, about 0).
  virtual ConservedQuantities predicted_totals(double t) const = 0;

  // Gas whose trajectory changed since the last call: between its kicks a particle drifts
  // on a straight line, x(t') = x(t) + w (t' - t) with its drift velocity w (v, plus XSPH's),
  // until its next kick and new XSPH velocity (it was active) or a wake-up (the limiter's
  // kick and position correction) change w or x. Another solver that follows the gas
  // (gravity) drifts it itself and takes only these: every particle at the first call and
  // after initialise(), then those of the last step. Written into `out` at physical time t
  // (the current time or later, before the next step), and forgotten here. (In a periodic
  // box the positions are wrapped into it; the follower's then agree modulo the box.)
  virtual void take_changed_trajectories(double t, ParticleTrajectories& out) = 0;
  // The particles whose step ends at the current time, in the solver's order: for another
  // solver's tasks in the step's graph (a CoScheduledTasks call).
  virtual void active_particles(std::vector<std::uint32_t>& out) const = 0;
  // Where the gravity solver writes the gravitational accelerations (with
  // SphSolverSettings::gravity; fields().ic_index keys the particles), for the active
  // particles before their second half kick, which adds them to the hydrodynamic ones.
  virtual std::array<std::span<double>, 3> gravity_accelerations() = 0;

  virtual const SphFields& fields() const = 0;
  virtual const CellTree& tree() const = 0;
  virtual std::int64_t rebuild_count() const = 0;
  // The time of the tasks of its step graphs (the co-scheduled gravity tasks included) and of
  // its initialisation, by kind; and the wall time of its rebuilds (outside the graphs).
  virtual const TaskTimes& task_times() const = 0;
  virtual double rebuild_seconds() const = 0;

  // Records the next step's task graph and per-task timings into files <prefix>.dot and
  // <prefix>_timings.txt.
  virtual void dump_next_step(const std::filesystem::path& prefix) = 0;

  virtual std::string kernel_name() const = 0;
  virtual double kernel_gamma() const = 0;
  virtual double target_neighbours() const = 0;
};

// Builds the solver for settings.sph.kernel and settings.box.dimension. The solver keeps a
// reference to `gas`, whose arrays it sorts into the cell tree.
std::unique_ptr<HydroSolver> make_sph_solver(GasParticles& gas, const SphSolverSettings& settings);

}  // namespace kestrel
