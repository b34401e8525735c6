// The FMM's implementation, FmmForces<P> (the method is described at the head of
// tasks/gravity_forces.cpp).
// Included only by tasks/gravity_forces_order_*.cpp, which instantiate it for some multipole
// orders each: the unrolled expansion sums make every order a large compile, and separate
// translation units let a build compile them in parallel.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <memory>
#include <vector>

#include "physics/gravity/multipole_expansion.hpp"
#include "physics/gravity/softened_gravity.hpp"
#include "tasks/gravity_forces.hpp"
#include "tasks/task_graph.hpp"
#include "tasks/task_kinds.hpp"

namespace kestrel::gravity_detail {

namespace kinds = task_kinds;
namespace g = gravity;

struct NodeSummary {
  double com[3] = {0, 0, 0};
  double mass = 0;
  double radius = 0;       // largest distance of a particle from com
  double max_support = 0;  // largest softening support
  double a_min = 0;        // smallest |a_previous| of the active particles
  std::int32_t active = 0; // active particles
  double v_com[3] = {0, 0, 0};  // mass-weighted mean velocity (with a SourceDrift)
  double v_spread = 0;          // largest |v - v_com| of its particles
};

// Adds the softened field of particles [jb, je) to target i (per unit G), skipping i itself.
struct PairSum {
  double ax = 0, ay = 0, az = 0, potential = 0;
};
inline void add_pairs(const GravitySources& s, std::size_t i, std::int32_t jb, std::int32_t je,
                      PairSum& sum) {
  const double xi = s.x[i], yi = s.y[i], zi = s.z[i], hi = s.support[i];
  for (std::int32_t j = jb; j < je; ++j) {
    if (static_cast<std::size_t>(j) == i) continue;
    const double dx = xi - s.x[j], dy = yi - s.y[j], dz = zi - s.z[j];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const g::PairField f = g::softened_pair_field(r2, std::max(hi, s.support[j]));
    const double m = s.mass[j];
    sum.potential += m * f.potential_per_Gm;
    sum.ax -= m * f.force_factor * dx;
    sum.ay -= m * f.force_factor * dy;
    sum.az -= m * f.force_factor * dz;
  }
}

template <int P>
class FmmForces final : public GravityForces {
 public:
  explicit FmmForces(const GravityForceSettings& s) : settings_(s) {}
  const GravityForceSettings& settings() const override { return settings_; }

  GravityWorkCounts counts() const override {
    return {pairs_.load(), m2l_.load(), m2p_.load(), in_multipoles_.load()};
  }

