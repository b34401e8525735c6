// Running a task graph on oneTBB.
#include "tasks/task_graph.hpp"

#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <memory>

#include "tasks/task_kinds.hpp"

namespace kestrel {

namespace {
// Seconds from the first time point passed in to t (the task dump's times).
double seconds_since_origin(std::chrono::steady_clock::time_point t) {
  static const auto origin = t;
  return std::chrono::duration<double>(t - origin).count();
}
}  // namespace

TaskId TaskGraph::add(int kind, std::int32_t cell, Body body) {
  kind_.push_back(kind);
  cell_.push_back(cell);
  body_.push_back(std::move(body));
  return static_cast<TaskId>(kind_.size() - 1);
}

void TaskGraph::add_dependency(TaskId earlier, TaskId later) {
  edges_.emplace_back(earlier, later);
}

void TaskGraph::finalize() {
  // Successor lists by a counting sort on the source: O(tasks + edges), in insertion order.
  // (The graph is rebuilt every step for the cells that have work, so this must be cheap.)
  const std::size_t n = kind_.size();
  first_successor_.assign(n + 1, 0);
  predecessor_count_.assign(n, 0);
  for (const auto& [a, b] : edges_) {
    ++first_successor_[a + 1];
    ++predecessor_count_[b];
  }
  for (std::size_t t = 0; t < n; ++t) first_successor_[t + 1] += first_successor_[t];
  successors_.resize(edges_.size());
  std::vector<std::int32_t> fill(first_successor_.begin(), first_successor_.end() - 1);
  for (const auto& [a, b] : edges_) successors_[fill[a]++] = b;
  edges_.clear();
}

void TaskGraph::clear() {
  // Keeps the capacity: the graph of every step reuses the arrays of the last.
  kind_.clear();
  cell_.clear();
  body_.clear();
  edges_.clear();
  first_successor_.clear();
  successors_.clear();
  predecessor_count_.clear();
}

void TaskGraph::run(std::uint32_t active_kinds, std::span<const std::uint8_t> active_cell,
                    std::vector<TaskTiming>* timings) {
  const std::size_t n = kind_.size();
  if (n == 0) return;
  auto remaining = std::make_unique<std::atomic<std::int32_t>[]>(n);
  for (std::size_t t = 0; t < n; ++t)
    remaining[t].store(predecessor_count_[t], std::memory_order_relaxed);
  if (timings) timings->assign(n, TaskTiming{});
  // Each thread adds its tasks' times to a slot of its own (no atomics), merged after the run.
  thread_times_.assign(static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()),
                       TaskTimes{});

  tbb::task_group group;
  auto is_active = [&](TaskId t) {
    if (!(active_kinds >> kind_[t] & 1u)) return false;
    return active_cell.empty() || active_cell[static_cast<std::size_t>(cell_[t])] != 0;
  };
  // Declared first so that launch and complete can call each other.
  std::function<void(TaskId)> launch;
  auto complete = [&](TaskId t) {
    for (TaskId s : successors(t))
      if (remaining[s].fetch_sub(1, std::memory_order_acq_rel) == 1) launch(s);
  };
  launch = [&](TaskId t) {
    if (!is_active(t) || !body_[t]) {  // also a task without a body (a join point)
      complete(t);
      return;
    }
    group.run([&, t] {
      if (!timed_ && !timings) {
        body_[t]();
        complete(t);
        return;
      }
      const auto start = std::chrono::steady_clock::now();
      body_[t]();
      const auto end = std::chrono::steady_clock::now();
      const int thread = tbb::this_task_arena::current_thread_index();
      thread_times_[static_cast<std::size_t>(thread)].add(
          kind_[t], std::chrono::duration<double>(end - start).count());
      if (timings)
        (*timings)[t] = TaskTiming{thread, seconds_since_origin(start), seconds_since_origin(end)};
      complete(t);
    });
  };
  for (std::size_t t = 0; t < n; ++t)
    if (predecessor_count_[t] == 0) launch(static_cast<TaskId>(t));
  group.wait();
  for (const TaskTimes& per_thread : thread_times_) times_.add(per_thread);
}

void TaskGraph::write_dot(const std::filesystem::path& file) const {
  std::ofstream out(file);
  out << "digraph kestrel_step {\n  rankdir=LR;\n  node [shape=box, fontsize=9];\n";
  for (std::size_t t = 0; t < kind_.size(); ++t)
    out << "  t" << t << " [label=\"" << task_kinds::name(kind_[t]) << "\\ncell " << cell_[t]
        << "\"];\n";
  for (std::size_t t = 0; t < kind_.size(); ++t)
    for (TaskId s : successors(static_cast<TaskId>(t))) out << "  t" << t << " -> t" << s << ";\n";
  out << "}\n";
}

void TaskGraph::write_timings(const std::filesystem::path& file,
                              const std::vector<TaskTiming>& timings) const {
  std::ofstream out(file);
  out << "# thread kind cell start_s end_s\n";
  for (std::size_t t = 0; t < timings.size(); ++t) {
    if (timings[t].thread < 0) continue;
    out << timings[t].thread << ' ' << task_kinds::name(kind_[t]) << ' ' << cell_[t] << ' '
        << timings[t].start << ' ' << timings[t].end << '\n';
  }
}

}  // namespace kestrel
