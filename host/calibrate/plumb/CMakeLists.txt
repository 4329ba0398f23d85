# cib_plumb: plumb-line calibration of the lens distortion (thesis 5.4, eq. 42-44; issue 8).
# Renderer of plumb-line images with a known camera, line measurement (grey-level centroids across
# the line), the Ceres adjustment of the line condition, the alternation with a field calibration,
# the report, and the command entry points (plumb_command.h) that the CLI wires.
find_package(Ceres REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)

add_library(cib_plumb STATIC
  plumb_render.cc
  plumb_measure.cc
  plumb_adjust.cc
  plumb_alternate.cc
  plumb_report.cc
  plumb_io.cc
  plumb_command.cc)
# Included as "calibrate/plumb/plumb_*.h"; the camera model as "adjust/camera_model.h".
target_include_directories(cib_plumb PUBLIC ${PROJECT_SOURCE_DIR}/host)
# cib_render for the camera object's JSON (render/scene_io.h).
target_link_libraries(cib_plumb PUBLIC cib_adjust cib_plot cib_render Ceres::ceres Eigen3::Eigen ${OpenCV_LIBS}
                                       nlohmann_json::nlohmann_json)

# Benchmark (docs/benchmarks.md, "Camera calibration (issue 8)", "Plumb lines").
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/bench/calibrate/plumb_bench.cc)
  add_executable(plumb_bench ${PROJECT_SOURCE_DIR}/tools/bench/calibrate/plumb_bench.cc)
  target_link_libraries(plumb_bench PRIVATE cib_plumb)
endif()
