# Acceptance benchmark of camera calibration (docs/benchmarks.md, "Camera calibration (issue 8)").
add_executable(cib_calibrate_bench bench_calibrate.cc)
target_link_libraries(cib_calibrate_bench PRIVATE cib_calibrate)
# Field calibration: control datum against the free network, and the plumb-line alternation.
add_executable(free_network_bench free_network_bench.cc)
target_link_libraries(free_network_bench PRIVATE cib_calibrate)
