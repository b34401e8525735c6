// Cartesian multipole and local (Taylor) expansions of the Newtonian potential, to total order
// P, for the fast multipole method (Greengard & Rokhlin 1987; Cartesian form as in Dehnen 2000,
// 2002, 2014). Pure functions: no tree, no threads.
//
// Notation. A multi-index n = (nx, ny, nz), |n| = nx + ny + nz, x^n = x^nx y^ny z^nz,
// n! = nx! ny! nz!, C(n, m) = prod_i binom(n_i, m_i).
//  - Multipole of a source cell about its centre z_A: M_n = sum_j m_j (x_j - z_A)^n, |n| <= P.
//  - Taylor coefficients of 1/|R|: a_n(R) = (1/n!) d^n/dR^n (1/|R|), from the recursion
//      |n| R^2 a_n = -(2|n| - 1) sum_i R_i a_{n - e_i} - (|n| - 1) sum_i a_{n - 2 e_i}
//    (Lindsay & Krasny 2001, eq. 9, for derivatives in R), a_0 = 1/|R|.
//  - Then 1/|R - d| = sum_n a_n(R) (-d)^n, and a target at z_B + y, with R0 = z_B - z_A, feels
//      phi(z_B + y) = -G sum_k L_k y^k,
//      L_k = sum_n (-1)^|n| C(n + k, n) M_n a_{n+k}(R0),   |n| + |k| <= P      (M2L)
//    and its acceleration is a = -grad phi = G sum_k L_k grad(y^k)              (L2P).
//  - Shifts: M2M moves a child's moments from z_c to z_p, M'_n = sum_{m<=n} C(n, m) M_m s^{n-m}
//    with s = z_c - z_p; L2L moves a parent's coefficients to a child's centre,
//    L'_m = sum_{k>=m} C(k, m) L_k s^{k-m} with s = z_c - z_p. Both are exact.
// Truncating M2L at |n| + |k| <= P makes potential errors O(theta^(P+1)) and force errors
// O(theta^P) for theta = (r_A + r_B) / |R0| (Dehnen 2002, sec. 2).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <utility>

namespace kestrel::gravity {

// The multi-indices of total order <= P, ordered by order, then by nx descending, ny
// descending: (0,0,0), (1,0,0), (0,1,0), (0,0,1), (2,0,0), ...
template <int P>
struct MultiIndices {
  static_assert(P >= 0 && P <= 8);
  static constexpr int count = (P + 1) * (P + 2) * (P + 3) / 6;
  using Index = std::array<int, 3>;

  static constexpr std::array<Index, count> make_list() {
    std::array<Index, count> list{};
    int i = 0;
    for (int order = 0; order <= P; ++order)
      for (int nx = order; nx >= 0; --nx)
        for (int ny = order - nx; ny >= 0; --ny) list[i++] = {nx, ny, order - nx - ny};
    return list;
  }
  static constexpr std::array<Index, count> list = make_list();

  // Position of (nx, ny, nz) in `list` (requires nx + ny + nz <= P).
  static constexpr int at(int nx, int ny, int nz) {
    const int order = nx + ny + nz;
    // Entries of lower orders, then position within this order.
    const int before = order * (order + 1) * (order + 2) / 6;
    const int rest = order - nx;  // ny + nz
    // For a given nx the block of (ny, nz) has rest + 1 entries, blocks for larger nx first.
    int offset = 0;
    for (int r = 0; r < rest; ++r) offset += r + 1;
    return before + offset + (rest - ny);
  }
  static constexpr int order_of(int i) { return list[i][0] + list[i][1] + list[i][2]; }

