// Force accuracy against cost of the FMM (tools/gravity_accuracy runs this and plots it).
//
//   gravity_accuracy accuracy --n N [--set hernquist|clustered] [--threads T] [--sample S]
//                             [--mac both|geometric|adaptive] [--orders 2,3,4,5,6]
//       Forces on every particle of a Hernquist sphere (M = a = G = 1, truncated at 100 a) or a
//       clustered set (40 Plummer clumps of random sizes in a unit cube plus a 20 % uniform
//       background), softening eps = 1e-3 (Plummer-equivalent) everywhere. The reference is
//       direct summation on S random particles (all of them for S >= N). For each setting
//       (geometric theta_cr x order, adaptive epsilon_fmm x order) prints one CSV line:
//       set,n,mac,order,theta_cr,epsilon_fmm,seconds,p50,p90,p99,p999,pairs,m2l
//       seconds is the wall time of the whole force computation (multipoles, walk, downward
//       pass) for all N particles, the best of --repeat runs; percentiles are of |da|/|a|.
//   gravity_accuracy scaling --sizes 1e4,1e5,1e6 [--set ...] [--threads T] [--sample S]
//       At the default settings (adaptive, epsilon_fmm 1e-3, order 4, theta_cr 0.7): the FMM
//       time for all N particles, and direct summation timed on S targets and scaled by N / S
//       (direct summation costs N per target). CSV: set,n,fmm_seconds,direct_seconds_estimated,
//       speedup,p99
// The tree is built once per set (not timed); leaves of 32 (--leaf), task nodes of 400, as in a
// run.
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "tasks/gravity_forces.hpp"

using namespace kestrel;

