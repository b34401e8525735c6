// Self-gravity: the multipole algebra (Taylor coefficients, shifts, convergence with order),
// the softened pair field, the external potentials' fields, whole-tree FMM forces against
// direct summation, independence of the thread count and of the active set, and energy
// conservation of the time integration.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "physics/gravity/external_potentials.hpp"
#include "physics/gravity/multipole_expansion.hpp"
#include "physics/gravity/softened_gravity.hpp"
#include "physics/conserved_quantities.hpp"
#include "tasks/gravity_forces.hpp"
#include "tasks/gravity_solver.hpp"

using namespace kestrel;
namespace g = kestrel::gravity;

namespace {

struct PointSet {
  std::vector<double> x, y, z, m, h;
  std::size_t size() const { return x.size(); }
  void add(double px, double py, double pz, double pm, double ph = 0.0) {
    x.push_back(px);
    y.push_back(py);
    z.push_back(pz);
    m.push_back(pm);
    h.push_back(ph);
  }
};

// Uniform points in a ball of radius r about c, with masses in [0.5, 1.5).
PointSet ball(std::size_t n, double r, std::array<double, 3> c, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), mass(0.5, 1.5);
  PointSet p;
  while (p.size() < n) {
    const double a = u(rng), b = u(rng), d = u(rng);
    if (a * a + b * b + d * d > 1.0) continue;
    p.add(c[0] + r * a, c[1] + r * b, c[2] + r * d, mass(rng));
  }
  return p;
}

// A Plummer sphere (a = 1, total mass 1) by inverting M(<r): a clustered set with a dense
// core, positions only; truncated at 20 a.
PointSet plummer(std::size_t n, unsigned seed, double support = 0.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0), u11(-1.0, 1.0);
  PointSet p;
  while (p.size() < n) {
    const double X = u01(rng);
    if (X <= 0.0) continue;
    const double r = 1.0 / std::sqrt(std::pow(X, -2.0 / 3.0) - 1.0);
    if (r > 20.0) continue;
    const double c = u11(rng), phi = 2.0 * std::numbers::pi * u01(rng);
    const double s = std::sqrt(1.0 - c * c);
    p.add(r * s * std::cos(phi), r * s * std::sin(phi), r * c, 1.0 / static_cast<double>(n),
          support);
  }
  return p;
}

struct Field {
  std::vector<double> ax, ay, az, pot;
  explicit Field(std::size_t n) : ax(n), ay(n), az(n), pot(n) {}
};

// Direct softened sums (G = 1), the reference.
Field direct(const PointSet& p) {
  Field f(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (i == j) continue;
      const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j], dz = p.z[i] - p.z[j];
      const auto s = g::softened_pair_field(dx * dx + dy * dy + dz * dz, std::max(p.h[i], p.h[j]));
      f.pot[i] += p.m[j] * s.potential_per_Gm;
      f.ax[i] -= p.m[j] * s.force_factor * dx;
      f.ay[i] -= p.m[j] * s.force_factor * dy;
      f.az[i] -= p.m[j] * s.force_factor * dz;
    }
  return f;
}

// Sorts p into an octree and computes the FMM (or direct) field in tree order; p is permuted.
Field tree_field(PointSet& p, const GravityForceSettings& s, Octree& tree,
                 std::span<const std::uint8_t> active = {},
                 std::span<const double> a_previous = {}, OctreeParameters tp = {16, 200}) {
  std::vector<std::size_t> order;
  tree = Octree::build(p.x, p.y, p.z, tp, order);
  for (auto* a : {&p.x, &p.y, &p.z, &p.m, &p.h}) {
    auto c = *a;
    for (std::size_t i = 0; i < order.size(); ++i) (*a)[i] = c[order[i]];
  }
  Field f(p.size());
  auto forces = make_gravity_forces(s);
  forces->compute(tree, GravitySources{p.x, p.y, p.z, p.m, p.h}, active, a_previous,
                  GravityResults{f.ax, f.ay, f.az, f.pot});
  return f;
}

// Relative force errors |a - a_ref| / |a_ref|, sorted.
std::vector<double> relative_errors(const Field& f, const Field& ref) {
  std::vector<double> e(f.ax.size());
  for (std::size_t i = 0; i < e.size(); ++i) {
    const double dx = f.ax[i] - ref.ax[i], dy = f.ay[i] - ref.ay[i], dz = f.az[i] - ref.az[i];
    const double a = std::sqrt(ref.ax[i] * ref.ax[i] + ref.ay[i] * ref.ay[i] +
                               ref.az[i] * ref.az[i]);
    e[i] = std::sqrt(dx * dx + dy * dy + dz * dz) / a;
  }
  std::sort(e.begin(), e.end());
  return e;
}
double percentile(const std::vector<double>& sorted, double q) {
  return sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))];
}

}  // namespace

