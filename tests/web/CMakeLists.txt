# The operator's page: its interface's refusals and the live stream (C++, a stand-in daemon), and
# in .ci/run a real browser driving a whole emulator session and the 50-viewer load test (Python,
# tools/web/).
find_package(PkgConfig REQUIRED)
if(TARGET cib_web)
  add_executable(web_test web_test.cc)
  pkg_check_modules(HTTPLIB_T REQUIRED IMPORTED_TARGET cpp-httplib)
  target_link_libraries(web_test PRIVATE cib_web cib_test_support PkgConfig::HTTPLIB_T GTest::gtest_main)
  gtest_discover_tests(web_test PROPERTIES TIMEOUT 60)
endif()
