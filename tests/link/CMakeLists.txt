# Tests of the host link: port selection, clock sync, the link against a fake firmware on a pty,
# and (when it is built) against the emulator cibfw-sim.
add_library(cib_fake_firmware STATIC fake_firmware.cc)
target_include_directories(cib_fake_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cib_fake_firmware PUBLIC cib_link cib_frame cib_proto_c util)

add_executable(link_port_test port_test.cc)
target_link_libraries(link_port_test PRIVATE cib_link util GTest::gtest_main)
gtest_discover_tests(link_port_test)

add_executable(link_clock_sync_test clock_sync_test.cc)
target_link_libraries(link_clock_sync_test PRIVATE cib_link GTest::gtest_main)
gtest_discover_tests(link_clock_sync_test)

add_executable(link_test link_test.cc)
target_link_libraries(link_test PRIVATE cib_fake_firmware GTest::gtest_main)
gtest_discover_tests(link_test PROPERTIES TIMEOUT 120)

# Against the emulator, when it is part of this build (the test skips itself otherwise).
add_executable(link_sim_test sim_test.cc)
target_link_libraries(link_sim_test PRIVATE cib_link GTest::gtest_main)
if(TARGET cibfw-sim)
  target_compile_definitions(link_sim_test PRIVATE CIB_FW_SIM="$<TARGET_FILE:cibfw-sim>")
  add_dependencies(link_sim_test cibfw-sim)
endif()
gtest_discover_tests(link_sim_test PROPERTIES TIMEOUT 120)

# Benchmark (measures, not a test; results in docs/benchmarks.md).
add_executable(bench_link_rtt bench_link_rtt.cc)
target_link_libraries(bench_link_rtt PRIVATE cib_fake_firmware)
if(TARGET cibfw-sim)
  target_compile_definitions(bench_link_rtt PRIVATE CIB_FW_SIM="$<TARGET_FILE:cibfw-sim>")
endif()

# Against the Cortex-M image under QEMU (skips itself when the image or QEMU is missing).
find_program(CIB_LINK_QEMU qemu-system-arm)
if(CIB_ARM_IMAGE_DIR)
  set(link_mps2_elf ${CIB_ARM_IMAGE_DIR}/firmware/ports/mps2-an385/cibfw-mps2.elf)
else()
  set(link_mps2_elf ${CMAKE_BINARY_DIR}/fw-arm/firmware/ports/mps2-an385/cibfw-mps2.elf)  # tests/firmware's sub-build
endif()
add_executable(link_qemu_test qemu_test.cc)
target_link_libraries(link_qemu_test PRIVATE cib_link GTest::gtest_main)
target_compile_definitions(link_qemu_test PRIVATE CIB_MPS2_ELF="${link_mps2_elf}")
if(CIB_LINK_QEMU)
  target_compile_definitions(link_qemu_test PRIVATE CIB_QEMU="${CIB_LINK_QEMU}")
endif()
gtest_discover_tests(link_qemu_test PROPERTIES TIMEOUT 120)
target_compile_definitions(bench_link_rtt PRIVATE CIB_MPS2_ELF="${link_mps2_elf}")
if(CIB_LINK_QEMU)
  target_compile_definitions(bench_link_rtt PRIVATE CIB_QEMU="${CIB_LINK_QEMU}")
endif()