  TaskId add_tasks(TaskGraph& graph, const Octree& tree, const GravitySources& sources,
                   std::span<const std::uint8_t> active, std::span<const double> a_previous,
                   const GravityResults& out, AfterTaskNode after,
                   const SourceDrift* drift) override {
    tree_ = &tree;
    src_ = sources;
    active_ = active;
    a_previous_ = a_previous;
    out_ = out;
    after_ = std::move(after);
    pairs_ = 0;
    m2l_ = 0;
    m2p_ = 0;
    in_multipoles_ = 0;
    const TaskId done = graph.add(kinds::index<kinds::GravityDone>, 0, {});
    if (tree.empty()) return done;
    const auto nodes = tree.nodes();
    const auto task_nodes = tree.task_nodes();
    // Quiet task nodes drift their summaries: possible on the same tree, after a computation
    // that recorded the velocities, for the nodes active neither now nor then.
    const bool can_drift = drift && drift->same_tree && velocities_recorded_ &&
                           summary_.size() == nodes.size() &&
                           was_active_.size() == task_nodes.size();
    velocities_ = drift ? std::array{drift->vx, drift->vy, drift->vz}
                        : std::array<std::span<const double>, 3>{};
    velocities_recorded_ = drift != nullptr;
    drift_dt_ = drift ? drift->dt : 0.0;
    const std::span<const std::uint8_t> moved =
        drift ? drift->moved_task_nodes : std::span<const std::uint8_t>();
    if (!can_drift) summary_.assign(nodes.size(), NodeSummary{});
    if (!settings_.direct) {
      multipole_.resize(nodes.size());
      local_.resize(nodes.size());
    }
    const TaskId combine = graph.add(kinds::index<kinds::CombineTopMultipoles>, 0,
                                     [this] { combine_top(); });
    std::vector<std::uint8_t> has_active(task_nodes.size(), 0);
    for (std::size_t k = 0; k < task_nodes.size(); ++k) {
      const OctreeNode& t = nodes[task_nodes[k]];
      if (active.empty()) {
        has_active[k] = t.count() > 0;
      } else {
        for (std::int32_t i = t.begin; i < t.end && !has_active[k]; ++i)
          has_active[k] = active[i] != 0;
      }
    }
    for (std::size_t k = 0; k < task_nodes.size(); ++k) {
      const std::int32_t t = task_nodes[k];
      const bool rebuild =
          !can_drift || has_active[k] || was_active_[k] || (!moved.empty() && moved[k]);
      const TaskId m = rebuild ? graph.add(kinds::index<kinds::ComputeMultipoles>, t,
                                           [this, t] { build_multipoles(t); })
                               : graph.add(kinds::index<kinds::DriftMultipoles>, t,
                                           [this, t] { drift_multipoles(t); });
      graph.add_dependency(m, combine);
    }
    was_active_ = has_active;
    for (std::size_t k = 0; k < task_nodes.size(); ++k) {
      if (!has_active[k]) continue;
      const std::int32_t t = task_nodes[k];
      // Direct summation: one task. The FMM: the long-range part (the tree without the task
      // nodes near t), then t with itself and with each near task node, in a fixed order
      // (each writes t's sums; the chain keeps them deterministic).
      TaskId previous;
      if (settings_.direct) {
        previous = graph.add(kinds::index<kinds::GravityDirectSums>, t,
                             [this, t] { direct_sums(t); });
        graph.add_dependency(combine, previous);
      } else {
        const std::vector<std::int32_t> near = near_task_nodes(t);
        previous = graph.add(kinds::index<kinds::GravityLongRange>, t, [this, t, near] {
          zero_sums(t);
          walk(t, WalkSources{.skip = near});
        });
        graph.add_dependency(combine, previous);
        for (std::int32_t u : near) {
          const int kind = u == t ? kinds::index<kinds::GravitySelf> : kinds::index<kinds::GravityPair>;
          const TaskId w =
              graph.add(kind, t, [this, t, u] { walk(t, WalkSources{.only = u}); });
          graph.add_dependency(previous, w);
          previous = w;
        }
      }
      const TaskId d = graph.add(kinds::index<kinds::GravityDownwardPass>, t,
                                 [this, t] { downward(t); });
      graph.add_dependency(previous, d);
      TaskId last = d;
      if (after_) {
        last = graph.add(kinds::index<kinds::KickGravity>, t, [this, t] { after_(t); });
        graph.add_dependency(d, last);
      }
      graph.add_dependency(last, done);
    }
    graph.add_dependency(combine, done);
    return done;
  }

 private:
  bool is_active(std::size_t i) const { return active_.empty() || active_[i] != 0; }