TEST(MultipoleAlgebra, IndexTableIsConsistent) {
  using MI = g::MultiIndices<6>;
  EXPECT_EQ(MI::count, 84);
  for (int i = 0; i < MI::count; ++i) {
    const auto& n = MI::list[i];
    EXPECT_EQ(MI::at(n[0], n[1], n[2]), i);
    if (i > 0) {
      EXPECT_GE(MI::order_of(i), MI::order_of(i - 1));
    }
  }
}

TEST(MultipoleAlgebra, TaylorCoefficientsOfInverseDistance) {
  const double x = 0.7, y = -0.4, z = 1.3;
  const double r = std::sqrt(x * x + y * y + z * z);
  const auto a = g::inverse_distance_taylor<4>(x, y, z);
  using MI = g::MultiIndices<4>;
  const double r3 = r * r * r, r5 = r3 * r * r, r7 = r5 * r * r;
  EXPECT_NEAR(a[0], 1.0 / r, 1e-15);
  EXPECT_NEAR(a[MI::at(1, 0, 0)], -x / r3, 1e-15);
  EXPECT_NEAR(a[MI::at(0, 0, 1)], -z / r3, 1e-15);
  EXPECT_NEAR(a[MI::at(2, 0, 0)], 0.5 * (3 * x * x / r5 - 1 / r3), 1e-15);
  EXPECT_NEAR(a[MI::at(1, 1, 0)], 3 * x * y / r5, 1e-15);
  // d^3/dx dy dz (1/r) = -15 x y z / r^7 (n! = 1)
  EXPECT_NEAR(a[MI::at(1, 1, 1)], -15 * x * y * z / r7, 1e-15);
  // Every coefficient against a central finite difference of the one below it in x.
  const double d = 1e-5;
  const auto ap = g::inverse_distance_taylor<4>(x + d, y, z);
  const auto am = g::inverse_distance_taylor<4>(x - d, y, z);
  for (int i = 0; i < MI::count; ++i) {
    const auto& n = MI::list[i];
    if (MI::order_of(i) == 4) continue;
    // d/dx a_n = (n_x + 1) a_{n + e_x}
    const double fd = (ap[i] - am[i]) / (2 * d);
    const double exact = (n[0] + 1) * a[MI::at(n[0] + 1, n[1], n[2])];
    EXPECT_NEAR(fd, exact, 1e-7 * std::max(1.0, std::abs(exact))) << i;
  }
}

TEST(MultipoleAlgebra, ShiftsAreExact) {
  // M2M: moments of a set about z_p equal the shifted moments about z_c.
  PointSet p = ball(50, 0.3, {0.1, -0.2, 0.05}, 3);
  const double zc[3] = {0.1, -0.2, 0.05}, zp[3] = {-0.3, 0.4, 0.2};
  g::Coefficients<5> Mc{}, Mp{}, shifted{};
  for (std::size_t i = 0; i < p.size(); ++i) {
    g::add_particle_to_multipole<5>(Mc, p.m[i], p.x[i] - zc[0], p.y[i] - zc[1], p.z[i] - zc[2]);
    g::add_particle_to_multipole<5>(Mp, p.m[i], p.x[i] - zp[0], p.y[i] - zp[1], p.z[i] - zp[2]);
  }
  g::add_shifted_multipole<5>(shifted, Mc, zc[0] - zp[0], zc[1] - zp[1], zc[2] - zp[2]);
  for (std::size_t k = 0; k < Mp.size(); ++k)
    EXPECT_NEAR(shifted[k], Mp[k], 1e-12 * (1 + std::abs(Mp[k]))) << k;
  // L2L: a shifted local expansion evaluates to the same polynomial.
  g::Coefficients<5> L{}, Lc{};
  for (std::size_t k = 0; k < L.size(); ++k) L[k] = std::sin(1.0 + static_cast<double>(k));
  const double s[3] = {0.2, -0.1, 0.15};
  g::add_shifted_local<5>(Lc, L, s[0], s[1], s[2]);
  const double y[3] = {0.05, 0.07, -0.03};
  const auto f1 = g::evaluate_local<5>(L, s[0] + y[0], s[1] + y[1], s[2] + y[2]);
  const auto f2 = g::evaluate_local<5>(Lc, y[0], y[1], y[2]);
  EXPECT_NEAR(f1.potential, f2.potential, 1e-13);
  EXPECT_NEAR(f1.ax, f2.ax, 1e-13);
  EXPECT_NEAR(f1.ay, f2.ay, 1e-13);
  EXPECT_NEAR(f1.az, f2.az, 1e-13);
}

