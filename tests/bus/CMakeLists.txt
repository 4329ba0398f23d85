# Tests of the LCM bridge: command range checks (no network), and the bridge over UDP multicast on
# this host (skipped, with the fix printed, when multicast has no route).
add_executable(bus_command_check_test command_check_test.cc)
target_link_libraries(bus_command_check_test PRIVATE cib_bus GTest::gtest_main)
gtest_discover_tests(bus_command_check_test)

add_executable(bus_bridge_test bridge_test.cc)
target_link_libraries(bus_bridge_test PRIVATE cib_bus GTest::gtest_main)
gtest_discover_tests(bus_bridge_test PROPERTIES TIMEOUT 60)