  // Summary (and multipole) of one node from its particles (a leaf) or its children.
  void summarise(std::int32_t index) {
    const OctreeNode& node = tree_->nodes()[index];
    NodeSummary& s = summary_[index];
    const GravitySources& p = src_;
    s = NodeSummary{};
    s.a_min = INFINITY;
    if (node.leaf()) {
      double m = 0, cx = 0, cy = 0, cz = 0;
      for (std::int32_t i = node.begin; i < node.end; ++i) {
        m += p.mass[i];
        cx += p.mass[i] * p.x[i];
        cy += p.mass[i] * p.y[i];
        cz += p.mass[i] * p.z[i];
        s.max_support = std::max(s.max_support, p.support[i]);
        if (is_active(i)) {
          ++s.active;
          if (!a_previous_.empty()) s.a_min = std::min(s.a_min, a_previous_[i]);
        }
      }
      s.mass = m;
      s.com[0] = cx / m;
      s.com[1] = cy / m;
      s.com[2] = cz / m;
      double r2 = 0;
      g::Coefficients<P> M{};
      for (std::int32_t i = node.begin; i < node.end; ++i) {
        const double dx = p.x[i] - s.com[0], dy = p.y[i] - s.com[1], dz = p.z[i] - s.com[2];
        r2 = std::max(r2, dx * dx + dy * dy + dz * dz);
        if (!settings_.direct) g::add_particle_to_multipole<P>(M, p.mass[i], dx, dy, dz);
      }
      s.radius = std::sqrt(r2);
      if (!settings_.direct) multipole_[index] = M;
      in_multipoles_ += static_cast<std::uint64_t>(node.count());
      if (velocities_recorded_) {
        const auto& [vx, vy, vz] = velocities_;
        double vcx = 0, vcy = 0, vcz = 0;
        for (std::int32_t i = node.begin; i < node.end; ++i) {
          vcx += p.mass[i] * vx[i];
          vcy += p.mass[i] * vy[i];
          vcz += p.mass[i] * vz[i];
        }
        s.v_com[0] = vcx / m;
        s.v_com[1] = vcy / m;
        s.v_com[2] = vcz / m;
        double w2 = 0;
        for (std::int32_t i = node.begin; i < node.end; ++i) {
          const double wx = vx[i] - s.v_com[0], wy = vy[i] - s.v_com[1], wz = vz[i] - s.v_com[2];
          w2 = std::max(w2, wx * wx + wy * wy + wz * wz);
        }
        s.v_spread = std::sqrt(w2);
      }
      return;
    }
    double m = 0, cx = 0, cy = 0, cz = 0;
    for (int c = 0; c < node.child_count; ++c) {
      const NodeSummary& k = summary_[node.first_child + c];
      m += k.mass;
      cx += k.mass * k.com[0];
      cy += k.mass * k.com[1];
      cz += k.mass * k.com[2];
      s.max_support = std::max(s.max_support, k.max_support);
      s.active += k.active;
      s.a_min = std::min(s.a_min, k.a_min);
    }
    s.mass = m;
    s.com[0] = cx / m;
    s.com[1] = cy / m;
    s.com[2] = cz / m;
    g::Coefficients<P> M{};
    for (int c = 0; c < node.child_count; ++c) {
      const NodeSummary& k = summary_[node.first_child + c];
      const double sx = k.com[0] - s.com[0], sy = k.com[1] - s.com[1], sz = k.com[2] - s.com[2];
      s.radius = std::max(s.radius, std::sqrt(sx * sx + sy * sy + sz * sz) + k.radius);
      if (!settings_.direct) g::add_shifted_multipole<P>(M, multipole_[node.first_child + c], sx, sy, sz);
    }
    if (!settings_.direct) multipole_[index] = M;
    if (velocities_recorded_) {
      double vcx = 0, vcy = 0, vcz = 0;
      for (int c = 0; c < node.child_count; ++c) {
        const NodeSummary& k = summary_[node.first_child + c];
        vcx += k.mass * k.v_com[0];
        vcy += k.mass * k.v_com[1];
        vcz += k.mass * k.v_com[2];
      }
      s.v_com[0] = vcx / m;
      s.v_com[1] = vcy / m;
      s.v_com[2] = vcz / m;
      for (int c = 0; c < node.child_count; ++c) {
        const NodeSummary& k = summary_[node.first_child + c];
        const double wx = k.v_com[0] - s.v_com[0], wy = k.v_com[1] - s.v_com[1],
                     wz = k.v_com[2] - s.v_com[2];
        s.v_spread = std::max(s.v_spread, std::sqrt(wx * wx + wy * wy + wz * wz) + k.v_spread);
      }
    }
  }

