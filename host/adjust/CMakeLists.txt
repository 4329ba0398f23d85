# cib_adjust: the adjustment engine (project I/O, circular and free blocks, Ceres solve, statistics,
# simulation of thesis Chapter 4, report and its plots through cib_plot).
find_package(Ceres REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)

add_library(cib_adjust STATIC
  project_io.cc
  observation_costs.cc
  housing_costs.cc
  housing_engine.cc
  problem_builder.cc
  datum_check.cc
  inner_constraints.cc
  solver.cc
  statistics.cc
  result_io.cc
  self_calibration.cc
  simulate_heikkinen.cc
  simulate_housing.cc
  report.cc
  report_plots.cc
)
target_include_directories(cib_adjust PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cib_adjust PUBLIC Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json cib_plot)
# Ray models through a water surface (points with "medium": "water" and an `interface`);
# host/CMakeLists.txt adds adjust/refraction before adjust.
target_link_libraries(cib_adjust PUBLIC cib_refraction)

# Speed benchmark (tools/bench/adjust, docs/benchmarks.md).
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/bench/adjust/CMakeLists.txt)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/bench/adjust ${CMAKE_BINARY_DIR}/tools/bench/adjust)
endif()
