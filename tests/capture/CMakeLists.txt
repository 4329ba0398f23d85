add_executable(frame_pairer_test frame_pairer_test.cc)
target_link_libraries(frame_pairer_test PRIVATE cib_capture GTest::gtest_main)
gtest_discover_tests(frame_pairer_test)

add_executable(camera_source_test camera_source_test.cc)
target_link_libraries(camera_source_test PRIVATE cib_capture GTest::gtest_main)
if(TARGET cib_render)
  target_compile_definitions(camera_source_test PRIVATE CIB_HAVE_RENDER=1)
endif()
gtest_discover_tests(camera_source_test)

# The gphoto2 source against libgphoto2's virtual camera (tests/support; skipped, saying why, when
# tools/vcamera/build.sh has not built it).
if(TARGET cib_test_support_station)
  add_executable(gphoto2_camera_test gphoto2_camera_test.cc)
  target_link_libraries(gphoto2_camera_test PRIVATE cib_test_support_station GTest::gtest_main)
  gtest_discover_tests(gphoto2_camera_test PROPERTIES TIMEOUT 120)
endif()
