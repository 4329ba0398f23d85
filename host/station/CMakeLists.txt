# Station: configuration, units, the session store and the acquisition flow.
find_package(tomlplusplus CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
add_library(cib_station STATIC station_config.cc session_store.cc host_lines.cc)
target_include_directories(cib_station PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/host)
target_link_libraries(cib_station PUBLIC tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json PRIVATE PkgConfig::GPIOD)
