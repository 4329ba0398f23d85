# Firmware tests: unit tests of the core modules on the host (same sources as the images, on the
# emulator's machine) and scenario tests against cibfw-sim (and QEMU, when its image is built).
add_executable(fw_unit_tests
  planner_test.cc clock_config_test.cc motion_test.cc homing_test.cc trigger_test.cc block_test.cc
  safety_test.cc link_test.cc)
target_link_libraries(fw_unit_tests PRIVATE cibfw_sim GTest::gtest_main)
cib_sanitize(fw_unit_tests)
gtest_discover_tests(fw_unit_tests TEST_PREFIX "fw." DISCOVERY_TIMEOUT 30)

# Scenario tests against the emulator binary behind a pty.
add_executable(fw_scenario_sim_tests scenario_sim_test.cc link_client.cc)
target_link_libraries(fw_scenario_sim_tests PRIVATE cib_frame cib_proto_c GTest::gtest_main)
target_compile_definitions(fw_scenario_sim_tests PRIVATE CIBFW_SIM_PATH="$<TARGET_FILE:cibfw-sim>")
add_dependencies(fw_scenario_sim_tests cibfw-sim)
cib_sanitize(fw_scenario_sim_tests)
gtest_discover_tests(fw_scenario_sim_tests TEST_PREFIX "fw.sim." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
