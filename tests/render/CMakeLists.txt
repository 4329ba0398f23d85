# Tests of the synthetic camera (host/render).
foreach(t scene_io_test frame_renderer_test imaging_effects_test)
  add_executable(${t} ${t}.cc)
  target_link_libraries(${t} PRIVATE cib_render GTest::gtest_main)
  gtest_discover_tests(${t})
endforeach()
