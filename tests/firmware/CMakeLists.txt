# Firmware tests: unit tests of the core modules on the host (same sources as the images, on the
# emulator's machine) and scenario tests against cibfw-sim (and QEMU, when its image is built).
add_executable(fw_unit_tests
  planner_test.cc clock_config_test.cc motion_test.cc homing_test.cc trigger_test.cc block_test.cc
  safety_test.cc link_test.cc settings_test.cc scheduler_test.cc)
target_link_libraries(fw_unit_tests PRIVATE cibfw_sim GTest::gtest_main)
target_compile_definitions(fw_unit_tests PRIVATE
  CIBFW_EXAMPLE_CONF="${CMAKE_SOURCE_DIR}/firmware/ports/host/example.conf")
cib_sanitize(fw_unit_tests)
gtest_discover_tests(fw_unit_tests TEST_PREFIX "fw." DISCOVERY_TIMEOUT 30)

# The Cortex-M images for the hardware-in-the-loop tests: the cross build (preset "arm" settings)
# as a sub-build of this one, so that ctest runs the QEMU scenarios too.
find_program(CIB_QEMU_ARM qemu-system-arm)
find_program(CIB_ARM_GCC arm-none-eabi-gcc)
set(mps2_elf "")
if(CIB_ARM_IMAGE_DIR)
  # CI builds the images first (preset arm) and passes their folder.
  set(mps2_elf ${CIB_ARM_IMAGE_DIR}/firmware/ports/mps2-an385/cibfw-mps2.elf)
elseif(CIB_SANITIZE OR CIB_TSAN)
  # The sanitizer build checks the host code; the QEMU scenarios run in the normal build.
elseif(CIB_QEMU_ARM AND CIB_ARM_GCC)
  include(ExternalProject)
  ExternalProject_Add(fw_arm_images
    SOURCE_DIR ${CMAKE_SOURCE_DIR}
    BINARY_DIR ${CMAKE_BINARY_DIR}/fw-arm
    CMAKE_ARGS -G Ninja -DCMAKE_TOOLCHAIN_FILE=${CMAKE_SOURCE_DIR}/cmake/arm-none-eabi.cmake
               -DCMAKE_BUILD_TYPE=MinSizeRel -DCIB_WERROR=ON
    BUILD_COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR}/fw-arm
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    USES_TERMINAL_BUILD ON)
  set(mps2_elf ${CMAKE_BINARY_DIR}/fw-arm/firmware/ports/mps2-an385/cibfw-mps2.elf)
endif()

# The image's own check, ended through semihosting SYS_EXIT_EXTENDED: home and a 30-stop block
# inside the mps2-an385 image, exit status 0 when every stop was exposed.
if(mps2_elf)
  add_test(NAME fw.qemu.selftest
           COMMAND ${CIB_QEMU_ARM} -M mps2-an385 -display none -monitor none -serial null
                   -semihosting-config enable=on,target=native,arg=cibfw,arg=--selftest=1,arg=--gear-ratio=10,arg=--start-position=12000
                   -icount shift=0,sleep=off -kernel ${mps2_elf})
  set_tests_properties(fw.qemu.selftest PROPERTIES TIMEOUT 60)
endif()

# Scenario tests against the emulator behind a pty and the mps2-an385 image under QEMU.
add_executable(fw_scenario_tests scenario_test.cc link_client.cc)
target_link_libraries(fw_scenario_tests PRIVATE cib_frame cib_proto_c GTest::gtest_main)
target_compile_definitions(fw_scenario_tests PRIVATE CIBFW_SIM_PATH="$<TARGET_FILE:cibfw-sim>"
                                                     CIBFW_MPS2_ELF="${mps2_elf}")
add_dependencies(fw_scenario_tests cibfw-sim)
if(TARGET fw_arm_images)
  add_dependencies(fw_scenario_tests fw_arm_images)
endif()
cib_sanitize(fw_scenario_tests)
gtest_discover_tests(fw_scenario_tests TEST_PREFIX "fw." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 90)

# Benchmarks (tools/bench/firmware): measure, not test; docs/benchmarks.md has the numbers.
add_executable(fw_bench ${CMAKE_SOURCE_DIR}/tools/bench/firmware/fw_bench.cc)
target_link_libraries(fw_bench PRIVATE cibfw_sim)
target_include_directories(fw_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
