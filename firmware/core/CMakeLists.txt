# The portable core (C99): one library per port build, compiled from the same sources everywhere.
# The port sets CIB_TIMER_HZ (and CIB_HAVE_SCURVE if it links the S-curve planner) through
# cib_fw_core_options, and implements the HAL of board/ (gpio.h, timer.h, uart.h, irq.h).
set(CIB_FW_CORE_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/block.c
  ${CMAKE_CURRENT_SOURCE_DIR}/clock.c
  ${CMAKE_CURRENT_SOURCE_DIR}/commands.c
  ${CMAKE_CURRENT_SOURCE_DIR}/config.c
  ${CMAKE_CURRENT_SOURCE_DIR}/core.c
  ${CMAKE_CURRENT_SOURCE_DIR}/events.c
  ${CMAKE_CURRENT_SOURCE_DIR}/homing.c
  ${CMAKE_CURRENT_SOURCE_DIR}/link.c
  ${CMAKE_CURRENT_SOURCE_DIR}/motion.c
  ${CMAKE_CURRENT_SOURCE_DIR}/planner.c
  ${CMAKE_CURRENT_SOURCE_DIR}/planner_scurve.c
  ${CMAKE_CURRENT_SOURCE_DIR}/safety.c
  ${CMAKE_CURRENT_SOURCE_DIR}/scheduler.c
  ${CMAKE_CURRENT_SOURCE_DIR}/stepper.c
  ${CMAKE_CURRENT_SOURCE_DIR}/trigger.c
  CACHE INTERNAL "firmware core sources")

# git commit the image is built from (identify_reply.build_id: first 15 hex digits).
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE cib_git_head OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT cib_git_head)
  set(cib_git_head 000000000000000)
endif()
string(SUBSTRING "${cib_git_head}" 0 15 cib_build_id)
set(CIB_FW_BUILD_ID "0x${cib_build_id}" CACHE INTERNAL "")

# cib_fw_core(<name> <timer_hz> <scurve ON/OFF>): a static library of the core for one port.
function(cib_fw_core name timer_hz scurve)
  add_library(${name} STATIC ${CIB_FW_CORE_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR}/firmware/core)
  target_compile_definitions(${name} PUBLIC CIB_TIMER_HZ=${timer_hz} PRIVATE CIB_BUILD_ID=${CIB_FW_BUILD_ID})
  if(scurve)
    target_compile_definitions(${name} PUBLIC CIB_HAVE_SCURVE=1)
  endif()
  set_target_properties(${name} PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
  # -Wno-comment: proto/include/cib/protocol.h has "/*" inside its first comment (not ours to edit).
  target_compile_options(${name} PRIVATE -ffunction-sections -fdata-sections -Wno-comment)
  target_link_libraries(${name} PUBLIC cib_frame cib_proto_c cib_codes_enum)
  cib_sanitize(${name})
endfunction()
