# cib_measure: image measurement. Coded targets (ArUco identity + ellipse-fit circle centre),
# per-frame quality and bad-frame detection, the incremental session measurer and its
# cib-project/1 output.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs aruco)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)

add_library(cib_measure
  circle_fit.cc
  coded_detector.cc
  triangulate.cc
  session_meta.cc
  session_measurer.cc
  session_folder.cc
  lsq_match.cc
  guided_matcher.cc)
target_include_directories(cib_measure PUBLIC ${PROJECT_SOURCE_DIR}/host)
# cib_render only for the coded-target design (coded_marker.h: dictionary and geometry).
target_link_libraries(cib_measure PUBLIC cib_common cib_project cib_render cib_camera_files ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json)

# Benchmark (docs/benchmarks.md): per-frame measurement time at 1.3 MP and 12 MP on one core.
add_executable(cib_measure_speed ${PROJECT_SOURCE_DIR}/tools/bench/measure/speed.cc)
target_link_libraries(cib_measure_speed PRIVATE cib_measure cib_render)
