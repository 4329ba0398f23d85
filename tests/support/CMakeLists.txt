# cib_test_support: fixtures shared by the tests of several folders (written once, not per file),
# included as "support/<file>.h". Three targets of the one folder, each built when the libraries it
# needs are, so that a test links only what it uses (the sanitizer steps build the bus, not the
# adjustment):
#   cib_test_support            the bus helpers (a station key, signed commands);
#   cib_test_support_station    the station's fakes (a firmware at the level of the acquisition's
#                               link, a camera that renders each stop's frame once), libgphoto2's
#                               virtual camera (built by tools/vcamera/build.sh into build/vcamera,
#                               as tools/setup-debian.sh does), the station's camera on it, and the
#                               checks of a stored session;
#   cib_test_support_calibrate  board points against a rendered calibration's truth (board_truth.h,
#                               also linked by tools/bench/calibrate/board_bench).
add_library(cib_test_support STATIC bus_support.cc)
target_include_directories(cib_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(cib_test_support PUBLIC cib_bus GTest::gtest)
if(TARGET cib_station AND TARGET cib_render)
  add_library(cib_test_support_station STATIC fake_station_link.cc fake_camera.cc virtual_camera.cc
                                              virtual_station_camera.cc session_checks.cc)
  target_link_libraries(cib_test_support_station PUBLIC cib_test_support cib_station cib_capture cib_render)
  target_compile_definitions(cib_test_support_station PRIVATE CIB_VCAMERA_BUILD_DIR="${PROJECT_SOURCE_DIR}/build/vcamera")
endif()
if(TARGET cib_calibrate)
  add_library(cib_test_support_calibrate STATIC board_truth.cc)
  target_include_directories(cib_test_support_calibrate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_link_libraries(cib_test_support_calibrate PUBLIC cib_calibrate)
endif()