namespace {
// The force error of one M2L (+ L2P) between two balls of radius 0.5 at distance D, order P.
template <int P>
double m2l_error(double D) {
  PointSet src = ball(200, 0.5, {0, 0, 0}, 11);
  PointSet tgt = ball(50, 0.5, {D, 0.3 * D, -0.2 * D}, 12);
  auto com = [](const PointSet& p) {
    std::array<double, 3> c{0, 0, 0};
    double m = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      c[0] += p.m[i] * p.x[i];
      c[1] += p.m[i] * p.y[i];
      c[2] += p.m[i] * p.z[i];
      m += p.m[i];
    }
    return std::array<double, 3>{c[0] / m, c[1] / m, c[2] / m};
  };
  const auto zA = com(src), zB = com(tgt);
  g::Coefficients<P> M{}, L{};
  for (std::size_t j = 0; j < src.size(); ++j)
    g::add_particle_to_multipole<P>(M, src.m[j], src.x[j] - zA[0], src.y[j] - zA[1],
                                    src.z[j] - zA[2]);
  g::add_multipole_to_local<P>(L, M, zB[0] - zA[0], zB[1] - zA[1], zB[2] - zA[2]);
  double worst = 0;
  for (std::size_t i = 0; i < tgt.size(); ++i) {
    double ax = 0, ay = 0, az = 0;
    for (std::size_t j = 0; j < src.size(); ++j) {
      const double dx = tgt.x[i] - src.x[j], dy = tgt.y[i] - src.y[j], dz = tgt.z[i] - src.z[j];
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double f = src.m[j] / (r2 * std::sqrt(r2));
      ax -= f * dx;
      ay -= f * dy;
      az -= f * dz;
    }
    const auto e = g::evaluate_local<P>(L, tgt.x[i] - zB[0], tgt.y[i] - zB[1], tgt.z[i] - zB[2]);
    const double ex = e.ax - ax, ey = e.ay - ay, ez = e.az - az;
    worst = std::max(worst, std::sqrt((ex * ex + ey * ey + ez * ez) / (ax * ax + ay * ay + az * az)));
  }
  return worst;
}
}  // namespace

// M2P at 8 points at once (the lanes the FMM uses on a leaf's particles) against one point at
// a time, and a lane's result independent of the other lanes' points, bit for bit: the FMM
// pads a batch with copies and batches depend on which particles are active, so the
// results for any active subset and thread count stay the same
// (ActiveSubsetAndThreadCountDoNotChangeResults).
template <int P>
void check_multipole_lanes() {
  std::mt19937_64 rng(P);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  g::Coefficients<P> M{};
  for (auto& m : M) m = u(rng);
  constexpr int W = 8;
  g::Lanes<W> x, y, z, x2, y2, z2;
  for (int w = 0; w < W; ++w) {
    x[w] = 3 + u(rng), y[w] = u(rng), z[w] = 2 * u(rng);
    x2[w] = -2 + u(rng), y2[w] = 4 + u(rng), z2[w] = u(rng);
  }
  g::FieldAtPoints<W> f, f2;
  g::evaluate_multipole<P, W>(M, x, y, z, f);
  x2[3] = x[3], y2[3] = y[3], z2[3] = z[3];
  g::evaluate_multipole<P, W>(M, x2, y2, z2, f2);
  EXPECT_EQ(f.ax[3], f2.ax[3]) << "order " << P;
  EXPECT_EQ(f.ay[3], f2.ay[3]) << "order " << P;
  EXPECT_EQ(f.az[3], f2.az[3]) << "order " << P;
  EXPECT_EQ(f.potential[3], f2.potential[3]) << "order " << P;
  for (int w = 0; w < W; ++w) {
    const g::FieldAtPoint one = g::evaluate_multipole<P>(M, x[w], y[w], z[w]);
    const double a = std::hypot(one.ax, one.ay, one.az);
    EXPECT_NEAR(f.ax[w], one.ax, 1e-14 * a) << "order " << P << " lane " << w;
    EXPECT_NEAR(f.ay[w], one.ay, 1e-14 * a) << "order " << P << " lane " << w;
    EXPECT_NEAR(f.az[w], one.az, 1e-14 * a) << "order " << P << " lane " << w;
    EXPECT_NEAR(f.potential[w], one.potential, 1e-14 * std::abs(one.potential));
  }
}

