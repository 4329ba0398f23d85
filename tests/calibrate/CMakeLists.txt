# Tests of camera calibration (host/calibrate) on sessions rendered by host/render/calibration_scenes.
foreach(t calibration_render_test opencv_model_test calibrate_board_test calibrate_field_test bad_data_test)
  add_executable(${t} ${t}.cc)
  target_link_libraries(${t} PRIVATE cib_calibrate GTest::gtest_main)
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
