# Capture: camera sources (OpenCV devices, image sequences, the synthetic camera) and the pairing
# of frames with trigger events.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs videoio)
add_library(cib_capture STATIC frame_pairer.cc camera_source.cc)
target_include_directories(cib_capture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/host)
target_link_libraries(cib_capture PUBLIC opencv_core opencv_imgcodecs opencv_videoio)
if(TARGET cib_render)
  target_sources(cib_capture PRIVATE synthetic_camera.cc)
  target_link_libraries(cib_capture PUBLIC cib_render cib_station)
endif()