TEST(MultipoleAlgebra, MultipoleAtManyPointsAsAtOne) {
  check_multipole_lanes<1>();
  check_multipole_lanes<2>();
  check_multipole_lanes<4>();
  check_multipole_lanes<6>();
}

TEST(MultipoleAlgebra, ForceErrorFallsWithOrder) {
  // theta = (r_A + r_B) / |R0| is about 0.31 here. Measured worst relative errors
  // (2026-12-13): order 1: 2.9e-1, 2: 5.9e-2, 3: 1.1e-2, 4: 1.8e-3, 5: 4.2e-4, 6: 9.1e-5, i.e.
  // about 0.2 theta^P.
  const double D = 3.0;
  const double e[6] = {m2l_error<1>(D), m2l_error<2>(D), m2l_error<3>(D),
                       m2l_error<4>(D), m2l_error<5>(D), m2l_error<6>(D)};
  for (int p = 1; p < 6; ++p) EXPECT_LT(e[p], 0.5 * e[p - 1]) << "order " << p + 1;
  EXPECT_LT(e[3], 2.5e-3);
  EXPECT_LT(e[5], 1.5e-4);
}

TEST(SoftenedGravity, KernelIsContinuousConsistentAndNewtonianOutside) {
  const double H = 1.0;
  auto phi = [&](double r) { return g::softened_pair_field(r * r, H).potential_per_Gm; };
  auto force = [&](double r) { return g::softened_pair_field(r * r, H).force_factor * r; };
  // Plummer-equivalent: phi(0) = -1/eps with H = 2.8 eps.
  EXPECT_NEAR(g::softened_pair_field(0.0, 2.8).potential_per_Gm, -1.0, 1e-14);
  for (double u : {0.5, 1.0}) {
    EXPECT_NEAR(phi(u - 1e-12), phi(u + 1e-12), 1e-10);
    EXPECT_NEAR(force(u - 1e-12), force(u + 1e-12), 1e-10);
  }
  // |a| = dphi/dr everywhere.
  for (double r = 0.05; r < 1.5; r += 0.05) {
    const double d = 1e-6;
    EXPECT_NEAR((phi(r + d) - phi(r - d)) / (2 * d), force(r), 1e-7) << r;
  }
  EXPECT_DOUBLE_EQ(phi(1.2), -1.0 / 1.2);
  EXPECT_DOUBLE_EQ(force(1.2), 1.0 / (1.2 * 1.2));
  // Unsoftened (H = 0): Newtonian.
  EXPECT_DOUBLE_EQ(g::softened_pair_field(0.25, 0.0).potential_per_Gm, -2.0);
}

TEST(ExternalPotentials, AccelerationIsMinusGradientOfPotential) {
  const std::vector<g::ExternalPotential> potentials = {
      {g::PointMassPotential{2.0}, {0.1, 0.2, 0.3}},
      {g::IsothermalPotential{1.5, 0.01}, {0.1, 0.2, 0.3}},
      {g::HernquistPotential{2.0, 0.7, 0.0004}, {0.1, 0.2, 0.3}},
      {g::NFWPotential::from(1.0, 3.0, 8.0, 1e-3, 0.02), {0.1, 0.2, 0.3}}};
  for (std::size_t k = 0; k < potentials.size(); ++k) {
    const auto& p = potentials[k];
    const double x = 0.9, y = -0.5, z = 1.4, d = 1e-6;
    const auto f = p.at(x, y, z);
    EXPECT_NEAR(-(p.at(x + d, y, z).potential - p.at(x - d, y, z).potential) / (2 * d), f.ax, 1e-7) << k;
    EXPECT_NEAR(-(p.at(x, y + d, z).potential - p.at(x, y - d, z).potential) / (2 * d), f.ay, 1e-7) << k;
    EXPECT_NEAR(-(p.at(x, y, z + d).potential - p.at(x, y, z - d).potential) / (2 * d), f.az, 1e-7) << k;
    EXPECT_GT(p.time_step(x, y, z), 0.0);
  }
  // NFW: the enclosed mass at R_200 is M_200, so the circular speed there is sqrt(G M_200 / R_200).
  const double M200 = 3.0, c = 8.0, rho_c = 1e-3;
  const auto nfw = g::NFWPotential::from(1.0, M200, c, rho_c, 0.0);
  const double R200 = std::cbrt(3.0 * M200 / (4.0 * std::numbers::pi * 200.0 * rho_c));
  const auto f = nfw.at(R200, 0, 0);
  EXPECT_NEAR(-f.ax * R200 * R200, M200, 1e-12 * M200);
}

