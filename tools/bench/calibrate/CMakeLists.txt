# Acceptance benchmark of camera calibration (docs/benchmarks.md, "Camera calibration (issue 8)").
add_executable(cib_calibrate_bench bench_calibrate.cc)
target_link_libraries(cib_calibrate_bench PRIVATE cib_calibrate)
# Field calibration: control datum against the free network, and the plumb-line alternation.
add_executable(free_network_bench free_network_bench.cc)
target_link_libraries(free_network_bench PRIVATE cib_calibrate)
# Real photographs: ours against OpenCV's own calibration (opencv_samples.sh, docs/benchmarks.md).
add_executable(opencv_compare opencv_compare.cc)
target_link_libraries(opencv_compare PRIVATE cib_calibrate)
# Rendered boards with known truth, clean and like real photographs (docs/benchmarks.md, issue 12).
add_executable(board_bench board_bench.cc)
target_link_libraries(board_bench PRIVATE cib_calibrate cib_test_support_calibrate)
