# The protocol, described once: LCM types (*.lcm), the list of codes (codes.def) and the framing
# library (frame/). Code is generated at build time into the build folder from the explicit lists
# link_types.txt (serial link, fixed-size, C and C++) and bus_types.txt (host bus, C++ only).

find_program(LCM_GEN lcm-gen REQUIRED)

function(cib_read_type_list file out)
  file(STRINGS ${file} lines REGEX "^[a-z_0-9]+$")
  set(${out} ${lines} PARENT_SCOPE)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
endfunction()
cib_read_type_list(${CMAKE_CURRENT_SOURCE_DIR}/link_types.txt CIB_LINK_TYPES)
cib_read_type_list(${CMAKE_CURRENT_SOURCE_DIR}/bus_types.txt CIB_BUS_TYPES)
set(CIB_LINK_TYPES ${CIB_LINK_TYPES} PARENT_SCOPE)

set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(link_lcm "")
set(link_c "")
set(link_h "")
foreach(t IN LISTS CIB_LINK_TYPES)
  list(APPEND link_lcm ${CMAKE_CURRENT_SOURCE_DIR}/${t}.lcm)
  list(APPEND link_c ${gen}/c/cib_${t}.c)
  list(APPEND link_h ${gen}/c/cib_${t}.h)
endforeach()
set(all_lcm ${link_lcm})
set(all_hpp "")
foreach(t IN LISTS CIB_LINK_TYPES CIB_BUS_TYPES)
  list(APPEND all_hpp ${gen}/cpp/cib/${t}.hpp)
endforeach()
foreach(t IN LISTS CIB_BUS_TYPES)
  list(APPEND all_lcm ${CMAKE_CURRENT_SOURCE_DIR}/${t}.lcm)
endforeach()

# X-macro list of the link types in their fixed order, for dispatch tables and the handshake.
set(list_h ${gen}/c/cib_link_types.h)
set(body "")
foreach(t IN LISTS CIB_LINK_TYPES)
  string(APPEND body "  X(${t}) \\\n")
endforeach()
list(LENGTH CIB_LINK_TYPES n_link)
file(CONFIGURE OUTPUT ${list_h} CONTENT
"/* Generated from proto/link_types.txt: do not edit. */
#ifndef CIB_LINK_TYPES_H
#define CIB_LINK_TYPES_H
/* Number of link types (entries of identify_reply.type_fingerprints in use). */
#define CIB_N_LINK_TYPES ${n_link}
/* CIB_LINK_TYPES(X) expands X(name) for every link type, in the order of link_types.txt. */
#define CIB_LINK_TYPES(X) \\
${body}
#endif
" @ONLY)

add_custom_command(
  OUTPUT ${link_c} ${link_h}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/c
  COMMAND ${LCM_GEN} -c --c-no-pubsub --c-cpath ${gen}/c --c-hpath ${gen}/c ${link_lcm}
  DEPENDS ${link_lcm}
  COMMENT "lcm-gen: C for the link types"
  VERBATIM)
add_custom_command(
  OUTPUT ${all_hpp}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/cpp
  COMMAND ${LCM_GEN} -x --cpp-std c++11 --cpp-hpath ${gen}/cpp ${all_lcm}
  DEPENDS ${all_lcm}
  COMMENT "lcm-gen: C++ for all types"
  VERBATIM)
add_custom_target(cib_proto_generate DEPENDS ${link_c} ${link_h} ${all_hpp})

# lcm_coretypes.h is header-only; the cross build gets a copy so it never sees the host's /usr/include.
find_path(LCM_CORETYPES_DIR lcm/lcm_coretypes.h PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
file(COPY ${LCM_CORETYPES_DIR}/lcm/lcm_coretypes.h DESTINATION ${gen}/lcm_include/lcm)

# C encode/decode of the link types: linked by the firmware (no allocation: fixed-size fields) and
# by the host tests that compare C and C++ encodings.
add_library(cib_proto_c STATIC ${link_c})
target_include_directories(cib_proto_c PUBLIC ${gen}/c ${gen}/lcm_include
                                              ${CMAKE_CURRENT_SOURCE_DIR}/include)
# lcm-gen output is not ours to fix: keep its warnings out of -Werror.
target_compile_options(cib_proto_c PRIVATE -w -ffunction-sections -fdata-sections)
cib_sanitize(cib_proto_c)

# Codes enum (header only) for the firmware; names and messages for the host.
add_library(cib_codes_enum INTERFACE)
target_include_directories(cib_codes_enum INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_subdirectory(frame)

if(CMAKE_CROSSCOMPILING)
  return()
endif()

add_library(cib_codes STATIC codes.c)
target_link_libraries(cib_codes PUBLIC cib_codes_enum)

# C++ types (header only) for the host.
add_library(cib_proto_cpp INTERFACE)
add_dependencies(cib_proto_cpp cib_proto_generate)
# SYSTEM: warnings in generated code are not ours to fix.
target_include_directories(cib_proto_cpp SYSTEM INTERFACE ${gen}/cpp ${gen}/c ${gen}/lcm_include)
target_include_directories(cib_proto_cpp INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

# cib-codes: prints the code list (docs/codes.csv is its --csv output).
add_executable(cib-codes codes_main.c)
target_link_libraries(cib-codes PRIVATE cib_codes)
