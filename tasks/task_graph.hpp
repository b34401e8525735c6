// A task graph with explicit dependencies, run on oneTBB: each task holds a count of unfinished
// predecessors; the last predecessor to finish spawns it into a tbb::task_group. Tasks not
// active in a run (and join points without a body) pass their completion straight on, without a thread hop or a timer.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace kestrel {

using TaskId = std::int32_t;

struct TaskTiming {
  int thread = -1;
  double start = 0, end = 0;  // seconds since the start of the run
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
  // `active_cell` (if given) is set; the others complete at once. With `timings`, records each
  // executed task's thread and times.
  void run(std::uint32_t active_kinds, std::span<const std::uint8_t> active_cell = {},
           std::vector<TaskTiming>* timings = nullptr);

  // Graphviz dot of the graph, and a text file: thread kind cell start end (one task a line).
  void write_dot(const std::filesystem::path& file) const;
  void write_timings(const std::filesystem::path& file,
                     const std::vector<TaskTiming>& timings) const;

 private:
  std::vector<int> kind_;
  std::vector<std::int32_t> cell_;
  std::vector<Body> body_;
  std::vector<std::pair<TaskId, TaskId>> edges_;
  std::vector<std::int32_t> first_successor_;
  std::vector<TaskId> successors_;
  std::vector<std::int32_t> predecessor_count_;
};

}  // namespace kestrel