  // Index of n - e_d (minus[i][d]) and n - 2 e_d (minus2[i][d]), -1 where a component would be
  // negative; plus[i][d]: index of n + e_d in MultiIndices<P + 1>. Tables, so that the inner
  // loops do no index arithmetic.
  static constexpr auto make_shifted(int delta) {
    std::array<std::array<int, 3>, count> t{};
    for (int i = 0; i < count; ++i)
      for (int d = 0; d < 3; ++d) {
        auto n = list[i];
        n[d] -= delta;
        t[i][d] = n[d] < 0 ? -1 : at(n[0], n[1], n[2]);
      }
    return t;
  }
  static constexpr std::array<std::array<int, 3>, count> minus = make_shifted(1);
  static constexpr std::array<std::array<int, 3>, count> minus2 = make_shifted(2);
};

namespace detail {
// f(std::integral_constant<std::size_t, i>) for i = 0 ... N - 1, unrolled: with the table
// indices known at compile time the expansions' sums become straight-line code whose
// coefficients stay in registers (the loops' serial chains through memory cost 3x more).
template <std::size_t N, class F>
inline void static_for(F&& f) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (f(std::integral_constant<std::size_t, I>{}), ...);
  }(std::make_index_sequence<N>{});
}

constexpr double binomial(int n, int k) {
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}
template <int P>
constexpr double binomial3(const typename MultiIndices<P>::Index& n,
                           const typename MultiIndices<P>::Index& m) {
  return binomial(n[0], m[0]) * binomial(n[1], m[1]) * binomial(n[2], m[2]);
}

// One term of a shift or M2L sum: out[target] += coefficient * in[source] * other[third].
struct Term {
  std::int16_t target, source, third;
  double coefficient;
};

// M2L: target k, source n, third n + k, coefficient (-1)^|n| C(n + k, n).
template <int P>
constexpr int m2l_term_count() {
  int c = 0;
  using MI = MultiIndices<P>;
  for (int k = 0; k < MI::count; ++k)
    for (int n = 0; n < MI::count; ++n)
      if (MI::order_of(k) + MI::order_of(n) <= P) ++c;
  return c;
}
template <int P>
constexpr auto make_m2l_terms() {
  using MI = MultiIndices<P>;
  std::array<Term, m2l_term_count<P>()> t{};
  int c = 0;
  for (int k = 0; k < MI::count; ++k)
    for (int n = 0; n < MI::count; ++n) {
      if (MI::order_of(k) + MI::order_of(n) > P) continue;
      const auto& K = MI::list[k];
      const auto& N = MI::list[n];
      const typename MI::Index NK{N[0] + K[0], N[1] + K[1], N[2] + K[2]};
      const double sign = MI::order_of(n) % 2 ? -1.0 : 1.0;
      t[c++] = {static_cast<std::int16_t>(k), static_cast<std::int16_t>(n),
                static_cast<std::int16_t>(MI::at(NK[0], NK[1], NK[2])),
                sign * binomial3<P>(NK, N)};
    }
  return t;
}

// The exact shifts pair a multi-index `big` with every `small` <= big (componentwise), with
// the power big - small of the shift and the coefficient C(big, small):
//  M2M: target big, source small (M'_n = sum_{m<=n} C(n, m) M_m s^{n-m});
//  L2L: target small, source big (L'_m = sum_{k>=m} C(k, m) L_k s^{k-m}).
template <int P>
constexpr int shift_term_count() {
  using MI = MultiIndices<P>;
  int c = 0;
  for (int n = 0; n < MI::count; ++n)
    for (int m = 0; m < MI::count; ++m) {
      const auto& N = MI::list[n];
      const auto& M = MI::list[m];
      if (M[0] <= N[0] && M[1] <= N[1] && M[2] <= N[2]) ++c;
    }
  return c;
}
template <int P>
constexpr auto make_shift_terms(bool target_is_big) {
  using MI = MultiIndices<P>;
  std::array<Term, shift_term_count<P>()> t{};
  int c = 0;
  for (int big = 0; big < MI::count; ++big)
    for (int small = 0; small < MI::count; ++small) {
      const auto& B = MI::list[big];
      const auto& S = MI::list[small];
      if (!(S[0] <= B[0] && S[1] <= B[1] && S[2] <= B[2])) continue;
      const auto target = static_cast<std::int16_t>(target_is_big ? big : small);
      const auto source = static_cast<std::int16_t>(target_is_big ? small : big);
      t[c++] = {target, source,
                static_cast<std::int16_t>(MI::at(B[0] - S[0], B[1] - S[1], B[2] - S[2])),
                binomial3<P>(B, S)};
    }
  return t;
}
}  // namespace detail

