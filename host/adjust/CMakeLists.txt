# cib_adjust: the adjustment engine (circular and free blocks, Ceres solve, statistics,
# simulation of thesis Chapter 4); cib_adjust_report: its report and plots.
find_package(Ceres REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)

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
  simulate_heikkinen.cc
  simulate_housing.cc
)
target_include_directories(cib_adjust PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cib_adjust PUBLIC cib_project Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json)
# Ray models through a water surface (points with "medium": "water" and an `interface`);
# host/CMakeLists.txt adds adjust/refraction before adjust.
target_link_libraries(cib_adjust PUBLIC cib_refraction)

# The report of an adjustment (text and PNG plots): its own library, so that only `cib report` and
# the benchmarks' plots load OpenCV, never `cib adjust`.
add_library(cib_adjust_report STATIC report.cc)
target_link_libraries(cib_adjust_report PUBLIC cib_adjust)
if(OpenCV_FOUND)  # report plots (PNG); without OpenCV the report is text only
  target_compile_definitions(cib_adjust_report PRIVATE CIB_HAVE_OPENCV)
  target_include_directories(cib_adjust_report PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(cib_adjust_report PRIVATE ${OpenCV_LIBS})
endif()

# Speed benchmark (tools/bench/adjust, docs/benchmarks.md).
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/bench/adjust/CMakeLists.txt)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/bench/adjust ${CMAKE_BINARY_DIR}/tools/bench/adjust)
endif()
