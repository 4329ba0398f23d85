add_executable(station_config_test station_config_test.cc)
target_link_libraries(station_config_test PRIVATE cib_station GTest::gtest_main)
gtest_discover_tests(station_config_test)

add_executable(session_store_test session_store_test.cc)
target_link_libraries(session_store_test PRIVATE cib_station GTest::gtest_main)
gtest_discover_tests(session_store_test)

add_executable(host_lines_test host_lines_test.cc)
target_link_libraries(host_lines_test PRIVATE cib_station GTest::gtest_main)
gtest_discover_tests(host_lines_test)

if(TARGET cib_link AND TARGET cib_bus AND TARGET cib_capture AND TARGET cib_measure AND TARGET cib_adjust AND TARGET cib_render)
  add_executable(configure_message_test configure_message_test.cc)
  target_link_libraries(configure_message_test PRIVATE cib_station GTest::gtest_main)
  gtest_discover_tests(configure_message_test)

  add_executable(session_control_test session_control_test.cc)
  target_link_libraries(session_control_test PRIVATE cib_station GTest::gtest_main)
  gtest_discover_tests(session_control_test)

  # The acquisition flow against the fakes of tests/support.
  add_executable(acquisition_test acquisition_test.cc)
  target_link_libraries(acquisition_test PRIVATE cib_test_support_station GTest::gtest_main)
  gtest_discover_tests(acquisition_test PROPERTIES TIMEOUT 120)
endif()

if(TARGET cib_adjust)
  add_executable(block_adjuster_test block_adjuster_test.cc)
  target_link_libraries(block_adjuster_test PRIVATE cib_station GTest::gtest_main)
  gtest_discover_tests(block_adjuster_test)
endif()

add_executable(progress_test progress_test.cc)
target_link_libraries(progress_test PRIVATE cib_station GTest::gtest_main)
gtest_discover_tests(progress_test)
