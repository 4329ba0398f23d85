# Test fixtures shared by the test folders (the station's fakes): a firmware at the level of the
# acquisition's link and a camera that renders each stop's frame once.
add_library(cib_test_support STATIC fake_station_link.cc fake_camera.cc)
target_include_directories(cib_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cib_test_support PUBLIC cib_station cib_capture cib_render)
