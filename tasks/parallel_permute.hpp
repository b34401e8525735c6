// permute() (src/domain/particles.hpp) spread over the threads, without allocating: each array
// is gathered into a scratch array of its type, which then swaps places with it (and keeps the
// old storage for the next array of that type). For the SPH rebuild, which reorders some forty
// arrays of every particle; the serial permute, with a fresh copy of every array, took 16 ms of
// a 60 ms rebuild of the 64^3 Sedov blast (docs/performance.md, "Individual time steps").
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <tuple>
#include <type_traits>
#include <vector>

namespace kestrel {

// One scratch array per element type of the particle containers.
struct PermuteScratch {
  std::tuple<std::vector<double>, std::vector<std::int64_t>, std::vector<std::uint64_t>,
             std::vector<std::int32_t>, std::vector<std::uint32_t>, std::vector<std::int8_t>>
      arrays;
};

// Reorders every array of `particles` so that new index i holds old index order[i].
template <class Particles>
void permute_in_parallel(Particles& particles, std::span<const std::size_t> order,
                         PermuteScratch& scratch) {
  particles.for_each_array([&](auto& a) {
    if (a.empty()) return;  // an array the scene does not use
    using Array = std::remove_reference_t<decltype(a)>;
    Array& out = std::get<Array>(scratch.arrays);
    out.resize(order.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, order.size(), 8192),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i) out[i] = a[order[i]];
                      });
    a.swap(out);
  });
}

}  // namespace kestrel
