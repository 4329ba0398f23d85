# Station: configuration, units, the session store and the acquisition flow.
find_package(tomlplusplus CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
# The configuration alone (toml++ and the bus key, nothing of the station), for the documents' fuzz harness.
add_library(cib_station_config STATIC station_config.cc)
target_include_directories(cib_station_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/host)
# cib_bus for the station's bus key ([bus] key_file, station_config.h).
target_link_libraries(cib_station_config PUBLIC tomlplusplus::tomlplusplus cib_bus)
add_library(cib_station STATIC session_store.cc host_lines.cc emulator_process.cc progress.cc acquisition_phase.cc)
if(TARGET cibfw-sim)
  target_compile_definitions(cib_station PRIVATE CIB_EMULATOR_PATH="$<TARGET_FILE:cibfw-sim>")
endif()
# The mps2-an385 image `cib run --qemu` runs: the arm build CMake was told of, or the firmware tests' sub-build.
if(CIB_ARM_IMAGE_DIR)
  set(cib_qemu_image ${CIB_ARM_IMAGE_DIR}/firmware/ports/mps2-an385/cibfw-mps2.elf)
else()
  set(cib_qemu_image ${CMAKE_BINARY_DIR}/fw-arm/firmware/ports/mps2-an385/cibfw-mps2.elf)
endif()
target_compile_definitions(cib_station PRIVATE CIB_QEMU_IMAGE_PATH="${cib_qemu_image}"
  CIB_ARM_PRESET_IMAGE_PATH="${PROJECT_SOURCE_DIR}/build/arm/firmware/ports/mps2-an385/cibfw-mps2.elf")
target_include_directories(cib_station PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/host)
target_link_libraries(cib_station PUBLIC cib_station_config nlohmann_json::nlohmann_json PRIVATE PkgConfig::GPIOD)

# The acquisition flow and the online adjustment need every part of the station.
if(TARGET cib_link AND TARGET cib_bus AND TARGET cib_capture AND TARGET cib_measure AND TARGET cib_adjust AND TARGET cib_render)
  target_sources(cib_station PRIVATE session_plan.cc block_adjuster.cc configure_message.cc acquisition_link.cc acquisition.cc
                                     session_control.cc session_runner.cc session_report.cc bus_recorder.cc daemon.cc)
  target_link_libraries(cib_station PUBLIC cib_link cib_bus cib_capture cib_measure cib_adjust cib_render cib_codes)
endif()
