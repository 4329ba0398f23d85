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
option(CIB_SANITIZE "Build everything with ASan and UBSan (preset asan)" OFF)
option(CIB_TSAN "Build everything with ThreadSanitizer (preset tsan)" OFF)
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

# Sanitizers: every target of the build (the host's parsers, the adjustment, the measurement, the
# threaded link, bus and daemon, the firmware core and the framing library) and every program that
# links them.
set(CIB_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
if(CIB_SANITIZE AND CIB_TSAN)
  message(FATAL_ERROR "CIB_SANITIZE (ASan) and CIB_TSAN cannot be combined: use the presets asan and tsan")
endif()
if(CIB_SANITIZE)
  add_compile_options(${CIB_SANITIZER_FLAGS})
  add_link_options(${CIB_SANITIZER_FLAGS})
endif()
if(CIB_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(CIB_FUZZ)
  add_link_options(-fsanitize=fuzzer-no-link)
endif()
# Coverage instrumentation for the libraries the fuzz harnesses reach.
function(cib_sanitize target)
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