template <int P>
using Coefficients = std::array<double, MultiIndices<P>::count>;

// All monomials d^n, |n| <= P.
template <int P>
inline Coefficients<P> monomials(double dx, double dy, double dz) {
  using MI = MultiIndices<P>;
  std::array<double, P + 1> px{}, py{}, pz{};
  px[0] = py[0] = pz[0] = 1.0;
  for (int i = 1; i <= P; ++i) {
    px[i] = px[i - 1] * dx;
    py[i] = py[i - 1] * dy;
    pz[i] = pz[i - 1] * dz;
  }
  Coefficients<P> out;
  for (int i = 0; i < MI::count; ++i) {
    const auto& n = MI::list[i];
    out[i] = px[n[0]] * py[n[1]] * pz[n[2]];
  }
  return out;
}

namespace detail {
// The recursion's terms for each coefficient, as tables: the indices of n - e_d and n - 2 e_d
// (a missing one points at a zero slot past the end, so the loop has no branches) and the
// factors (2|n| - 1)/|n| and (|n| - 1)/|n|.
template <int P>
struct TaylorRecursion {
  using MI = MultiIndices<P>;
  static constexpr int zero = MI::count;  // the zero slot
  std::array<std::array<int, 3>, MI::count> first{}, second{};
  std::array<double, MI::count> c_first{}, c_second{};
  constexpr TaylorRecursion() {
    for (int i = 0; i < MI::count; ++i) {
      const int order = MI::order_of(i);
      for (int d = 0; d < 3; ++d) {
        first[i][d] = MI::minus[i][d] >= 0 ? MI::minus[i][d] : zero;
        second[i][d] = MI::minus2[i][d] >= 0 ? MI::minus2[i][d] : zero;
      }
      c_first[i] = order ? (2.0 * order - 1.0) / order : 0.0;
      c_second[i] = order ? (order - 1.0) / order : 0.0;
    }
  }
};
}  // namespace detail

// Every function below that takes points does so for W of them at once ("lanes": arrays of W
// values, one point each). Each lane goes through the same operations, so a loop over lanes in
// each step of the unrolled recursion becomes vector instructions for W > 1 (M2P on the
// particles of a leaf: 4x faster than one point at a time at order 4, measured), and a lane's
// result does not depend on the other lanes.
template <int W>
using Lanes = std::array<double, W>;

// Taylor coefficients a_n(R) of 1/|R| for |n| <= P (R != 0) at W points; a[n][w] for point w,
// with a zero slot a[count] (read by the recursion's missing terms).
template <int P, int W>
using TaylorLanes = std::array<Lanes<W>, MultiIndices<P>::count + 1>;
template <int P, int W>
[[gnu::always_inline]] inline void inverse_distance_taylor(const Lanes<W>& rx,
                                                           const Lanes<W>& ry,
                                                           const Lanes<W>& rz,
                                                           TaylorLanes<P, W>& a) {
  using MI = MultiIndices<P>;
  static constexpr detail::TaylorRecursion<P> t{};
  Lanes<W> inv_r2;
  for (int w = 0; w < W; ++w) {
    inv_r2[w] = 1.0 / (rx[w] * rx[w] + ry[w] * ry[w] + rz[w] * rz[w]);
    a[0][w] = std::sqrt(inv_r2[w]);
    a[MI::count][w] = 0.0;
  }
  detail::static_for<MI::count - 1>([&](auto k) {
    constexpr std::size_t i = decltype(k)::value + 1;
    constexpr auto f = t.first[i];
    constexpr auto g = t.second[i];
    for (int w = 0; w < W; ++w) {
      const double first = rx[w] * a[f[0]][w] + ry[w] * a[f[1]][w] + rz[w] * a[f[2]][w];
      const double second = a[g[0]][w] + a[g[1]][w] + a[g[2]][w];
      a[i][w] = -(t.c_first[i] * first + t.c_second[i] * second) * inv_r2[w];
    }
  });
}

