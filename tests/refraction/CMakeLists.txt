# Tests of the ray models (host/adjust/refraction).
foreach(t surfaces_test flat_refraction_test wave_refraction_test flat_port_test interface_io_test okamoto_scenario_test tank_reference_test)
  add_executable(${t} ${t}.cc)
  target_link_libraries(${t} PRIVATE cib_refraction GTest::gtest_main)
  gtest_discover_tests(${t})
endforeach()
# The Okamoto project must also be readable by the engine's parser, when the engine is built.
# The simulations through the engine (cib_refraction_sim) and the engine's refraction paths.
if(TARGET cib_adjust)
  target_link_libraries(okamoto_scenario_test PRIVATE cib_adjust cib_refraction_sim)
  target_compile_definitions(okamoto_scenario_test PRIVATE CIB_HAVE_ADJUST=1)
  add_executable(refraction_engine_test refraction_engine_test.cc)
  target_link_libraries(refraction_engine_test PRIVATE cib_refraction_sim GTest::gtest_main)
  gtest_discover_tests(refraction_engine_test DISCOVERY_TIMEOUT 60)
endif()
if(TARGET cib AND TARGET cib_adjust)
  add_executable(refraction_cli_test refraction_cli_test.cc)
  target_link_libraries(refraction_cli_test PRIVATE cib_refraction GTest::gtest_main)  # for its JSON reader
  target_compile_definitions(refraction_cli_test PRIVATE CIB_EXE="$<TARGET_FILE:cib>")
  add_dependencies(refraction_cli_test cib)
  gtest_discover_tests(refraction_cli_test DISCOVERY_TIMEOUT 60)
endif()
