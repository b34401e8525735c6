// Self-gravity forces on the gravity octree: the fast multipole method (Cartesian expansions of
// src/physics/gravity/multipole_expansion.hpp, order chosen at run time) or direct summation,
// as tasks of a TaskGraph. Each call computes accelerations and potentials of the active
// particles from all particles; every task writes only its own task node's data, and every sum
// runs in a fixed order, so results are bitwise identical for any number of threads.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>

#include "domain/octree.hpp"
#include "physics/gravity/gravity_parameters.hpp"
#include "tasks/task_graph.hpp"

namespace kestrel {

struct GravityForceSettings {
  double G = 1.0;
  bool direct = false;  // direct summation over all pairs (checks)
  MultipoleAcceptance mac = MultipoleAcceptance::adaptive;
  double theta_cr = 0.7;     // geometric criterion: (r_A + r_B) < theta_cr |R|
  double epsilon_fmm = 1e-3; // adaptive: estimated force error < epsilon_fmm |a_previous|
  int order = 4;             // multipole order P (1 ... 6)
};

// Particles in tree order. `support`: the softening kernel's support H = 2.8 eps (0:
// Newtonian).
struct GravitySources {
  std::span<const double> x, y, z, mass, support;
  // If given, called (from any task, any number of times) before the particles of a task node
  // are read: the owner drifts them to the current time on the first call (positions of task
  // nodes nobody reads stay where they were; their multipoles are drifted, SourceDrift).
  std::function<void(std::int32_t task_node)> make_current;
};

// Written for the active particles only: acceleration and specific potential (self-gravity).
struct GravityResults {
  std::span<double> ax, ay, az, potential;
};

// How the sources moved since the last computation of the same GravityForces: every particle
// drifted by v dt with the velocities given, which changed since only for the particles active
// in that computation (their kicks came after it) and in the task nodes flagged in
// `moved_task_nodes` (SPH gas woken by the time-step limiter, by the index in
// Octree::task_nodes()). With it, task nodes without active particles now or then, and not
// flagged, skip P2M and M2M: their centres of mass move with their mean
// velocity (exact for particles on straight lines) and their radii grow by dt times the
// largest speed relative to it (a bound), while their moments are kept (as SWIFT drifts its
// multipoles; the moments' own change is the approximation).
struct SourceDrift {
  std::span<const double> vx, vy, vz;  // tree order, the velocities of the drift
  double dt = 0.0;                     // since the last computation
  bool same_tree = false;              // no rebuild (and no reordering) since then
  std::span<const std::uint8_t> moved_task_nodes;  // empty: none
};

struct GravityWorkCounts {
  std::uint64_t particle_pairs = 0;     // P2P (or direct) pair evaluations
  std::uint64_t multipole_to_local = 0; // M2L interactions
  std::uint64_t multipole_to_particle = 0; // M2P interactions
  std::uint64_t particles_in_multipoles = 0; // particles whose P2M was computed (not drifted)
};

class GravityForces {
 public:
  using AfterTaskNode = std::function<void(std::int32_t)>;
  virtual ~GravityForces() = default;
  // Adds the tasks of one computation of the accelerations and potentials of the particles
  // with active[i] != 0 (all of them if `active` is empty) to `graph`, and returns a task
  // that completes once every result is final (the point another solver's tasks wait on).
  // `a_previous` holds each particle's |a| from its last force (the adaptive criterion's
  // scale); empty, the geometric criterion with theta_cr is used. If given, `after(t)` runs
  // in a task of its own once task node t's results are final. With `drift` (and a previous
  // computation that had one), the multipoles of quiet task nodes are drifted, not rebuilt.
  // The tree, the spans and the objects they view must stay valid until the graph has run.
  virtual TaskId add_tasks(TaskGraph& graph, const Octree& tree, const GravitySources& sources,
                           std::span<const std::uint8_t> active,
                           std::span<const double> a_previous, const GravityResults& out,
                           AfterTaskNode after = {}, const SourceDrift* drift = nullptr) = 0;
  // The work done by the last computation (once its graph has run).
  virtual GravityWorkCounts counts() const = 0;
  virtual const GravityForceSettings& settings() const = 0;

  // add_tasks into a graph of its own, run at once.
  GravityWorkCounts compute(const Octree& tree, const GravitySources& sources,
                            std::span<const std::uint8_t> active,
                            std::span<const double> a_previous, const GravityResults& out,
                            AfterTaskNode after = {}, const SourceDrift* drift = nullptr);
};

// The FMM at settings.order, or direct summation with settings.direct.
std::unique_ptr<GravityForces> make_gravity_forces(const GravityForceSettings& settings);

}  // namespace kestrel
