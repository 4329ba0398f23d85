# cib_render: the synthetic camera. Scene description (JSON) -> frames of a two-block station
# session with their metadata and the exact ground truth (truth.json, cib-project/1).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs aruco)
find_package(nlohmann_json REQUIRED)

add_library(cib_render
  scene.cc
  scene_io.cc
  default_scene.cc
  coded_marker.cc
  target_pattern.cc
  frame_renderer.cc
  session_writer.cc
  render_budget.cc         # refuses a render that would not end in reasonable time
  calibration_scenes.cc)  # calibration sessions: ChArUco board, 3D test field (issue 8)
# camera_model.h is header-only and lives in host/adjust/: include it as "adjust/camera_model.h".
target_include_directories(cib_render PUBLIC ${PROJECT_SOURCE_DIR}/host)
target_link_libraries(cib_render PUBLIC cib_common ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
