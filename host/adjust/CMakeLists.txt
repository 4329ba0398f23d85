# cib_adjust: the adjustment engine (circular and free blocks, Ceres solve, statistics,
# simulation of thesis Chapter 4); cib_adjust_report: its report and plots (cib_plot).
find_package(Ceres REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)

add_library(cib_adjust STATIC
  observation_costs.cc
  housing_costs.cc
  housing_engine.cc
  problem_builder.cc
  datum_check.cc
  inner_constraints.cc
  solver.cc
  statistics.cc
  result_io.cc
  network_statistics.cc
  simulate_network.cc
  network_merge.cc
  self_calibration.cc
  opencv_camera.cc       # OpenCV's rational model without OpenCV (COLMAP export)
  simulate_heikkinen.cc
  simulate_housing.cc
)
target_include_directories(cib_adjust PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cib_adjust PUBLIC cib_project cib_common Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json)
# Ray models through a water surface (points with "medium": "water" and an `interface`);
# host/CMakeLists.txt adds adjust/refraction before adjust.
target_link_libraries(cib_adjust PUBLIC cib_refraction)

# The report of an adjustment (text and its plots through cib_plot): its own library, so that
# `cib adjust` loads neither PLplot nor OpenCV.
add_library(cib_adjust_report STATIC report.cc report_plots.cc)
target_link_libraries(cib_adjust_report PUBLIC cib_adjust cib_plot)

# Speed benchmark (tools/bench/adjust, docs/benchmarks.md).
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/bench/adjust/CMakeLists.txt)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/bench/adjust ${CMAKE_BINARY_DIR}/tools/bench/adjust)
endif()
