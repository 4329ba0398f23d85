# Tests of the ray models (host/adjust/refraction).
foreach(t surfaces_test flat_refraction_test wave_refraction_test flat_port_test interface_io_test)
  add_executable(${t} ${t}.cc)
  target_link_libraries(${t} PRIVATE cib_refraction GTest::gtest_main)
  gtest_discover_tests(${t})
endforeach()
