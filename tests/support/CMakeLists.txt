# cib_test_support: fixtures shared by the tests of several folders (written once, not per file).
if(TARGET cib_bus)
  add_library(cib_test_support STATIC bus_support.cc)
  target_include_directories(cib_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_link_libraries(cib_test_support PUBLIC cib_bus GTest::gtest)
endif()
