# Tests of the image measurement (host/measure), on frames from the synthetic camera.
foreach(t circle_fit_test lsq_match_test session_measurer_test session_meta_test)
  add_executable(${t} ${t}.cc)
  target_link_libraries(${t} PRIVATE cib_measure cib_render GTest::gtest_main)
  target_compile_definitions(${t} PRIVATE CIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60)
endforeach()