TEST(GravityTree, DirectSummationConservesMomentum) {
  PointSet p = plummer(2000, 5, 0.02);
  GravityForceSettings s;
  s.direct = true;
  Octree tree;
  const Field f = tree_field(p, s, tree);
  const Field ref = direct(p);
  double px = 0, py = 0, pz = 0, scale = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    px += p.m[i] * f.ax[i];
    py += p.m[i] * f.ay[i];
    pz += p.m[i] * f.az[i];
    scale += p.m[i] * std::abs(f.ax[i]);
    EXPECT_NEAR(f.ax[i], ref.ax[i], 1e-12 * (1 + std::abs(ref.ax[i])));
    EXPECT_NEAR(f.pot[i], ref.pot[i], 1e-12 * std::abs(ref.pot[i]));
  }
  EXPECT_LT(std::abs(px) + std::abs(py) + std::abs(pz), 1e-13 * scale);
}

TEST(GravityTree, FmmForcesAgainstDirectSummation) {
  // 99th percentiles of |a - a_direct| / |a_direct| measured (2026-12-13) on a 5000-particle
  // Plummer sphere (set 0) and a uniform ball (set 1), leaves of 16; the bounds are those x 1.5:
  //                       order 2    order 4    order 6
  //  geometric 0.5, set 0  2.62e-2    3.58e-3    8.09e-4
  //  geometric 0.5, set 1  2.89e-2    4.93e-3    1.15e-3
  //  adaptive 1e-3, set 0  4.96e-3    1.27e-3    7.18e-4
  //  adaptive 1e-3, set 1  6.23e-3    1.65e-3    9.93e-4
  // (With leaves of 32 and 1e5 particles the adaptive default, order 4, reaches 8.8e-4 and
  // 9.4e-4: docs/accuracy.md, "Gravity".)
  const double bound[2][2][3] = {{{2.62e-2, 3.58e-3, 8.09e-4}, {4.96e-3, 1.27e-3, 7.18e-4}},
                                 {{2.89e-2, 4.93e-3, 1.15e-3}, {6.23e-3, 1.65e-3, 9.93e-4}}};
  for (int set = 0; set < 2; ++set) {
    PointSet p = set == 0 ? plummer(5000, 9, 0.01) : ball(5000, 1.0, {0, 0, 0}, 9);
    GravityForceSettings s;
    s.direct = true;
    Octree tree;
    const Field exact = tree_field(p, s, tree);  // p is now in tree order
    std::vector<double> norm(p.size());
    for (std::size_t i = 0; i < p.size(); ++i)
      norm[i] = std::sqrt(exact.ax[i] * exact.ax[i] + exact.ay[i] * exact.ay[i] +
                          exact.az[i] * exact.az[i]);
    int k = 0;
    for (int order : {2, 4, 6}) {
      for (int adaptive = 0; adaptive < 2; ++adaptive) {
        GravityForceSettings f;
        f.order = order;
        f.mac = adaptive ? MultipoleAcceptance::adaptive : MultipoleAcceptance::geometric;
        f.theta_cr = adaptive ? 0.7 : 0.5;
        f.epsilon_fmm = 1e-3;
        PointSet q = p;  // in tree order already: the rebuild keeps the order
        Octree t2;
        const Field r = tree_field(q, f, t2, {}, adaptive ? std::span<const double>(norm)
                                                         : std::span<const double>());
        const auto e = relative_errors(r, exact);
        EXPECT_LT(percentile(e, 0.99), 1.5 * bound[set][adaptive][k])
            << "set " << set << (adaptive ? " adaptive" : " geometric") << " order " << order;
        // The expansion converges: errors fall with the order.
        EXPECT_LT(percentile(e, 0.5), 0.3 * std::pow(10.0, -order / 2.0)) << order;
      }
      ++k;
    }
  }
}

TEST(GravityTree, EverySourceCountsOnce) {
  // With theta_cr = 0.05 and order 6 the walks (long-range, self and pair tasks of 15 task
  // nodes) leave almost everything to P2P and the rest to expansions of error ~1e-8: any source
  // missed or counted twice would show as an error of order 1e-3. Measured (2026-12-13): P99
  // 4.0e-11, largest 2.1e-10.
  PointSet p = plummer(3000, 9, 0.01);
  GravityForceSettings s;
  s.direct = true;
  Octree tree;
  const Field exact = tree_field(p, s, tree);
  GravityForceSettings f;
  f.order = 6;
  f.mac = MultipoleAcceptance::geometric;
  f.theta_cr = 0.05;
  PointSet q = p;
  Octree t2;
  const auto e = relative_errors(tree_field(q, f, t2), exact);
  EXPECT_GT(t2.task_nodes().size(), 8u);
  EXPECT_LT(percentile(e, 0.99), 1e-10);
  EXPECT_LT(e.back(), 1e-9);
}

