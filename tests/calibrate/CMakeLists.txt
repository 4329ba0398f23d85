# Tests of camera calibration (host/calibrate) on sessions rendered by host/render/calibration_scenes.
foreach(t calibration_render_test opencv_model_test calibrate_board_test calibrate_field_test bad_data_test
          calibrate_free_network_test field_with_plumb_test
          corner_fit_test board_patterns_test real_photographs_test)
  add_executable(${t} ${t}.cc)
  target_link_libraries(${t} PRIVATE cib_calibrate cib_test_support_calibrate GTest::gtest_main)
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
if(TARGET cib)
  add_executable(calibrate_cli_test cli_test.cc)
  target_link_libraries(calibrate_cli_test PRIVATE cib_calibrate GTest::gtest_main)
  target_compile_definitions(calibrate_cli_test PRIVATE CIB_EXE="$<TARGET_FILE:cib>")
  add_dependencies(calibrate_cli_test cib)
  gtest_discover_tests(calibrate_cli_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()
