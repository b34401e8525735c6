// The FMM on the gravity octree and direct summation, as tasks (the class is in
// gravity_forces_impl.hpp, instantiated per order in gravity_forces_order_*.cpp).
//
// A call adds to a graph:
//   compute_multipoles(t) for every task node t  (P2M at leaves, M2M upwards, bottom-up), or
//     drift_multipoles(t) for a quiet one (with a SourceDrift: centres and radii moved)
//   -> combine_top_multipoles                      (M2M for the nodes above the task nodes)
//   -> for every task node t with active particles, a chain:
//        gravity_long_range(t) -> gravity_self(t) -> gravity_pair(t, u) for each near u
//        -> gravity_downward_pass(t) -> after(t) (kick_gravity, if given)
//   -> gravity_done                                (no work: what other solvers' tasks wait on).
// The near task nodes of t are those whose cubes touch or overlap t's (on a regular grid, t and
// its 26 neighbours). Every interaction task is a gather: a dual walk of (target
// node B under t, source node A) pairs; gravity_long_range(t) starts from (t, root), skips the
// near task nodes and always opens the top nodes holding one; gravity_self(t) and
// gravity_pair(t, u) also start from (t, root) but take only the sources of t or u (so the
// target is split as in one walk over the whole tree). Together every particle of the tree is
// accounted for exactly once, by an M2L onto B (when the acceptance criterion holds), an M2P,
// or P2P between leaves. The walk splits the larger of the two nodes (Dehnen 2002, sec. 3.2),
// always a source when the target is a leaf. The downward pass shifts the local expansions
// down to the leaves (L2L) and evaluates them at the active particles (L2P). Nothing outside t
// is written, and the chain and each walk have a fixed order, so the sums do not depend on
// scheduling. With Gravity:direct, one gravity_direct_sums(t) replaces the chain's walks.
// The tasks go into the caller's graph: in a step with SPH, into the SPH step's graph, where
// they run alongside the density and force tasks (tasks/sph_solver.hpp).
//
// Acceptance of (B, A), with R = |com_B - com_A| and r the largest distance of a node's
// particles from its centre of mass:
//  - always: r_A + r_B < R (the expansion converges) and R - r_A - r_B >= max(H_A, H_B), the
//    largest softening supports, so every pair across the two nodes is Newtonian;
//  - geometric: r_A + r_B < theta_cr R;
//  - adaptive (after Dehnen 2014, sec. 2.3; SWIFT's epsilon_fmm): in addition to the geometric
//    test (kept as a safety: near theta = 1 the series converges too slowly for any estimate),
//    the estimated force error of the truncated expansion, G M_A theta^P / ((1 - theta) R^2)
//    with theta = (r_A + r_B) / R (the tail of a series of ratio theta from order P on), is
//    below epsilon_fmm times the smallest |a| (from the previous step) of B's active
//    particles. For M2P the same with r_B = 0 and the particle's own |a|.
#include "tasks/gravity_forces.hpp"

#include <stdexcept>

namespace kestrel {

namespace gravity_detail {
template <int P>
std::unique_ptr<GravityForces> make_fmm_forces(const GravityForceSettings& s);
extern template std::unique_ptr<GravityForces> make_fmm_forces<1>(const GravityForceSettings&);
extern template std::unique_ptr<GravityForces> make_fmm_forces<2>(const GravityForceSettings&);
extern template std::unique_ptr<GravityForces> make_fmm_forces<3>(const GravityForceSettings&);
extern template std::unique_ptr<GravityForces> make_fmm_forces<4>(const GravityForceSettings&);
extern template std::unique_ptr<GravityForces> make_fmm_forces<5>(const GravityForceSettings&);
extern template std::unique_ptr<GravityForces> make_fmm_forces<6>(const GravityForceSettings&);
}  // namespace gravity_detail

GravityWorkCounts GravityForces::compute(const Octree& tree, const GravitySources& sources,
                                         std::span<const std::uint8_t> active,
                                         std::span<const double> a_previous,
                                         const GravityResults& out, AfterTaskNode after,
                                         const SourceDrift* drift) {
  TaskGraph graph;
  add_tasks(graph, tree, sources, active, a_previous, out, std::move(after), drift);
  graph.finalize();
  graph.run(~0u);
  return counts();
}

std::unique_ptr<GravityForces> make_gravity_forces(const GravityForceSettings& s) {
  using namespace gravity_detail;
  switch (s.direct ? 1 : s.order) {
    case 1: return make_fmm_forces<1>(s);
    case 2: return make_fmm_forces<2>(s);
    case 3: return make_fmm_forces<3>(s);
    case 4: return make_fmm_forces<4>(s);
    case 5: return make_fmm_forces<5>(s);
    case 6: return make_fmm_forces<6>(s);
    default: break;
  }
  throw std::invalid_argument("Gravity:multipole_order must be 1 to 6");
}

}  // namespace kestrel