TEST(GravityTree, ActiveSubsetAndThreadCountDoNotChangeResults) {
  PointSet p = plummer(4000, 21, 0.01);
  GravityForceSettings s;
  s.mac = MultipoleAcceptance::geometric;
  s.theta_cr = 0.6;
  Octree tree;
  Field all(0);
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    all = tree_field(p, s, tree);
  }
  std::vector<std::uint8_t> active(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); i += 7) active[i] = 1;
  PointSet q = p;
  Octree t2;
  Field some(0);
  {
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    some = tree_field(q, s, t2, active);
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!active[i]) continue;
    EXPECT_EQ(all.ax[i], some.ax[i]) << i;
    EXPECT_EQ(all.pot[i], some.pot[i]) << i;
  }
  PointSet r = p;
  Octree t3;
  Field again(0);
  {
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    again = tree_field(r, s, t3);
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(all.ax[i], again.ax[i]);
    EXPECT_EQ(all.ay[i], again.ay[i]);
    EXPECT_EQ(all.az[i], again.az[i]);
    EXPECT_EQ(all.pot[i], again.pot[i]);
  }
}

TEST(GravityTree, QuietTaskNodesDriftTheirMultipoles) {
  // Particles on straight lines: after a computation with every particle active, two steps of
  // dt = 0.01 with a tenth of them active (the first task nodes in tree order). In the second,
  // the task nodes active neither then nor now drift their centres and radii instead of
  // recomputing their moments; the forces stay as accurate as a fresh computation's.
  PointSet p = plummer(4000, 31, 0.01);
  const std::size_t n = p.size();
  std::vector<std::size_t> order;
  const Octree tree = Octree::build(p.x, p.y, p.z, {16, 200}, order);
  for (auto* a : {&p.x, &p.y, &p.z, &p.m, &p.h}) {
    auto c = *a;
    for (std::size_t i = 0; i < n; ++i) (*a)[i] = c[order[i]];
  }
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<double> vx(n), vy(n), vz(n);
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] = u(rng);
    vy[i] = u(rng);
    vz[i] = u(rng);
  }
  GravityForceSettings s;
  s.mac = MultipoleAcceptance::geometric;
  s.theta_cr = 0.5;
  auto forces = make_gravity_forces(s);
  Field f(n);
  const GravitySources src{p.x, p.y, p.z, p.m, p.h};
  const GravityResults out{f.ax, f.ay, f.az, f.pot};
  SourceDrift drift{vx, vy, vz, 0.0, false};
  EXPECT_EQ(forces->compute(tree, src, {}, {}, out, {}, &drift).particles_in_multipoles, n);
  std::vector<std::uint8_t> active(n, 0);
  for (std::size_t i = 0; i < n / 10; ++i) active[i] = 1;
  const double dt = 0.01;
  for (int step = 1; step <= 2; ++step) {
    for (std::size_t i = 0; i < n; ++i) {
      p.x[i] += vx[i] * dt;
      p.y[i] += vy[i] * dt;
      p.z[i] += vz[i] * dt;
    }
    drift = SourceDrift{vx, vy, vz, dt, true};
    const GravityWorkCounts c = forces->compute(tree, src, active, {}, out, {}, &drift);
    if (step == 1) {  // every task node was active in the last computation
      EXPECT_EQ(c.particles_in_multipoles, n);
    } else {
      EXPECT_GT(c.particles_in_multipoles, 0u);
      EXPECT_LT(c.particles_in_multipoles, n / 4);
    }
  }
  // Against direct summation at the drifted positions, and a fresh FMM there.
  const Field exact = direct(p);
  Field fresh(n);
  make_gravity_forces(s)->compute(tree, src, active, {},
                                  GravityResults{fresh.ax, fresh.ay, fresh.az, fresh.pot});
  auto active_errors = [&](const Field& a) {
    Field x(0), r(0);
    for (std::size_t i = 0; i < n; ++i) {
      if (!active[i]) continue;
      for (auto [to, from] : {std::pair{&x.ax, &a.ax}, {&x.ay, &a.ay}, {&x.az, &a.az},
                              {&r.ax, &exact.ax}, {&r.ay, &exact.ay}, {&r.az, &exact.az}})
        to->push_back((*from)[i]);
    }
    return relative_errors(x, r);
  };
  // Measured (2026-12-13): drifted P50 1.80e-4, P99 1.28e-3; fresh P50 1.73e-4, P99 9.96e-4.
  // Bounds: 1.5 x the drifted ones, and within 1.5x of the fresh computation's.
  const auto e_drifted = active_errors(f), e_fresh = active_errors(fresh);
  EXPECT_LT(percentile(e_drifted, 0.99), 1.9e-3);
  EXPECT_LT(percentile(e_drifted, 0.5), 2.7e-4);
  EXPECT_LT(percentile(e_drifted, 0.99), 1.5 * percentile(e_fresh, 0.99));
  EXPECT_LT(percentile(e_drifted, 0.5), 1.5 * percentile(e_fresh, 0.5));
  // A quiet task node flagged as moved (its velocities changed otherwise: SPH gas woken by
  // the limiter) recomputes its moments; the others stay drifted.
  const std::uint64_t in_active_nodes =
      forces->compute(tree, src, active, {}, out, {}, &drift).particles_in_multipoles;
  std::vector<std::uint8_t> moved(tree.task_nodes().size(), 0);
  moved.back() = 1;
  drift.moved_task_nodes = moved;
  const OctreeNode& last = tree.nodes()[tree.task_nodes().back()];
  EXPECT_EQ(forces->compute(tree, src, active, {}, out, {}, &drift).particles_in_multipoles,
            in_active_nodes + static_cast<std::uint64_t>(last.count()));
}


