# Capture: camera sources (tethered cameras through libgphoto2, GenICam cameras through Aravis,
# OpenCV devices, image sequences, the synthetic camera) and the pairing of frames with trigger
# events; and cib_camera_files, what every camera's files go through (EXIF by exiv2, RAW by LibRaw),
# which the measurement also reads stored frames with.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EXIV2 REQUIRED IMPORTED_TARGET exiv2)
# LibRaw's thread-safe build. Linked by its file, not through its pkg-config target: libraw_r.pc
# asks for -fopenmp, which clang (the sanitizer presets) turns into libomp, not installed; the
# shared library already brings its own libgomp.
pkg_check_modules(LIBRAW REQUIRED libraw_r)
find_library(CIB_LIBRAW_LIBRARY raw_r HINTS ${LIBRAW_LIBRARY_DIRS} REQUIRED)

add_library(cib_camera_files STATIC camera_facts.cc exif.cc raw_image.cc camera_files.cc)
target_include_directories(cib_camera_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/host)
target_link_libraries(cib_camera_files PUBLIC opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json
                                       PRIVATE PkgConfig::EXIV2 ${CIB_LIBRAW_LIBRARY})
target_include_directories(cib_camera_files PRIVATE ${LIBRAW_INCLUDE_DIRS})

if(CIB_WITH_STATION)
  pkg_check_modules(GPHOTO2 REQUIRED IMPORTED_TARGET libgphoto2)
  pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
  find_package(Threads REQUIRED)
  add_library(cib_capture STATIC frame_pairer.cc camera_clock.cc camera_source.cc gphoto2_session.cc gphoto2_camera.cc
                                 aravis_source.cc)
  target_include_directories(cib_capture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/host)
  target_link_libraries(cib_capture PUBLIC cib_camera_files opencv_core opencv_imgcodecs opencv_videoio
                                           nlohmann_json::nlohmann_json Threads::Threads
                                    PRIVATE PkgConfig::GPHOTO2 PkgConfig::ARAVIS)
  if(TARGET cib_render)
    target_sources(cib_capture PRIVATE synthetic_camera.cc)
    target_link_libraries(cib_capture PUBLIC cib_render cib_station)
  endif()
endif()