namespace {

struct Set {
  std::vector<double> x, y, z, m, h;
  std::size_t size() const { return x.size(); }
  void add(double a, double b, double c) {
    x.push_back(a);
    y.push_back(b);
    z.push_back(c);
  }
};

void random_direction(std::mt19937_64& rng, double r, double& x, double& y, double& z) {
  std::uniform_real_distribution<double> u11(-1, 1), u01(0, 1);
  const double c = u11(rng), phi = 2 * std::numbers::pi * u01(rng), s = std::sqrt(1 - c * c);
  x = r * s * std::cos(phi);
  y = r * s * std::sin(phi);
  z = r * c;
}

Set make_set(const std::string& kind, std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  Set s;
  double x, y, z;
  if (kind == "hernquist") {
    while (s.size() < n) {
      const double q = std::sqrt(u01(rng));  // M(<r)/M = r^2/(r+a)^2 -> r = a q / (1 - q)
      const double r = q / (1 - q);
      if (!(r < 100.0)) continue;
      random_direction(rng, r, x, y, z);
      s.add(x, y, z);
    }
  } else {
    const int clumps = 40;
    std::vector<std::array<double, 4>> c(clumps);
    for (auto& k : c) k = {u01(rng), u01(rng), u01(rng), 0.005 + 0.045 * u01(rng)};
    while (s.size() < n) {
      if (u01(rng) < 0.2) {
        s.add(u01(rng), u01(rng), u01(rng));
        continue;
      }
      const auto& k = c[static_cast<std::size_t>(u01(rng) * clumps) % clumps];
      const double X = u01(rng);
      if (X <= 0) continue;
      const double r = k[3] / std::sqrt(std::pow(X, -2.0 / 3.0) - 1.0);
      if (r > 10 * k[3]) continue;
      random_direction(rng, r, x, y, z);
      s.add(k[0] + x, k[1] + y, k[2] + z);
    }
  }
  s.m.assign(n, 1.0 / static_cast<double>(n));
  s.h.assign(n, 2.8e-3);
  return s;
}

struct Tree {
  Octree octree;
  Set sorted;
};
int leaf_size = 32;  // --leaf

Tree sort_into_tree(const Set& s) {
  Tree t;
  std::vector<std::size_t> order;
  t.octree = Octree::build(s.x, s.y, s.z, OctreeParameters{leaf_size, 400}, order);
  t.sorted = s;
  for (auto [dst, src] : {std::pair{&t.sorted.x, &s.x}, std::pair{&t.sorted.y, &s.y},
                          std::pair{&t.sorted.z, &s.z}})
    for (std::size_t i = 0; i < order.size(); ++i) (*dst)[i] = (*src)[order[i]];
  return t;
}

struct Field {
  std::vector<double> ax, ay, az, pot;
  explicit Field(std::size_t n) : ax(n), ay(n), az(n), pot(n) {}
  GravityResults results() { return {ax, ay, az, pot}; }
};

double seconds_of(auto&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Reference {
  std::vector<std::uint8_t> mask;
  std::vector<std::size_t> targets;
  Field field{0};
  std::vector<double> norm;  // |a| of every particle (for the adaptive criterion)
  double seconds = 0;
};

Reference reference(const Tree& t, std::size_t sample, unsigned seed) {
  const std::size_t n = t.sorted.size();
  Reference r;
  r.mask.assign(n, 0);
  if (sample >= n) {
    std::fill(r.mask.begin(), r.mask.end(), 1);
  } else {
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<std::size_t> pick(0, n - 1);
    for (std::size_t k = 0; k < sample;) {
      const std::size_t i = pick(rng);
      if (!r.mask[i]) {
        r.mask[i] = 1;
        ++k;
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (r.mask[i]) r.targets.push_back(i);
  r.field = Field(n);
  GravityForceSettings d;
  d.direct = true;
  auto direct = make_gravity_forces(d);
  const GravitySources src{t.sorted.x, t.sorted.y, t.sorted.z, t.sorted.m, t.sorted.h};
  r.seconds = seconds_of([&] { direct->compute(t.octree, src, r.mask, {}, r.field.results()); });
  return r;
}

std::array<double, 4> percentiles(const Field& f, const Reference& ref) {
  std::vector<double> e;
  for (std::size_t i : ref.targets) {
    const double dx = f.ax[i] - ref.field.ax[i], dy = f.ay[i] - ref.field.ay[i],
                 dz = f.az[i] - ref.field.az[i];
    const double a = std::sqrt(ref.field.ax[i] * ref.field.ax[i] +
                               ref.field.ay[i] * ref.field.ay[i] +
                               ref.field.az[i] * ref.field.az[i]);
    e.push_back(std::sqrt(dx * dx + dy * dy + dz * dz) / a);
  }
  std::sort(e.begin(), e.end());
  auto at = [&](double q) { return e[static_cast<std::size_t>(q * static_cast<double>(e.size() - 1))]; };
  return {at(0.5), at(0.9), at(0.99), at(0.999)};
}

// |a| of every particle for the adaptive criterion: a geometric pass, as a run's first step.
std::vector<double> first_norms(const Tree& t) {
  GravityForceSettings g;
  g.mac = MultipoleAcceptance::geometric;
  g.theta_cr = 0.5;
  auto forces = make_gravity_forces(g);
  Field f(t.sorted.size());
  forces->compute(t.octree, {t.sorted.x, t.sorted.y, t.sorted.z, t.sorted.m, t.sorted.h}, {}, {},
                  f.results());
  std::vector<double> norm(f.ax.size());
  for (std::size_t i = 0; i < norm.size(); ++i)
    norm[i] = std::sqrt(f.ax[i] * f.ax[i] + f.ay[i] * f.ay[i] + f.az[i] * f.az[i]);
  return norm;
}

struct Timed {
  double seconds;
  GravityWorkCounts counts;
};
Timed time_fmm(const Tree& t, const GravityForceSettings& s, std::span<const double> norm,
               Field& f, int repeat) {
  auto forces = make_gravity_forces(s);
  Timed best{INFINITY, {}};
  for (int k = 0; k < repeat; ++k) {
    GravityWorkCounts c;
    const double sec = seconds_of([&] {
      c = forces->compute(t.octree, {t.sorted.x, t.sorted.y, t.sorted.z, t.sorted.m, t.sorted.h},
                          {}, norm, f.results());
    });
    if (sec < best.seconds) best = {sec, c};
  }
  return best;
}

std::vector<double> parse_list(const std::string& s) {
  std::vector<double> v;
  std::size_t p = 0;
  while (p < s.size()) {
    const std::size_t q = s.find(',', p);
    v.push_back(std::stod(s.substr(p, q - p)));
    if (q == std::string::npos) break;
    p = q + 1;
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: gravity_accuracy accuracy|scaling [options] (see the source)\n");
    return 2;
  }
  const std::string mode = argv[1];
  std::string set = "hernquist", sizes = "1e4,1e5,1e6", macs = "both", orders = "2,3,4,5,6";
  std::size_t n = 100000, sample = 2000;
  int threads = 2, repeat = 2;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--n") n = static_cast<std::size_t>(std::stod(v));
    else if (k == "--set") set = v;
    else if (k == "--threads") threads = std::stoi(v);
    else if (k == "--sample") sample = static_cast<std::size_t>(std::stod(v));
    else if (k == "--sizes") sizes = v;
    else if (k == "--repeat") repeat = std::stoi(v);
    else if (k == "--mac") macs = v;
    else if (k == "--leaf") leaf_size = std::stoi(v);
    else if (k == "--orders") orders = v;
    else {
      std::fprintf(stderr, "gravity_accuracy: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(threads));
  if (mode == "accuracy") {
    const Tree t = sort_into_tree(make_set(set, n, 17));
    const Reference ref = reference(t, sample, 5);
    const auto norm = first_norms(t);
    std::printf("set,n,mac,order,theta_cr,epsilon_fmm,seconds,p50,p90,p99,p999,pairs,m2l,m2p\n");
    Field f(t.sorted.size());
    auto report = [&](const GravityForceSettings& s, const char* mac) {
      const Timed r = time_fmm(t, s, norm, f, repeat);
      const auto p = percentiles(f, ref);
      std::printf("%s,%zu,%s,%d,%g,%g,%.4f,%.3e,%.3e,%.3e,%.3e,%llu,%llu,%llu\n", set.c_str(), n,
                  mac, s.order, s.theta_cr, s.epsilon_fmm, r.seconds, p[0], p[1], p[2], p[3],
                  static_cast<unsigned long long>(r.counts.particle_pairs),
                  static_cast<unsigned long long>(r.counts.multipole_to_local),
                  static_cast<unsigned long long>(r.counts.multipole_to_particle));
      std::fflush(stdout);
    };
    const std::vector<double> order_list = parse_list(orders);
    for (double o : order_list)
      for (double theta : {0.3, 0.5, 0.7}) {
        if (macs == "adaptive") break;
        const int order = static_cast<int>(o);
        GravityForceSettings s;
        s.mac = MultipoleAcceptance::geometric;
        s.order = order;
        s.theta_cr = theta;
        report(s, "geometric");
      }
    for (double o : order_list)
      for (double eps : {1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
        if (macs == "geometric" || o < 3) break;
        const int order = static_cast<int>(o);
        GravityForceSettings s;
        s.order = order;
        s.epsilon_fmm = eps;
        report(s, "adaptive");
      }
    std::printf("# direct summation on %zu targets: %.3f s (%.3f s estimated for all %zu)\n",
                ref.targets.size(), ref.seconds,
                ref.seconds * static_cast<double>(n) / static_cast<double>(ref.targets.size()), n);
    return 0;
  }
  if (mode == "scaling") {
    std::printf("set,n,fmm_seconds,direct_seconds_estimated,speedup,p99,pairs,m2l,m2p\n");
    for (double size : parse_list(sizes)) {
      const std::size_t m = static_cast<std::size_t>(size);
      const Tree t = sort_into_tree(make_set(set, m, 17));
      const Reference ref = reference(t, std::min(sample, m), 5);
      const double direct = ref.seconds * static_cast<double>(m) /
                            static_cast<double>(ref.targets.size());
      const auto norm = first_norms(t);
      Field f(m);
      const Timed r = time_fmm(t, GravityForceSettings{}, norm, f, repeat);
      const auto p = percentiles(f, ref);
      std::printf("%s,%zu,%.4f,%.3f,%.1f,%.3e,%llu,%llu,%llu\n", set.c_str(), m, r.seconds,
                  direct, direct / r.seconds, p[2],
                  static_cast<unsigned long long>(r.counts.particle_pairs),
                  static_cast<unsigned long long>(r.counts.multipole_to_local),
                  static_cast<unsigned long long>(r.counts.multipole_to_particle));
      std::fflush(stdout);
    }
    return 0;
  }
  std::fprintf(stderr, "gravity_accuracy: unknown mode %s (accuracy or scaling)\n", mode.c_str());
  return 2;
}
