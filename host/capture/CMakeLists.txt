# Capture: camera sources (tethered cameras through libgphoto2, OpenCV devices, image sequences,
# the synthetic camera) and the pairing of frames with trigger events.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs videoio)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPHOTO2 REQUIRED IMPORTED_TARGET libgphoto2)
find_package(Threads REQUIRED)
add_library(cib_capture STATIC frame_pairer.cc camera_source.cc gphoto2_session.cc gphoto2_camera.cc)
target_include_directories(cib_capture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/host)
target_link_libraries(cib_capture PUBLIC opencv_core opencv_imgcodecs opencv_videoio nlohmann_json::nlohmann_json
                                         Threads::Threads PRIVATE PkgConfig::GPHOTO2)
if(TARGET cib_render)
  target_sources(cib_capture PRIVATE synthetic_camera.cc)
  target_link_libraries(cib_capture PUBLIC cib_render cib_station)
endif()