// One point.
template <int P>
inline Coefficients<P> inverse_distance_taylor(double rx, double ry, double rz) {
  TaylorLanes<P, 1> a;
  inverse_distance_taylor<P, 1>({rx}, {ry}, {rz}, a);
  Coefficients<P> out;
  for (int i = 0; i < MultiIndices<P>::count; ++i) out[i] = a[i][0];
  return out;
}

// P2M: adds a particle of mass m at offset d = x - z from the expansion centre.
template <int P>
inline void add_particle_to_multipole(Coefficients<P>& M, double m, double dx, double dy,
                                      double dz) {
  const Coefficients<P> d = monomials<P>(dx, dy, dz);
  for (int i = 0; i < MultiIndices<P>::count; ++i) M[i] += m * d[i];
}

// M2M: adds a child's moments (about its centre) to the parent's, s = z_child - z_parent.
template <int P>
inline void add_shifted_multipole(Coefficients<P>& parent, const Coefficients<P>& child,
                                  double sx, double sy, double sz) {
  static constexpr auto terms = detail::make_shift_terms<P>(true);
  const Coefficients<P> s = monomials<P>(sx, sy, sz);
  for (const auto& t : terms) parent[t.target] += t.coefficient * child[t.source] * s[t.third];
}

// M2L: adds the field of source moments M (about z_A) to local coefficients L about z_B,
// R0 = z_B - z_A. (The factor -G is applied at L2P.) For W sources at once (lanes: M[w] at
// R0 = (rx[w], ry[w], rz[w])): each lane's terms are summed apart, then the lanes in order
// into L, so the vector instructions work on whole lanes (6x faster than one source at a time
// at order 4, measured).
template <int P, int W>
[[gnu::always_inline]] inline void add_multipole_to_local(
    Coefficients<P>& L, const std::array<const Coefficients<P>*, W>& M, const Lanes<W>& rx,
    const Lanes<W>& ry, const Lanes<W>& rz) {
  using MI = MultiIndices<P>;
  static constexpr auto terms = detail::make_m2l_terms<P>();
  TaylorLanes<P, W> a;
  inverse_distance_taylor<P, W>(rx, ry, rz, a);
  std::array<Lanes<W>, MI::count> m, l{};
  for (int n = 0; n < MI::count; ++n)
    for (int w = 0; w < W; ++w) m[n][w] = (*M[w])[n];
  detail::static_for<terms.size()>([&](auto k) {
    constexpr auto t = terms[decltype(k)::value];
    for (int w = 0; w < W; ++w) l[t.target][w] += t.coefficient * m[t.source][w] * a[t.third][w];
  });
  for (int n = 0; n < MI::count; ++n) {
    double sum = 0.0;
    for (int w = 0; w < W; ++w) sum += l[n][w];
    L[n] += sum;
  }
}

// One source.
template <int P>
inline void add_multipole_to_local(Coefficients<P>& L, const Coefficients<P>& M, double rx,
                                   double ry, double rz) {
  add_multipole_to_local<P, 1>(L, {&M}, {rx}, {ry}, {rz});
}

// L2L: adds a parent's local coefficients, moved to the child's centre (s = z_child -
// z_parent), to the child's.
template <int P>
inline void add_shifted_local(Coefficients<P>& child, const Coefficients<P>& parent, double sx,
                              double sy, double sz) {
  static constexpr auto terms = detail::make_shift_terms<P>(false);
  const Coefficients<P> s = monomials<P>(sx, sy, sz);
  for (const auto& t : terms) child[t.target] += t.coefficient * parent[t.source] * s[t.third];
}

