# cib_web: the operator's page served by cibd (cpp-httplib from Debian's libcpp-httplib-dev, which
# ships it compiled, with TLS and compression: its pkg-config flags keep our view of its types the
# same), the live stream fed from the LCM bus, who may do what, and the sessions' downloads. The page's assets live in assets/; the charting library
# is Debian's libjs-dygraphs, served from /usr/share/javascript/dygraphs.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)  # CRYPTO_memcmp for the token

add_library(cib_web STATIC
  session_files.cc  # which file a download may name
  event_hub.cc      # the live stream's fan-out to the viewers
  web_auth.cc       # the token, the Host check
  web_server.cc)    # the routes
target_include_directories(cib_web PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/host)
target_compile_definitions(cib_web PRIVATE CIB_WEB_ASSETS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/assets")
target_link_libraries(cib_web PUBLIC cib_station cib_bus nlohmann_json::nlohmann_json PRIVATE PkgConfig::HTTPLIB OpenSSL::Crypto)
