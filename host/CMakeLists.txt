# Host side: C++17. Each part lives in its folder with its own CMakeLists.txt; a part is added
# when its option is on and its folder has a CMakeLists.txt.
function(cib_add_part dir)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endfunction()

cib_add_part(plot)          # report figures (PLplot): PNG, SVG, PDF
if(CIB_WITH_ADJUST OR CIB_WITH_MEASURE OR CIB_WITH_STATION)
  cib_add_part(common)      # document readers: refusals that name the field and the value
  cib_add_part(adjust/refraction)  # ray models through a water surface (flat, wave, flat port)
  cib_add_part(project)     # typed cib-project/1 and cib-result/1, target field (no Ceres, no OpenCV)
  cib_add_part(adjust)      # circular/free blocks, Ceres solver, statistics, project I/O
endif()
if(CIB_WITH_MEASURE OR CIB_WITH_STATION)
  cib_add_part(render)      # synthetic camera: scene -> frames + truth
  cib_add_part(capture)     # camera files (EXIF, RAW); with the station: camera sources, frame pairing
  cib_add_part(measure)     # target detection, NCC search, LSQ matching, correspondences
  cib_add_part(calibrate/plumb)  # plumb-line calibration of the distortion (issue 8)
  cib_add_part(calibrate)   # camera calibration: ChArUco board, test field (issue 8)
endif()
if(CIB_WITH_STATION)
  cib_add_part(link)        # serial backends, reliable channel, clock sync
  cib_add_part(bus)         # LCM bridge and command validation
  cib_add_part(station)     # session store, acquisition flow, station configuration
  cib_add_part(web)         # the operator's page: HTTP + SSE over the session's state, auth
endif()
cib_add_part(cli)           # `cib` and `cibd`
