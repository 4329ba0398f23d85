# Acceptance benchmark of camera calibration (docs/benchmarks.md, "Camera calibration (issue 8)").
add_executable(cib_calibrate_bench bench_calibrate.cc)
target_link_libraries(cib_calibrate_bench PRIVATE cib_calibrate)
