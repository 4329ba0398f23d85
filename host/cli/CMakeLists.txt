# `cib`, the command line, and `cibd`, the daemon.
#
# `cib` is a small dispatcher (cib_main.cc, no library at all): it looks the command up in
# commands.def and runs the program beside it that holds the command, cib-<program>, as git and
# cargo dispatch theirs. Each program links only what its commands need, so that the adjustment and
# the bus clients never load OpenCV (test cli_light_programs). A program is built when the parts it
# needs are configured; `cib --help` lists the commands whose program is there.
find_package(CLI11 CONFIG QUIET)
if(NOT CLI11_FOUND)
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
endif()

add_executable(cib cib_main.cc)
target_include_directories(cib PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# cib_program(NAME SOURCES cmd_*.cc... LIBS lib...): the executable cib-NAME holding the commands
# those sources register (commands.h). Building `cib` builds every program.
function(cib_program name)
  cmake_parse_arguments(P "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(cib-${name} program_main.cc commands.cc ${P_SOURCES})
  target_include_directories(cib-${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CLI11_INCLUDE_DIR})
  target_link_libraries(cib-${name} PRIVATE ${P_LIBS})
  add_dependencies(cib cib-${name})
endfunction()

if(TARGET cib_adjust)  # the adjustment engine: Ceres, no OpenCV
  cib_program(adjust SOURCES cmd_adjust.cc cmd_simulate.cc cmd_export.cc cmd_network.cc LIBS cib_adjust cib_refraction_sim)
endif()
if(TARGET cib_measure AND TARGET cib_calibrate)  # images: OpenCV
  cib_program(image SOURCES cmd_render.cc cmd_measure.cc cmd_calibrate.cc cmd_report.cc
              LIBS cib_render cib_measure cib_calibrate cib_plumb cib_adjust_report)
endif()
if(CIB_WITH_STATION AND TARGET cib_bus AND TARGET cib_station_config)  # clients of cibd and of a running session: LCM only
  cib_program(bus SOURCES cmd_daemon_client.cc cmd_replay.cc LIBS cib_bus cib_station_config)
endif()
if(CIB_WITH_STATION AND TARGET cib_station)  # acquisition sessions and the drive's model: everything
  cib_program(station SOURCES cmd_run.cc cmd_ports.cc cmd_drive.cc LIBS cib_station cib_link)
endif()

if(CIB_WITH_STATION AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cibd_main.cc)
  add_executable(cibd cibd_main.cc)
  target_include_directories(cibd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CLI11_INCLUDE_DIR})
  foreach(lib cib_link cib_bus cib_capture cib_station cib_web)
    if(TARGET ${lib})
      target_link_libraries(cibd PRIVATE ${lib})
    endif()
  endforeach()
endif()