  // A quiet task node's nodes over drift_dt_: the centre of mass moves with the mean velocity
  // (exact: its particles move on straight lines with unchanged velocities), the radius grows
  // by the largest relative speed (a bound on every particle's distance from it); the moments
  // about the centre are kept.
  void drift_multipoles(std::int32_t t) {
    auto drift = [this](std::int32_t j) {
      NodeSummary& s = summary_[j];
      for (int d = 0; d < 3; ++d) s.com[d] += s.v_com[d] * drift_dt_;
      s.radius += s.v_spread * drift_dt_;
    };
    const OctreeNode& node = tree_->nodes()[t];
    drift(t);
    if (!node.leaf())
      for (std::int32_t j = node.first_child; j < node.descendants_end; ++j) drift(j);
  }

  void build_multipoles(std::int32_t t) {
    const OctreeNode& node = tree_->nodes()[t];
    make_current(node);
    if (!node.leaf())
      for (std::int32_t j = node.descendants_end - 1; j >= node.first_child; --j) summarise(j);
    summarise(t);
  }

  void combine_top() {
    const auto nodes = tree_->nodes();
    for (std::int32_t j = static_cast<std::int32_t>(nodes.size()) - 1; j >= 0; --j)
      if (nodes[j].task_node < 0) summarise(j);
  }

  bool accept(std::int32_t b, std::int32_t a, double& rx, double& ry, double& rz) const {
    const NodeSummary& B = summary_[b];
    const NodeSummary& A = summary_[a];
    rx = B.com[0] - A.com[0];
    ry = B.com[1] - A.com[1];
    rz = B.com[2] - A.com[2];
    const double r2 = rx * rx + ry * ry + rz * rz;
    const double rsum = A.radius + B.radius;
    if (rsum * rsum >= r2) return false;
    const double r = std::sqrt(r2);
    if (r - rsum < std::max(A.max_support, B.max_support)) return false;
    if (!(rsum < settings_.theta_cr * r)) return false;
    if (settings_.mac == MultipoleAcceptance::geometric || a_previous_.empty()) return true;
    return small_enough(estimated_error(A.mass, rsum / r, r2), B.a_min);
  }

  // Estimated force error of the expansion of mass M truncated at order P: the tail of a
  // series with ratio theta from order P on, G M theta^P / ((1 - theta) R^2).
  double estimated_error(double mass, double theta, double r2) const {
    double qp = 1.0;
    for (int k = 0; k < P; ++k) qp *= theta;
    return settings_.G * mass * qp / ((1.0 - theta) * r2);
  }

  // Before P2P with leaf A: its task node's particles at the current time.
  void make_current(const OctreeNode& A) const {
    if (src_.make_current) src_.make_current(A.task_node);
  }

  void add_to_results(std::int32_t i, const PairSum& sum) {
    out_.ax[i] += sum.ax;
    out_.ay[i] += sum.ay;
    out_.az[i] += sum.az;
    out_.potential[i] += sum.potential;
  }

  void pair_interaction(std::int32_t b, std::int32_t a, std::uint64_t& pairs) {
    const auto nodes = tree_->nodes();
    const OctreeNode& B = nodes[b];
    const OctreeNode& A = nodes[a];
    make_current(A);
    for (std::int32_t i = B.begin; i < B.end; ++i) {
      if (!is_active(i)) continue;
      PairSum sum;
      add_pairs(src_, static_cast<std::size_t>(i), A.begin, A.end, sum);
      add_to_results(i, sum);
      pairs += static_cast<std::uint64_t>(A.count());
    }
  }

  // The adaptive test: the estimated force error of one interaction against epsilon_fmm |a|
  // of the target (measured: the 99th percentile of the total stays within about 2x of
  // epsilon_fmm, docs/accuracy.md).
  bool small_enough(double error, double a_target) const {
    return error < settings_.epsilon_fmm * a_target;
  }

