# Tests of the plumb-line calibration (host/calibrate/plumb), on images of its own renderer.
foreach(t plumb_line_condition_test plumb_measure_test plumb_adjust_test plumb_alternate_test plumb_command_test
       plumb_report_test)
  add_executable(${t} ${t}.cc)
  target_link_libraries(${t} PRIVATE cib_plumb GTest::gtest_main)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60)
endforeach()
