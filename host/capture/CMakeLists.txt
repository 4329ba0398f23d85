# Capture: camera sources and the pairing of frames with trigger events.
add_library(cib_capture STATIC frame_pairer.cc)
target_include_directories(cib_capture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