  // Which sources a walk from (t, root) takes. The long-range walk: all but the near task
  // nodes of t (`skip`, sorted); a near-field walk: only task node `only`. A node is skipped if
  // none of its sources count, opened (never accepted as a whole) if some do and some not,
  // taken otherwise. Both start from the root so that the target is split exactly as in one
  // walk over the whole tree (starting a pair walk at (t, u) accepted more M2L onto large
  // targets: the 99th percentile error doubled, measured).
  struct WalkSources {
    std::span<const std::int32_t> skip;
    std::int32_t only = -1;
  };
  enum class SourceRule { take, skip, open };
  SourceRule source_rule(const WalkSources& w, std::int32_t a) const {
    const OctreeNode& A = tree_->nodes()[a];
    if (w.only >= 0) {
      if (A.task_node >= 0) return A.task_node == w.only ? SourceRule::take : SourceRule::skip;
      return w.only >= A.first_child && w.only < A.descendants_end ? SourceRule::open
                                                                   : SourceRule::skip;
    }
    if (w.skip.empty()) return SourceRule::take;
    if (A.task_node >= 0)  // a task node or below one
      return A.task_node == a && std::binary_search(w.skip.begin(), w.skip.end(), a)
                 ? SourceRule::skip
                 : SourceRule::take;
    // A top node: its descendants are [first_child, descendants_end).
    const auto first = std::lower_bound(w.skip.begin(), w.skip.end(), A.first_child);
    return first != w.skip.end() && *first < A.descendants_end ? SourceRule::open
                                                               : SourceRule::take;
  }

  // M2P takes the particles a source node accepts this many at a time, M2L the sources a
  // target node accepts (lanes of multipole_expansion.hpp; a last, partial batch is padded:
  // M2P with copies of its last point, M2L with a source of zero moments).
  // (At order 6 the M2L lanes were 5 % slower in the FMM, though faster alone: one at a
  // time there.)
  static constexpr int m2p_lanes = 8;
  static constexpr int m2l_lanes = P <= 5 ? 8 : 1;

  // The sources waiting for M2L onto one target node.
  struct M2lBatch {
    int count = 0;
    std::array<const g::Coefficients<P>*, m2l_lanes> source{};
    g::Lanes<m2l_lanes> rx{}, ry{}, rz{};
  };

  // One walk from (t, root): which sources it takes, its counts, and its buffers (reused per
  // thread: a walk runs inside one task and does not nest). M2L batches are kept per node of
  // t's subtree (t, then [first_child, descendants_end)): a node's batches are runs of its own
  // sequence of accepted sources, whatever the walk does elsewhere, so its sums do not depend
  // on which other particles are active.
  struct Walk {
    const WalkSources& near;
    std::int32_t target = 0, first_child = 0;
    std::uint64_t pairs = 0, m2l = 0, m2p = 0;
    std::vector<M2lBatch>& batches;
    std::vector<std::int32_t>& waiting;  // nodes with a partial batch
    std::vector<std::int32_t>& scratch;  // particles_interaction's particle lists
    std::vector<PairSum>& sums;          // and their sums
    M2lBatch& batch_of(std::int32_t b) {
      return batches[b == target ? 0 : static_cast<std::size_t>(b - first_child + 1)];
    }
  };

  void queue_m2l(Walk& w, std::int32_t b, std::int32_t a, double rx, double ry, double rz) {
    ++w.m2l;
    if constexpr (m2l_lanes == 1) {
      g::add_multipole_to_local<P>(local_[b], multipole_[a], rx, ry, rz);
      return;
    }
    M2lBatch& q = w.batch_of(b);
    if (q.count == 0) w.waiting.push_back(b);
    q.source[q.count] = &multipole_[a];
    q.rx[q.count] = rx;
    q.ry[q.count] = ry;
    q.rz[q.count] = rz;
    if (++q.count == m2l_lanes) flush_m2l(b, q);
  }

  void flush_m2l(std::int32_t b, M2lBatch& q) {
    static const g::Coefficients<P> none{};
    for (int k = q.count; k < m2l_lanes; ++k) {
      q.source[k] = &none;
      q.rx[k] = q.rx[q.count - 1];
      q.ry[k] = q.ry[q.count - 1];
      q.rz[k] = q.rz[q.count - 1];
    }
    g::add_multipole_to_local<P, m2l_lanes>(local_[b], q.source, q.rx, q.ry, q.rz);
    q.count = 0;
  }

