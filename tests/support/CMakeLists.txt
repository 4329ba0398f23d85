# cib_test_support: fixtures shared by the tests of several folders (written once, not per file),
# included as "support/<file>.h": the bus helpers (a station key, signed commands) and the station's
# fakes (a firmware at the level of the acquisition's link, a camera that renders each stop's frame once).
add_library(cib_test_support STATIC bus_support.cc)
target_include_directories(cib_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(cib_test_support PUBLIC cib_bus GTest::gtest)
if(TARGET cib_station AND TARGET cib_render)
  target_sources(cib_test_support PRIVATE fake_station_link.cc fake_camera.cc)
  target_link_libraries(cib_test_support PUBLIC cib_station cib_capture cib_render)
endif()
