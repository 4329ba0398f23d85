# Tests of the typed project (host/project): they link cib_project alone, no Ceres, no OpenCV.
foreach(t project_io_test result_io_test restrict_test setups_test)
  add_executable(project_${t} ${t}.cc)
  target_link_libraries(project_${t} PRIVATE cib_project GTest::gtest_main)
  gtest_discover_tests(project_${t} DISCOVERY_TIMEOUT 60)
endforeach()