  // The active particles of a target leaf that failed the test with source node A, against
  // A: each gets M2P where the test holds for it with r_B = 0, P2P at leaves, and A's children
  // otherwise. The particles scratch[first, first + count) go through A's subtree together,
  // each meeting the nodes in the order of its own walk, so each particle's sum (sums[i -
  // leaf_begin]) is added up in the same order as if it walked alone; the particles a node
  // accepts get M2P m2p_lanes at a time (vector instructions: a particle at a time, M2P and its
  // Taylor coefficients took 62 % of the force time, docs/performance.md). The particles that
  // go on are appended to `scratch` and removed again on return.
  void particles_interaction(std::size_t first, std::size_t count, std::int32_t a,
                             std::int32_t leaf_begin, Walk& walk) {
    const SourceRule rule = source_rule(walk.near, a);
    std::vector<std::int32_t>& scratch = walk.scratch;
    std::vector<PairSum>& sums = walk.sums;
    if (rule == SourceRule::skip) return;
    const OctreeNode& A = tree_->nodes()[a];
    const NodeSummary& s = summary_[a];
    const GravitySources& p = src_;
    constexpr int W = m2p_lanes;
    g::Lanes<W> lx, ly, lz;
    std::array<std::int32_t, W> slot{};
    int lanes = 0;
    auto flush = [&] {
      for (int w = lanes; w < W; ++w) {  // padding, results unused
        lx[w] = lx[lanes - 1];
        ly[w] = ly[lanes - 1];
        lz[w] = lz[lanes - 1];
      }
      g::FieldAtPoints<W> f;
      g::evaluate_multipole<P, W>(multipole_[a], lx, ly, lz, f);
      for (int w = 0; w < lanes; ++w) {
        PairSum& sum = sums[slot[w]];
        sum.ax += f.ax[w];
        sum.ay += f.ay[w];
        sum.az += f.az[w];
        sum.potential += f.potential[w];
      }
      walk.m2p += static_cast<std::uint64_t>(lanes);
      lanes = 0;
    };
    const std::size_t rest_first = scratch.size();
    for (std::size_t k = 0; k < count; ++k) {
      const std::int32_t i = scratch[first + k];
      const double rx = p.x[i] - s.com[0], ry = p.y[i] - s.com[1], rz = p.z[i] - s.com[2];
      const double r2 = rx * rx + ry * ry + rz * rz;
      bool ok = rule == SourceRule::take && s.radius * s.radius < r2;
      if (ok) {
        const double r = std::sqrt(r2);
        ok = r - s.radius >= std::max(p.support[i], s.max_support) &&
             s.radius < settings_.theta_cr * r;
        if (ok && settings_.mac == MultipoleAcceptance::adaptive && !a_previous_.empty())
          ok = small_enough(estimated_error(s.mass, s.radius / r, r2), a_previous_[i]);
      }
      if (!ok) {
        scratch.push_back(i);
        continue;
      }
      lx[lanes] = rx;
      ly[lanes] = ry;
      lz[lanes] = rz;
      slot[lanes] = i - leaf_begin;
      if (++lanes == W) flush();
    }
    if (lanes) flush();
    const std::size_t rest = scratch.size() - rest_first;
    if (rest && A.leaf()) {
      make_current(A);
      for (std::size_t k = rest_first; k < rest_first + rest; ++k)
        add_pairs(p, static_cast<std::size_t>(scratch[k]), A.begin, A.end,
                  sums[scratch[k] - leaf_begin]);
      walk.pairs += static_cast<std::uint64_t>(A.count()) * rest;
    } else if (rest) {
      for (int c = 0; c < A.child_count; ++c)
        particles_interaction(rest_first, rest, A.first_child + c, leaf_begin, walk);
    }
    scratch.resize(rest_first);
  }

