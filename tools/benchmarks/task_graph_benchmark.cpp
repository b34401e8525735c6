// Overhead of running one step's task graph: Kestrel's TaskGraph (tbb::task_group with
// dependency counters) against the same graph as tbb::flow continue_nodes. The graph has the
// shape of an SPH step: per cell a chain of 7 tasks, with density depending on the drifts of
// 27 neighbour cells and force on their ghosts. Task bodies are empty, so the time is the
// scheduling overhead only: with the per-task timing the solvers run with (kestrel_task_graph)
// and without it (kestrel_task_graph_untimed, the executor alone). Recorded in docs/design.md
// and docs/performance.md.
#include <benchmark/benchmark.h>
#include <tbb/flow_graph.h>

#include <memory>
#include <vector>

#include "tasks/task_graph.hpp"

namespace {

constexpr int kinds = 7;

// Neighbours of cell c on an n^3 periodic grid (27, itself included).
std::vector<int> neighbours(int c, int n) {
  std::vector<int> out;
  const int i = c / (n * n), j = (c / n) % n, k = c % n;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      for (int d = -1; d <= 1; ++d)
        out.push_back((((i + a + n) % n) * n + (j + b + n) % n) * n + (k + d + n) % n);
  return out;
}

template <class AddEdge>
void wire(int n, AddEdge&& edge) {
  const int cells = n * n * n;
  for (int c = 0; c < cells; ++c) {
    const int base = c * kinds;
    edge(base + 0, base + 1);  // kick -> drift
    for (int o : neighbours(c, n)) {
      edge(o * kinds + 1, base + 2);  // drift(o) -> density(c)
      edge(o * kinds + 3, base + 4);  // ghost(o) -> force(c)
    }
    edge(base + 2, base + 3);
    edge(base + 4, base + 5);
    edge(base + 5, base + 6);
  }
}

void run_kestrel_task_graph(benchmark::State& state, bool timed) {
  const int n = static_cast<int>(state.range(0));
  kestrel::TaskGraph graph;
  graph.set_timed(timed);
  for (int c = 0; c < n * n * n; ++c)
    for (int k = 0; k < kinds; ++k) graph.add(k, c, [] { benchmark::ClobberMemory(); });
  wire(n, [&](int a, int b) { graph.add_dependency(a, b); });
  graph.finalize();
  for (auto _ : state) graph.run(~0u);
  state.counters["tasks"] = static_cast<double>(graph.size());
  state.counters["ns_per_task"] = benchmark::Counter(
      static_cast<double>(graph.size()), benchmark::Counter::kIsIterationInvariantRate |
                                             benchmark::Counter::kInvert);
}

// As the solvers run it: each task timed for task_times.txt.
void kestrel_task_graph(benchmark::State& state) { run_kestrel_task_graph(state, true); }
// The executor alone, as tbb_flow_graph below.
void kestrel_task_graph_untimed(benchmark::State& state) { run_kestrel_task_graph(state, false); }

void tbb_flow_graph(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  using Node = tbb::flow::continue_node<tbb::flow::continue_msg>;
  tbb::flow::graph g;
  tbb::flow::broadcast_node<tbb::flow::continue_msg> start(g);
  std::vector<std::unique_ptr<Node>> nodes;
  const int tasks = n * n * n * kinds;
  std::vector<int> predecessors(tasks, 0);
  for (int t = 0; t < tasks; ++t)
    nodes.push_back(std::make_unique<Node>(
        g, [](const tbb::flow::continue_msg&) { benchmark::ClobberMemory(); }));
  wire(n, [&](int a, int b) {
    tbb::flow::make_edge(*nodes[a], *nodes[b]);
    ++predecessors[b];
  });
  for (int t = 0; t < tasks; ++t)
    if (predecessors[t] == 0) tbb::flow::make_edge(start, *nodes[t]);
  for (auto _ : state) {
    start.try_put(tbb::flow::continue_msg());
    g.wait_for_all();
  }
  state.counters["tasks"] = tasks;
  state.counters["ns_per_task"] = benchmark::Counter(
      tasks, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(kestrel_task_graph)->Arg(4)->Arg(8)->Arg(12)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(kestrel_task_graph_untimed)->Arg(4)->Arg(8)->Arg(12)->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(tbb_flow_graph)->Arg(4)->Arg(8)->Arg(12)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_MAIN();