namespace {

// A Plummer sphere in equilibrium (G = M = a = 1; Aarseth, Henon & Wielen 1974), as dark
// matter, truncated at 10 a.
ParticleStore plummer_store(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0), u11(-1.0, 1.0);
  ParticleStore s;
  auto& p = s.dark_matter;
  auto direction = [&](double r, double& x, double& y, double& z) {
    const double c = u11(rng), phi = 2 * std::numbers::pi * u01(rng), sn = std::sqrt(1 - c * c);
    x = r * sn * std::cos(phi);
    y = r * sn * std::sin(phi);
    z = r * c;
  };
  while (p.size() < n) {
    const double X = u01(rng);
    if (X <= 0) continue;
    const double r = 1.0 / std::sqrt(std::pow(X, -2.0 / 3.0) - 1.0);
    if (r > 10.0) continue;
    double q = 0;
    for (;;) {  // q = v / v_escape from g(q) = q^2 (1 - q^2)^3.5 by rejection
      const double a = u01(rng), b = 0.1 * u01(rng);
      if (b < a * a * std::pow(1 - a * a, 3.5)) {
        q = a;
        break;
      }
    }
    const double v = q * std::sqrt(2.0) * std::pow(1 + r * r, -0.25);
    double x, y, z, vx, vy, vz;
    direction(r, x, y, z);
    direction(v, vx, vy, vz);
    p.x.push_back(x);
    p.y.push_back(y);
    p.z.push_back(z);
    p.vx.push_back(vx);
    p.vy.push_back(vy);
    p.vz.push_back(vz);
    p.mass.push_back(1.0 / static_cast<double>(n));
    p.id.push_back(p.id.size() + 1);
  }
  return s;
}

GravitySolverSettings plummer_settings(double t_end) {
  GravitySolverSettings s;
  s.forces.G = 1.0;
  s.softening_dark_matter = 0.02;
  s.eta = 0.025;
  s.tree = {16, 200};
  s.time.timeline = Timeline(0.0, t_end);
  s.time.dt_min = 1e-9;
  s.time.dt_max = 0.05;
  return s;
}

struct RunResult {
  ParticleStore state;
  double energy_begin = 0, energy_end = 0;
  std::uint64_t updates = 0, steps = 0;
};

RunResult run_gravity(const ParticleStore& ics, const GravitySolverSettings& s) {
  auto solver = make_gravity_solver(ics, s);
  RunResult r;
  r.state = ics;
  auto energy = [&](double t) {
    GravityOutputFields f;
    solver->predict(t, r.state, &f);
    return conserved_quantities(r.state).kinetic_energy + f.potential_energy;
  };
  solver->initialise();
  r.energy_begin = energy(s.time.timeline.time_begin());
  for (;;) {
    const IntegerTime end = solver->next_end();
    solver->step(static_cast<std::int64_t>(++r.steps));
    r.updates += solver->last_step().active;
    if (end >= max_integer_time) break;
  }
  r.energy_end = energy(s.time.timeline.time_end());
  return r;
}

}  // namespace

