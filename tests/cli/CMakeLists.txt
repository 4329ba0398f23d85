# `cib`, its programs and what they load (host/cli).
if(TARGET cib)
  set(cib_library_free_exes "")
  if(TARGET project_project_io_test)  # the typed project links neither Ceres nor OpenCV
    list(APPEND cib_library_free_exes $<TARGET_FILE:project_project_io_test>)
  endif()
  add_test(NAME cli_programs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/programs_test.sh $<TARGET_FILE_DIR:cib>
                                     ${cib_library_free_exes})
endif()