// L2P: potential (per unit G: phi / G) and acceleration (per unit G) at offset y from the
// local expansion's centre.
struct FieldAtPoint {
  double potential = 0;  // phi / G
  double ax = 0, ay = 0, az = 0;  // a / G
};
template <int P>
inline FieldAtPoint evaluate_local(const Coefficients<P>& L, double yx, double yy, double yz) {
  using MI = MultiIndices<P>;
  const Coefficients<P> y = monomials<P>(yx, yy, yz);
  FieldAtPoint f;
  for (int i = 0; i < MI::count; ++i) {
    const auto& k = MI::list[i];
    f.potential -= L[i] * y[i];
    const auto& m = MI::minus[i];
    if (m[0] >= 0) f.ax += k[0] * L[i] * y[m[0]];
    if (m[1] >= 0) f.ay += k[1] * L[i] * y[m[1]];
    if (m[2] >= 0) f.az += k[2] * L[i] * y[m[2]];
  }
  return f;
}

// M2P: potential and acceleration (per unit G) at R = x - z_A from source moments M about
// z_A, without a local expansion: phi = -G sum_n (-1)^|n| M_n a_n(R) and, since
// d a_n / dR_i = (n_i + 1) a_{n + e_i}, a_i = G sum_n (-1)^|n| M_n (n_i + 1) a_{n + e_i}(R).
// At W points (lanes) at once.
template <int W>
struct FieldAtPoints {
  Lanes<W> potential{}, ax{}, ay{}, az{};  // phi / G and a / G
};
template <int P, int W>
[[gnu::always_inline]] inline void evaluate_multipole(const Coefficients<P>& M, const Lanes<W>& rx, const Lanes<W>& ry,
                               const Lanes<W>& rz, FieldAtPoints<W>& f) {
  using MI = MultiIndices<P>;
  using MJ = MultiIndices<P + 1>;
  TaylorLanes<P + 1, W> a;
  inverse_distance_taylor<P + 1, W>(rx, ry, rz, a);
  // MultiIndices<P> lists the first entries of MultiIndices<P + 1> in the same order, so n
  // has the same index in both; n + e_d is found as the entry whose minus[d] is n.
  [[maybe_unused]] static constexpr auto plus = [] {
    std::array<std::array<int, 3>, MI::count> t{};
    for (int j = 0; j < MJ::count; ++j)
      for (int d = 0; d < 3; ++d)
        if (MJ::minus[j][d] >= 0 && MJ::minus[j][d] < MI::count) t[MJ::minus[j][d]][d] = j;
    return t;
  }();
  f = FieldAtPoints<W>{};
  detail::static_for<MI::count>([&](auto k) {
    constexpr std::size_t i = decltype(k)::value;
    constexpr auto n = MI::list[i];
    constexpr auto up = plus[i];
    const double m = MI::order_of(i) % 2 ? -M[i] : M[i];
    for (int w = 0; w < W; ++w) {
      f.potential[w] -= m * a[i][w];
      f.ax[w] += m * (n[0] + 1) * a[up[0]][w];
      f.ay[w] += m * (n[1] + 1) * a[up[1]][w];
      f.az[w] += m * (n[2] + 1) * a[up[2]][w];
    }
  });
}

// One point.
template <int P>
inline FieldAtPoint evaluate_multipole(const Coefficients<P>& M, double rx, double ry,
                                       double rz) {
  FieldAtPoints<1> f;
  evaluate_multipole<P, 1>(M, {rx}, {ry}, {rz}, f);
  return {f.potential[0], f.ax[0], f.ay[0], f.az[0]};
}

// The "power" of order p of a multipole, sum over |n| = p of |M_n|: a bound on how strongly
// the order-p term can act, for the adaptive acceptance criterion.
template <int P>
inline double multipole_power(const Coefficients<P>& M, int p) {
  using MI = MultiIndices<P>;
  double s = 0.0;
  for (int i = 0; i < MI::count; ++i)
    if (MI::order_of(i) == p) s += std::abs(M[i]);
  return s;
}

}  // namespace kestrel::gravity
