# End-to-end sessions against the firmware emulator (needs the firmware's host port).
if(TARGET cibfw-sim AND TARGET cib)
  add_executable(station_session_test station_session_test.cc)
  target_link_libraries(station_session_test PRIVATE cib_station cib_test_support_station GTest::gtest_main)
  target_compile_definitions(station_session_test PRIVATE
    CIB_EMULATOR_PATH="$<TARGET_FILE:cibfw-sim>" CIB_CLI_PATH="$<TARGET_FILE:cib>")
  add_dependencies(station_session_test cibfw-sim cib)
  # The QEMU case: the arm build's image (CIB_ARM_IMAGE_DIR) or the firmware tests' sub-build.
  find_program(CIB_E2E_QEMU qemu-system-arm)
  if(CIB_ARM_IMAGE_DIR)
    set(e2e_image ${CIB_ARM_IMAGE_DIR}/firmware/ports/mps2-an385/cibfw-mps2.elf)
  else()
    set(e2e_image ${CMAKE_BINARY_DIR}/fw-arm/firmware/ports/mps2-an385/cibfw-mps2.elf)
  endif()
  if(NOT CIB_E2E_QEMU)
    set(CIB_E2E_QEMU "")
  endif()
  target_compile_definitions(station_session_test PRIVATE CIB_QEMU_PATH="${CIB_E2E_QEMU}" CIB_QEMU_IMAGE="${e2e_image}")
  # The sessions are long (tens of seconds each): one ctest entry per case, run in parallel.
  gtest_discover_tests(station_session_test PROPERTIES TIMEOUT 600)
endif()

# Issue 16: the drive learned from two emulator sessions and applied in a third (one ctest entry:
# the four tests share the sessions their suite runs once, about 3 minutes).
if(TARGET cibfw-sim AND TARGET cib_station)
  add_executable(drive_learning_test drive_learning_test.cc)
  target_link_libraries(drive_learning_test PRIVATE cib_station GTest::gtest_main)
  target_compile_definitions(drive_learning_test PRIVATE CIB_EMULATOR_PATH="$<TARGET_FILE:cibfw-sim>")
  add_dependencies(drive_learning_test cibfw-sim)
  add_test(NAME DriveLearningE2e COMMAND drive_learning_test)
  set_tests_properties(DriveLearningE2e PROPERTIES TIMEOUT 1200)
endif()
# Sessions through libgphoto2's virtual camera (tests/support; skipped, saying why, when
# tools/vcamera/build.sh has not built it).
if(TARGET cibfw-sim)
  add_executable(gphoto2_session_test gphoto2_session_test.cc)
  target_link_libraries(gphoto2_session_test PRIVATE cib_test_support_station GTest::gtest_main)
  target_compile_definitions(gphoto2_session_test PRIVATE CIB_EMULATOR_PATH="$<TARGET_FILE:cibfw-sim>")
  add_dependencies(gphoto2_session_test cibfw-sim)
  gtest_discover_tests(gphoto2_session_test PROPERTIES TIMEOUT 600)
endif()
