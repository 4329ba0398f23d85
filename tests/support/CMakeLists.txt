# Test fixtures shared by the test folders: a firmware at the level of the acquisition's link, a
# camera that renders each stop's frame once, libgphoto2's virtual camera (built by
# tools/vcamera/build.sh into build/vcamera of the source tree, as tools/setup-debian.sh does) and
# the station's camera on it, and the checks of a stored session.
add_library(cib_test_support STATIC fake_station_link.cc fake_camera.cc virtual_camera.cc virtual_station_camera.cc
                                   session_checks.cc)
target_include_directories(cib_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cib_test_support PUBLIC cib_station cib_capture cib_render GTest::gtest)
target_compile_definitions(cib_test_support PRIVATE CIB_VCAMERA_BUILD_DIR="${PROJECT_SOURCE_DIR}/build/vcamera")
