# Tests of the adjustment engine (host/adjust).
foreach(t residuals_test jacobian_test statistics_test adjustment_test refraction_adjust_test
          housing_adjust_test
          self_calibration_test datum_gauge_test inner_constraints_test network_test)
  add_executable(adjust_${t} ${t}.cc)
  target_link_libraries(adjust_${t} PRIVATE cib_adjust GTest::gtest_main)
  gtest_discover_tests(adjust_${t} DISCOVERY_TIMEOUT 60)
endforeach()
target_link_libraries(adjust_adjustment_test PRIVATE cib_adjust_report)  # the report's text
if(TARGET cib)
  add_executable(adjust_cli_test cli_test.cc)
  target_link_libraries(adjust_cli_test PRIVATE cib_adjust GTest::gtest_main)
  target_compile_definitions(adjust_cli_test PRIVATE CIB_EXE="$<TARGET_FILE:cib>")
  add_dependencies(adjust_cli_test cib)
  gtest_discover_tests(adjust_cli_test DISCOVERY_TIMEOUT 60)
  add_executable(adjust_network_merge_test network_merge_test.cc)
  target_link_libraries(adjust_network_merge_test PRIVATE cib_adjust GTest::gtest_main)
  target_compile_definitions(adjust_network_merge_test PRIVATE CIB_EXE="$<TARGET_FILE:cib>")
  add_dependencies(adjust_network_merge_test cib)
  gtest_discover_tests(adjust_network_merge_test DISCOVERY_TIMEOUT 60)
endif()
