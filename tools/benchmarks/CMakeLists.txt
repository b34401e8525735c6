# Google Benchmark programs. Speed is measured here (and by tools/bench), never by a test.
add_executable(task_graph_benchmark task_graph_benchmark.cpp)
target_link_libraries(task_graph_benchmark PRIVATE kestrel_tasks benchmark::benchmark)
# Gravity: force accuracy against cost, and scaling with N (tools/gravity_accuracy).
add_executable(gravity_accuracy gravity_accuracy.cpp)
target_link_libraries(gravity_accuracy PRIVATE kestrel_tasks)