  void interact(std::int32_t b, std::int32_t a, Walk& walk) {
    if (summary_[b].active == 0) return;
    const SourceRule rule = source_rule(walk.near, a);
    if (rule == SourceRule::skip) return;
    const auto nodes = tree_->nodes();
    double rx, ry, rz;
    if (rule == SourceRule::take && accept(b, a, rx, ry, rz)) {
      queue_m2l(walk, b, a, rx, ry, rz);
      return;
    }
    const OctreeNode& B = nodes[b];
    const OctreeNode& A = nodes[a];
    if (B.leaf()) {
      // A leaf that fails against A continues particle by particle (M2P, with r_B = 0): M2L
      // onto a large leaf (the sparse halo's) misses its error estimate, measured, where
      // splitting A at node level would keep it.
      if (A.leaf()) {
        pair_interaction(b, a, walk.pairs);
        return;
      }
      std::vector<std::int32_t>& scratch = walk.scratch;
      scratch.clear();
      for (std::int32_t i = B.begin; i < B.end; ++i)
        if (is_active(i)) scratch.push_back(i);
      walk.sums.assign(static_cast<std::size_t>(B.count()), PairSum{});
      const std::size_t count = scratch.size();
      particles_interaction(0, count, a, B.begin, walk);
      for (std::size_t k = 0; k < count; ++k)
        add_to_results(scratch[k], walk.sums[scratch[k] - B.begin]);
      return;
    }
    if (!A.leaf() && summary_[a].radius >= summary_[b].radius) {
      for (int c = 0; c < A.child_count; ++c)
        interact(b, A.first_child + c, walk);
    } else {
      for (int c = 0; c < B.child_count; ++c)
        interact(B.first_child + c, a, walk);
    }
  }

  // The task nodes whose cubes touch or overlap t's (t included), in index order: a
  // gravity_self and gravity_pair tasks each. From the root, pruning nodes whose cube does not
  // touch t's (their task nodes do not either). The long-range walk must open every top node
  // holding a near task node, so a wider neighbourhood costs time: within one or two cube
  // widths of t the FMM on 1e5 particles took 1.06x and 2.2x the time of this choice
  // (measured 2026-12-13).
  std::vector<std::int32_t> near_task_nodes(std::int32_t t) const {
    const auto nodes = tree_->nodes();
    const OctreeNode& T = nodes[t];
    std::vector<std::int32_t> near, stack{0};
    while (!stack.empty()) {
      const std::int32_t a = stack.back();
      stack.pop_back();
      const OctreeNode& A = nodes[a];
      double gap = 0;
      for (int d = 0; d < 3; ++d)
        gap = std::max(gap, std::abs(A.centre[d] - T.centre[d]) - A.half_width - T.half_width);
      if (gap >= 0.01 * std::max(A.half_width, T.half_width)) continue;
      if (A.task_node == a) {
        near.push_back(a);
        continue;
      }
      for (int c = 0; c < A.child_count; ++c) stack.push_back(A.first_child + c);
    }
    std::sort(near.begin(), near.end());
    return near;
  }

  // Before the walks of task node t: its active particles' sums and its local expansions.
  void zero_sums(std::int32_t t) {
    const OctreeNode& node = tree_->nodes()[t];
    for (std::int32_t i = node.begin; i < node.end; ++i)
      if (is_active(i)) out_.ax[i] = out_.ay[i] = out_.az[i] = out_.potential[i] = 0.0;
    local_[t] = {};
    if (!node.leaf())
      for (std::int32_t j = node.first_child; j < node.descendants_end; ++j) local_[j] = {};
  }

  void direct_sums(std::int32_t t) {
    const OctreeNode& node = tree_->nodes()[t];
    if (src_.make_current)
      for (std::int32_t u : tree_->task_nodes()) src_.make_current(u);
    std::uint64_t pairs = 0;
    const std::int32_t n = tree_->nodes()[0].end;
    for (std::int32_t i = node.begin; i < node.end; ++i) {
      if (!is_active(i)) continue;
      PairSum sum;
      add_pairs(src_, static_cast<std::size_t>(i), 0, n, sum);
      out_.ax[i] = sum.ax;
      out_.ay[i] = sum.ay;
      out_.az[i] = sum.az;
      out_.potential[i] = sum.potential;
      pairs += static_cast<std::uint64_t>(n - 1);
    }
    pairs_ += pairs;
  }

