# cib_adjust: the adjustment engine (project I/O, circular and free blocks, Ceres solve, statistics,
# simulation of thesis Chapter 4, report plots).
find_package(Ceres REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)

add_library(cib_adjust STATIC
  project_io.cc
  observation_costs.cc
  problem_builder.cc
  datum_check.cc
  solver.cc
  statistics.cc
  result_io.cc
  simulate_heikkinen.cc
)
target_include_directories(cib_adjust PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cib_adjust PUBLIC Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json)
