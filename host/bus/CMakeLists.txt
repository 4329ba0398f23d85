# cib_bus: the LCM bridge of cibd (firmware messages out unchanged, host messages out, commands in),
# who may send commands (the station's key) and the range checks of bus commands.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_package(Threads REQUIRED)

find_package(OpenSSL REQUIRED)  # HMAC-SHA256 of the commands

add_library(cib_bus STATIC
  channels.cc       # channel of every message
  bus_socket.cc     # LCM instances whose sockets stay on loopback (ttl=0)
  bus_key.cc        # the station's key file
  command_auth.cc   # HMAC proof, freshness and replay check of commands
  command_check.cc  # ranges of station_command fields
  bridge.cc         # the LCM side: republish, publish, command channel
  link_status.cc)   # the link's state as a bus message
# Both "bridge.h" and "bus/bridge.h".
target_include_directories(cib_bus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(cib_bus PUBLIC cib_link cib_proto_cpp cib_codes PkgConfig::LCM Threads::Threads PRIVATE OpenSSL::Crypto)
# See host/link/CMakeLists.txt: protocol.h's comment trips -Wcomment under -Werror.
target_include_directories(cib_bus SYSTEM PUBLIC ${PROJECT_SOURCE_DIR}/proto/include)
