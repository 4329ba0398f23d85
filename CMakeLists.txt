# CIB Station: one CMake tree.
#  * native configuration (preset "dev", "ci", "asan"): host programs, the firmware's host port
#    (the emulator cibfw-sim), all tests;
#  * cross configuration (preset "arm", toolchain cmake/arm-none-eabi.cmake): the Cortex-M images.
cmake_minimum_required(VERSION 3.25)
project(cib_station VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(CIB_WERROR "Treat warnings as errors (CI)" OFF)
option(CIB_SANITIZE "Build the firmware core and framing tests with ASan and UBSan" OFF)
option(CIB_FUZZ "Build the libFuzzer harnesses (needs CC=clang)" OFF)
# Parts of the tree, so a part can be configured alone while another is being worked on.
option(CIB_WITH_FIRMWARE "Firmware core, the emulator and their tests" ON)
option(CIB_WITH_ADJUST "Adjustment engine" ON)
option(CIB_WITH_MEASURE "Synthetic camera and image measurement" ON)
option(CIB_WITH_STATION "Link, bus, capture, daemon and CLI" ON)
set(CIB_ARM_IMAGE_DIR "" CACHE PATH
    "Build folder of the Cortex-M images (preset arm): enables the QEMU hardware-in-the-loop tests")

add_compile_options(-Wall -Wextra)
if(CIB_WERROR)
  add_compile_options(-Werror)
endif()

# Sanitizer flags for the targets that opt in (firmware core, framing library and their tests).
set(CIB_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
# Every program that links a sanitized (or fuzz-instrumented) library needs the runtimes at link
# time, also those that do not opt in themselves (benchmarks built beside the tests).
if(CIB_SANITIZE)
  add_link_options(${CIB_SANITIZER_FLAGS})
endif()
if(CIB_FUZZ)
  add_link_options(-fsanitize=fuzzer-no-link)
endif()
function(cib_sanitize target)
  if(CIB_SANITIZE)
    target_compile_options(${target} PRIVATE ${CIB_SANITIZER_FLAGS})
    target_link_options(${target} PRIVATE ${CIB_SANITIZER_FLAGS})
  endif()
  if(CIB_FUZZ)
    # Coverage instrumentation, so that the fuzzer sees the code of these libraries.
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

add_subdirectory(proto)

if(CMAKE_CROSSCOMPILING)
  # Cortex-M images only: the firmware core plus its ports.
  add_subdirectory(firmware)
  return()
endif()

enable_testing()
find_package(GTest REQUIRED)
include(GoogleTest)

if(CIB_WITH_FIRMWARE)
  add_subdirectory(firmware)
endif()
add_subdirectory(host)
add_subdirectory(tests)
add_subdirectory(tools)
