# Tests of the LCM bridge: command range checks (no network), and the bridge over UDP multicast on
# this host (skipped, with the fix printed, when multicast has no route).
add_executable(bus_command_check_test command_check_test.cc)
target_link_libraries(bus_command_check_test PRIVATE cib_bus GTest::gtest_main)
gtest_discover_tests(bus_command_check_test)

add_executable(bus_bridge_test bridge_test.cc)
target_link_libraries(bus_bridge_test PRIVATE cib_bus cib_test_support GTest::gtest_main)
gtest_discover_tests(bus_bridge_test PROPERTIES TIMEOUT 60)

add_executable(bus_link_status_test link_status_test.cc)
target_link_libraries(bus_link_status_test PRIVATE cib_bus cib_fake_firmware GTest::gtest_main)
# lcm-gen's decode() reads its hash through an out-parameter that GCC 12 cannot follow once inlined
# into the test (-Wmaybe-uninitialized, reported here despite -isystem): not our code to fix.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")  # clang (presets asan, tsan) has no such warning
  target_compile_options(bus_link_status_test PRIVATE -Wno-maybe-uninitialized)
endif()
gtest_discover_tests(bus_link_status_test)

add_executable(bus_command_auth_test command_auth_test.cc)
target_link_libraries(bus_command_auth_test PRIVATE cib_bus GTest::gtest_main)
gtest_discover_tests(bus_command_auth_test)
