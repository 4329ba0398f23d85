# cib_calibrate: camera calibration in the adjustment's own camera model (issue 8): ChArUco board
# and 3D test field photographs -> detection -> data checks -> self-calibrating free-block
# adjustment (host/adjust) -> camera.json with covariance and correlations, report and plots.
# The plumb-line method (plumb_*.cc) is added by its own part.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)
find_package(nlohmann_json REQUIRED)

add_library(cib_calibrate
  calibration_folder.cc
  board_detection.cc
  charuco_detection.cc
  chessboard_detection.cc
  circle_grid_detection.cc
  corner_fit.cc
  field_detection.cc
  opencv_model.cc
  data_check.cc
  camera_solution.cc
  calibrate.cc
  field_with_plumb.cc
  calibration_report.cc)
file(GLOB cib_plumb_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plumb_*.cc)
target_sources(cib_calibrate PRIVATE ${cib_plumb_sources})
target_include_directories(cib_calibrate PUBLIC ${PROJECT_SOURCE_DIR}/host)
target_link_libraries(cib_calibrate PUBLIC cib_adjust cib_render cib_measure cib_plumb ${OpenCV_LIBS} nlohmann_json::nlohmann_json)

# Acceptance benchmark (tools/bench/calibrate, docs/benchmarks.md).
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/bench/calibrate/CMakeLists.txt)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/bench/calibrate ${CMAKE_BINARY_DIR}/tools/bench/calibrate)
endif()
