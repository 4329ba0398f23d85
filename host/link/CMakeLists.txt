# cib_link: the host side of the serial link. Serial backends (termios for ptys, libserialport for USB
# ports), port listing and selection, the reliable channel on the framing library, clock sync.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)
find_package(Threads REQUIRED)

add_library(cib_link STATIC
  termios_port.cc        # pseudo-terminals (emulator, QEMU)
  serialport_port.cc     # USB serial ports through libserialport
  port_list.cc           # ports from sysfs, without opening any
  open_port.cc           # choose the station's port, refuse the others
  link_messages.cc       # the host's table of link types and fingerprints
  clock_sync.cc          # MCU time -> host time
  code_text.cc           # the text of a code from codes.def
  link.cc)               # the reliable channel and its I/O thread
# Both "link.h" and "link/link.h" (as the other host parts write it).
target_include_directories(cib_link PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(cib_link PUBLIC cib_frame cib_codes cib_proto_cpp Threads::Threads
                               PRIVATE PkgConfig::LIBSERIALPORT)
# proto/include/cib/protocol.h has "proto/*.lcm" in a comment (-Wcomment under -Werror): included as a
# system directory here until it is fixed in proto/ (-isystem wins over the -I of cib_codes_enum).
target_include_directories(cib_link SYSTEM PUBLIC ${PROJECT_SOURCE_DIR}/proto/include)
