// A task graph with explicit dependencies, run on oneTBB: each task holds a count of unfinished
// predecessors; the last predecessor to finish spawns it into a tbb::task_group. Tasks not
// active in a run (and join points without a body) pass their completion straight on, without a thread hop or a timer.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "tasks/task_kinds.hpp"

namespace kestrel {

using TaskId = std::int32_t;

struct TaskTiming {
  int thread = -1;
  double start = 0, end = 0;  // seconds since the first task timed for a dump began
};

// The time the tasks of one or more graph runs took, by kind: the tasks run and their
// thread-seconds (each task's own time, from the start of its body to its end, summed over
// the threads). The run's task_times.txt (src/app/simulation.cpp).
class alignas(64) TaskTimes {  // aligned: one thread's sums apart from another's (TaskGraph::run)
 public:
  void add(int kind, double seconds, std::uint64_t tasks = 1) {
    seconds_[static_cast<std::size_t>(kind)] += seconds;
    tasks_[static_cast<std::size_t>(kind)] += tasks;
  }
  void add(const TaskTimes& other) {
    for (std::size_t k = 0; k < task_kinds::count; ++k)
      add(static_cast<int>(k), other.seconds_[k], other.tasks_[k]);
  }
  // What was added after `earlier`, a copy taken from these times.
  TaskTimes since(const TaskTimes& earlier) const {
    TaskTimes d = *this;
    for (std::size_t k = 0; k < task_kinds::count; ++k) {
      d.seconds_[k] -= earlier.seconds_[k];
      d.tasks_[k] -= earlier.tasks_[k];
    }
    return d;
  }
  double seconds(int kind) const { return seconds_[static_cast<std::size_t>(kind)]; }
  std::uint64_t tasks(int kind) const { return tasks_[static_cast<std::size_t>(kind)]; }

 private:
  std::array<double, task_kinds::count> seconds_{};
  std::array<std::uint64_t, task_kinds::count> tasks_{};
};

class TaskGraph {
 public:
  using Body = std::function<void()>;

  // A task with an empty body does no work: it is a join point that others can wait on.
  TaskId add(int kind, std::int32_t cell, Body body);
  // `later` waits for `earlier` (each pair once).
  void add_dependency(TaskId earlier, TaskId later);
  // Freezes the graph: successor lists in one array.
  void finalize();
  void clear();

  std::size_t size() const { return kind_.size(); }
  int kind(TaskId t) const { return kind_[t]; }
  std::int32_t cell(TaskId t) const { return cell_[t]; }
  std::span<const TaskId> successors(TaskId t) const {
    return std::span(successors_).subspan(first_successor_[t],
                                          first_successor_[t + 1] - first_successor_[t]);
  }

  // Runs every task whose kind is enabled in `active_kinds` (bit k for kind k) and whose
  // `active_cell` (if given) is set; the others complete at once. Adds each executed task's
  // time to times() (two clock reads a task) unless set_timed(false); with `timings`, also
  // records each executed task's thread and times.
  void run(std::uint32_t active_kinds, std::span<const std::uint8_t> active_cell = {},
           std::vector<TaskTiming>* timings = nullptr);

  // Graphviz dot of the graph, and a text file: thread kind cell start end (one task a line).
  void write_dot(const std::filesystem::path& file) const;
  void write_timings(const std::filesystem::path& file,
                     const std::vector<TaskTiming>& timings) const;

  // The time of the tasks of every run so far (clear() keeps it).
  const TaskTimes& times() const { return times_; }
  // Whether run() times each task for times() (the default; about 20-30 ns a task on this
  // machine, tools/benchmarks/task_graph_benchmark, docs/performance.md).
  void set_timed(bool timed) { timed_ = timed; }

 private:
  std::vector<int> kind_;
  std::vector<std::int32_t> cell_;
  std::vector<Body> body_;
  std::vector<std::pair<TaskId, TaskId>> edges_;
  std::vector<std::int32_t> first_successor_;
  std::vector<TaskId> successors_;
  std::vector<std::int32_t> predecessor_count_;
  TaskTimes times_;
  bool timed_ = true;
  std::vector<TaskTimes> thread_times_;  // run's per-thread sums, added to times_ at its end
};

}  // namespace kestrel
