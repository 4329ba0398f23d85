# Fixtures shared by the tests and the benchmarks (no gtest: the benchmarks link it too).
add_library(cib_test_support STATIC board_truth.cc)
target_include_directories(cib_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cib_test_support PUBLIC cib_calibrate)