TEST(GravitySolver, PlummerSphereConservesEnergyWithIndividualSteps) {
  // 2000 particles, eps = 0.02, eta = 0.025, dt_max 0.05, to t = 4 (about 3 crossing times of
  // the half-mass radius). Measured (2026-12-13): relative energy change -1.05e-4 in 165 steps
  // with 77.6 % of N x steps updated; the bound is 2e-4.
  const ParticleStore ics = plummer_store(2000, 3);
  const auto s = plummer_settings(4.0);
  const RunResult r = run_gravity(ics, s);
  const double change = (r.energy_end - r.energy_begin) / std::abs(r.energy_begin);
  std::printf("Plummer: E %.9f -> %.9f (%.2e), %llu steps, %llu updates (%.1f %% of N x steps)\n",
              r.energy_begin, r.energy_end, change, static_cast<unsigned long long>(r.steps),
              static_cast<unsigned long long>(r.updates),
              100.0 * static_cast<double>(r.updates) / (2000.0 * static_cast<double>(r.steps)));
  EXPECT_NEAR(r.energy_begin, -3.0 * std::numbers::pi / 64.0, 0.02);  // W/2 for a Plummer sphere
  EXPECT_LT(std::abs(change), 2e-4);
  EXPECT_LT(static_cast<double>(r.updates), 0.8 * 2000.0 * static_cast<double>(r.steps));
}

TEST(GravitySolver, ThreadCountDoesNotChangeTheRun) {
  const ParticleStore ics = plummer_store(1500, 4);
  const auto s = plummer_settings(0.5);
  RunResult one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = run_gravity(ics, s);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = run_gravity(ics, s);
  }
  const auto& a = one.state.dark_matter;
  const auto& b = two.state.dark_matter;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.x[i], b.x[i]) << i;
    ASSERT_EQ(a.vz[i], b.vz[i]) << i;
  }
  EXPECT_EQ(one.energy_end, two.energy_end);
}

TEST(GravitySolver, KeplerOrbitInAPointMassPotential) {
  // A test particle on an orbit of eccentricity 0.5 and semi-major axis 1 about G M = 1: period
  // 2 pi. Over 5 periods with timestep_mult 0.01 the energy and angular momentum are
  // conserved and the particle returns to its pericentre. Measured (2026-12-13): dE/E -1.4e-6,
  // dL/L -7e-15, back at (0.50000, -0.00242) after 4744 steps.
  ParticleStore ics;
  auto& p = ics.dark_matter;
  const double e = 0.5, a = 1.0, rp = a * (1 - e), vp = std::sqrt((1 + e) / (a * (1 - e)));
  p.x = {rp}; p.y = {0}; p.z = {0};
  p.vx = {0}; p.vy = {vp}; p.vz = {0};
  p.mass = {1e-10};
  p.id = {1};
  GravitySolverSettings s;
  s.self_gravity = false;
  s.external.model = g::PointMassPotential{1.0};
  s.external.timestep_mult = 0.01;
  const double T = 2 * std::numbers::pi * std::pow(a, 1.5);
  s.time.timeline = Timeline(0.0, 5 * T);
  s.time.dt_min = 1e-9;
  s.time.dt_max = 0.1;
  const RunResult r = run_gravity(ics, s);
  const double E0 = 0.5 * vp * vp - 1.0 / rp;
  const auto& q = r.state.dark_matter;
  const double rr = std::sqrt(q.x[0] * q.x[0] + q.y[0] * q.y[0] + q.z[0] * q.z[0]);
  const double E1 = 0.5 * (q.vx[0] * q.vx[0] + q.vy[0] * q.vy[0] + q.vz[0] * q.vz[0]) - 1.0 / rr;
  const double L0 = rp * vp, L1 = q.x[0] * q.vy[0] - q.y[0] * q.vx[0];
  std::printf("Kepler: dE/E %.2e, dL/L %.2e, position after 5 periods (%.5f, %.5f), %llu steps\n",
              (E1 - E0) / std::abs(E0), (L1 - L0) / L0, q.x[0], q.y[0],
              static_cast<unsigned long long>(r.steps));
  EXPECT_LT(std::abs(E1 - E0) / std::abs(E0), 5e-6);
  EXPECT_LT(std::abs(L1 - L0) / L0, 1e-12);  // a central force: leapfrog conserves L exactly
  EXPECT_NEAR(q.x[0], rp, 1e-3);
  EXPECT_NEAR(q.y[0], 0.0, 0.01);
}
