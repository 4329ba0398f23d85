# Tests of the daemon `cibd`, its clients and `cib export` / `cib replay` / `cib ports`: they run the
# real programs (the CLI edge is what they check).
if(TARGET cib AND TARGET cib_adjust)
  add_executable(export_test export_test.cc)
  target_link_libraries(export_test PRIVATE cib_adjust GTest::gtest_main)
  target_compile_definitions(export_test PRIVATE CIB_CLI_PATH="$<TARGET_FILE:cib>" CIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(export_test cib)
  gtest_discover_tests(export_test)
endif()

if(TARGET cib AND TARGET cib_link)
  add_executable(ports_test ports_test.cc)
  target_link_libraries(ports_test PRIVATE GTest::gtest_main)
  target_compile_definitions(ports_test PRIVATE CIB_CLI_PATH="$<TARGET_FILE:cib>")
  add_dependencies(ports_test cib)
  if(TARGET cib_test_support_station)  # the cameras `cib ports` lists: libgphoto2's virtual camera
    target_link_libraries(ports_test PRIVATE cib_test_support_station)
    target_compile_definitions(ports_test PRIVATE CIB_PORTS_VIRTUAL_CAMERA=1)
  endif()
  gtest_discover_tests(ports_test)
endif()

# cibd against the emulator over loopback multicast (skipped with a message when it does not loop back).
if(TARGET cibd AND TARGET cib AND TARGET cibfw-sim)
  add_executable(daemon_test daemon_test.cc)
  find_package(nlohmann_json CONFIG REQUIRED)
  target_link_libraries(daemon_test PRIVATE GTest::gtest_main cib_bus cib_test_support nlohmann_json::nlohmann_json)
  target_compile_definitions(daemon_test PRIVATE CIBD_PATH="$<TARGET_FILE:cibd>" CIB_CLI_PATH="$<TARGET_FILE:cib>"
                                                 CIB_EMULATOR_PATH="$<TARGET_FILE:cibfw-sim>"
                                                 CIB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(daemon_test cibd cib cibfw-sim)
  gtest_discover_tests(daemon_test PROPERTIES TIMEOUT 300)
endif()
