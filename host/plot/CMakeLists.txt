# cib_plot: report figures drawn by PLplot (Debian libplplot-dev, plplot-driver-cairo) as PNG, SVG
# and PDF. No other part of the station is needed: anything may link it (plot.h has the contract).
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
find_package(Threads REQUIRED)

add_library(cib_plot STATIC plot.cc)
# Both "plot.h" and "plot/plot.h".
target_include_directories(cib_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(cib_plot PRIVATE PkgConfig::PLPLOT PUBLIC Threads::Threads)
