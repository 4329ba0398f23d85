# Benchmarks of the adjustment engine (docs/benchmarks.md).
add_executable(bench_adjust ${CMAKE_CURRENT_LIST_DIR}/bench_adjust.cc)
target_link_libraries(bench_adjust PRIVATE cib_adjust_report)
# Slowdown of a whole adjustment with a flat-port housing (issue 7).
add_executable(bench_housing ${CMAKE_CURRENT_LIST_DIR}/bench_housing.cc)
target_link_libraries(bench_housing PRIVATE cib_adjust)
