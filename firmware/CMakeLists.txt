# Firmware: the portable core (core/) and its ports (ports/*). The native build makes the host
# port (the emulator cibfw-sim); the cross build (preset "arm") makes the Cortex-M images.
if(CMAKE_CROSSCOMPILING)
  # Both images are Cortex-M3 (the toolchain file sets the same for every cross-built library).
  set(CIB_M3_FLAGS -mcpu=cortex-m3 -mthumb -mfloat-abi=soft)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/core/CMakeLists.txt)
  add_subdirectory(core)
endif()
if(CMAKE_CROSSCOMPILING)
  foreach(port mps2-an385 stm32f103)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ports/${port}/CMakeLists.txt)
      add_subdirectory(ports/${port})
    endif()
  endforeach()
elseif(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ports/host/CMakeLists.txt)
  add_subdirectory(ports/host)
endif()
