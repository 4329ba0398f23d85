# cib_test_support: fixtures shared by the tests of several folders (written once, not per file),
# included as "support/<file>.h": the bus helpers (a station key, signed commands), the station's
# fakes (a firmware at the level of the acquisition's link, a camera that renders each stop's frame
# once), libgphoto2's virtual camera (built by tools/vcamera/build.sh into build/vcamera of the
# source tree, as tools/setup-debian.sh does) and the station's camera on it, and the checks of a
# stored session.
add_library(cib_test_support STATIC bus_support.cc)
target_include_directories(cib_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/.. ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cib_test_support PUBLIC cib_bus GTest::gtest)
if(TARGET cib_station AND TARGET cib_render)
  target_sources(cib_test_support PRIVATE fake_station_link.cc fake_camera.cc virtual_camera.cc virtual_station_camera.cc
                                          session_checks.cc)
  target_link_libraries(cib_test_support PUBLIC cib_station cib_capture cib_render)
  target_compile_definitions(cib_test_support PRIVATE CIB_VCAMERA_BUILD_DIR="${PROJECT_SOURCE_DIR}/build/vcamera")
endif()
