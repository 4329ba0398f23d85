# Benchmarks of the adjustment engine (docs/benchmarks.md).
add_executable(bench_adjust ${CMAKE_CURRENT_LIST_DIR}/bench_adjust.cc)
target_link_libraries(bench_adjust PRIVATE cib_adjust)