  // One of t's interaction tasks: the walk from (t, root) over the sources `w` takes (the
  // long-range task, first in t's chain, zeroes t's sums before it).
  void walk(std::int32_t t, const WalkSources& sources) {
    thread_local std::vector<M2lBatch> batches;
    thread_local std::vector<std::int32_t> waiting, scratch;
    thread_local std::vector<PairSum> sums;
    const OctreeNode& T = tree_->nodes()[t];
    const std::size_t subtree =
        T.leaf() ? 1 : static_cast<std::size_t>(T.descendants_end - T.first_child + 1);
    if (batches.size() < subtree) batches.resize(subtree);  // every count is 0 between walks
    waiting.clear();
    Walk w{sources, t, T.first_child, 0, 0, 0, batches, waiting, scratch, sums};
    interact(t, 0, w);
    for (std::int32_t b : waiting) {  // the partial batches
      M2lBatch& q = w.batch_of(b);
      if (q.count) flush_m2l(b, q);
    }
    pairs_ += w.pairs;
    m2l_ += w.m2l;
    m2p_ += w.m2p;
  }

  void evaluate_leaf(std::int32_t leaf) {
    const OctreeNode& node = tree_->nodes()[leaf];
    const NodeSummary& s = summary_[leaf];
    const GravitySources& p = src_;
    const double G = settings_.G;
    for (std::int32_t i = node.begin; i < node.end; ++i) {
      if (!is_active(i)) continue;
      g::FieldAtPoint f{};
      if (!settings_.direct)
        f = g::evaluate_local<P>(local_[leaf], p.x[i] - s.com[0], p.y[i] - s.com[1],
                                 p.z[i] - s.com[2]);
      out_.ax[i] = G * (out_.ax[i] + f.ax);
      out_.ay[i] = G * (out_.ay[i] + f.ay);
      out_.az[i] = G * (out_.az[i] + f.az);
      out_.potential[i] = G * (out_.potential[i] + f.potential);
    }
  }

  void downward(std::int32_t t) {
    const auto nodes = tree_->nodes();
    const OctreeNode& node = nodes[t];
    if (settings_.direct || node.leaf()) {
      if (settings_.direct) {
        const double G = settings_.G;
        for (std::int32_t i = node.begin; i < node.end; ++i) {
          if (!is_active(i)) continue;
          out_.ax[i] *= G;
          out_.ay[i] *= G;
          out_.az[i] *= G;
          out_.potential[i] *= G;
        }
      } else {
        evaluate_leaf(t);
      }
      return;
    }
    // Parents come before their children in index order.
    for (std::int32_t j = node.first_child; j < node.descendants_end; ++j) {
      if (summary_[j].active == 0) continue;
      const std::int32_t parent = nodes[j].parent;
      const NodeSummary& c = summary_[j];
      const NodeSummary& p = summary_[parent];
      g::add_shifted_local<P>(local_[j], local_[parent], c.com[0] - p.com[0],
                              c.com[1] - p.com[1], c.com[2] - p.com[2]);
      if (nodes[j].leaf()) evaluate_leaf(j);
    }
  }

  GravityForceSettings settings_;
  const Octree* tree_ = nullptr;
  GravitySources src_;
  std::span<const std::uint8_t> active_;
  std::span<const double> a_previous_;
  GravityResults out_;
  AfterTaskNode after_;
  std::vector<NodeSummary> summary_;
  std::vector<g::Coefficients<P>> multipole_, local_;
  std::atomic<std::uint64_t> pairs_{0}, m2l_{0}, m2p_{0}, in_multipoles_{0};
  // For drifting: the velocities of this computation (recorded in the summaries), the time
  // since the last one, and which task nodes had active particles in it.
  std::array<std::span<const double>, 3> velocities_{};
  bool velocities_recorded_ = false;
  double drift_dt_ = 0.0;
  std::vector<std::uint8_t> was_active_;
};


template <int P>
std::unique_ptr<GravityForces> make_fmm_forces(const GravityForceSettings& s) {
  return std::make_unique<FmmForces<P>>(s);
}

}  // namespace kestrel::gravity_detail
