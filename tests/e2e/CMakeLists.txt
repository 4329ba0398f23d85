# End-to-end sessions against the firmware emulator (needs the firmware's host port).
if(TARGET cibfw-sim AND TARGET cib)
  add_executable(station_session_test station_session_test.cc)
  target_link_libraries(station_session_test PRIVATE cib_station GTest::gtest_main)
  target_compile_definitions(station_session_test PRIVATE
    CIB_EMULATOR_PATH="$<TARGET_FILE:cibfw-sim>" CIB_CLI_PATH="$<TARGET_FILE:cib>")
  add_dependencies(station_session_test cibfw-sim cib)
  # The sessions are long (tens of seconds each): one ctest entry per case, run in parallel.
  gtest_discover_tests(station_session_test PROPERTIES TIMEOUT 600)
endif()
