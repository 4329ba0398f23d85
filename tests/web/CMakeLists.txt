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

# A real browser drives a whole emulator session from the page (about 40 s), and 50 viewers watch a
# whole session against one without viewers (about 60 s). Python from Debian (python3-selenium);
# exit 77 = skipped (no browser, no multicast on loopback), said in the output.
find_program(CIB_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(TARGET cibd AND TARGET cibfw-sim AND CIB_DEBIAN_PYTHON)
  foreach(t browser_test sse_load_test)
    add_test(NAME web.${t}
             COMMAND ${CIB_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${t}.py --cibd $<TARGET_FILE:cibd>
                     --emulator $<TARGET_FILE:cibfw-sim>)
    set_tests_properties(web.${t} PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
  endforeach()
  # Its screenshots, for a person to look at after CI (one of them is the README's).
  set_property(TEST web.browser_test APPEND PROPERTY ENVIRONMENT CIB_SCREENS=${CMAKE_BINARY_DIR}/web-screens)
  # The two tests run sessions: not at the same time as each other.
  set_tests_properties(web.browser_test web.sse_load_test PROPERTIES RESOURCE_LOCK web_sessions)
endif()
