# cib_test_support: fixtures shared by the tests of several folders (written once, not per file),
# included as "support/<file>.h": the bus helpers (a station key, signed commands), the station's
# fakes (a firmware at the level of the acquisition's link, a camera that renders each stop's frame
# once), and board points against a rendered calibration's truth (board_truth.h, also linked by
# tools/bench/calibrate/board_bench). Each part is built when the libraries it needs are.
add_library(cib_test_support STATIC)
target_include_directories(cib_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
if(TARGET cib_bus)
  target_sources(cib_test_support PRIVATE bus_support.cc)
  target_link_libraries(cib_test_support PUBLIC cib_bus GTest::gtest)
endif()
if(TARGET cib_station AND TARGET cib_render)
  target_sources(cib_test_support PRIVATE fake_station_link.cc fake_camera.cc)
  target_link_libraries(cib_test_support PUBLIC cib_station cib_capture cib_render)
endif()
if(TARGET cib_calibrate)
  target_sources(cib_test_support PRIVATE board_truth.cc)
  target_link_libraries(cib_test_support PUBLIC cib_calibrate)
endif()
