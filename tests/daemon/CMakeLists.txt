# Tests of the daemon `cibd`, its clients and `cib export` / `cib replay` / `cib ports`: they run the
# real programs (the CLI edge is what they check).
if(TARGET cib AND TARGET cib_adjust)
  add_executable(export_test export_test.cc)
  target_link_libraries(export_test PRIVATE cib_adjust GTest::gtest_main)
  target_compile_definitions(export_test PRIVATE CIB_CLI_PATH="$<TARGET_FILE:cib>")
  add_dependencies(export_test cib)
  gtest_discover_tests(export_test)
endif()
