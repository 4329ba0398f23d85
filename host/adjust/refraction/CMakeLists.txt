# Ray models through a water surface (issue 7): flat plane, harmonic wave surface, flat-port housing.
# Depends only on Eigen; the Jet wrappers (refraction_jet.h) need Ceres' headers, which come with the
# Ceres target linked as a usage requirement.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(nlohmann_json REQUIRED)

# The repository root, found from this folder (so the part also builds inside a small wrapper project).
get_filename_component(CIB_REFRACTION_REPO ${CMAKE_CURRENT_SOURCE_DIR}/../../.. ABSOLUTE)

# The surfaces and the spec's `interface` object as plain values (Eigen only, no Ceres): what the
# typed project (host/project) holds.
add_library(cib_refraction_model STATIC
  surfaces.cc
  interface_io.cc
)
target_include_directories(cib_refraction_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CIB_REFRACTION_REPO}/host)
target_link_libraries(cib_refraction_model PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)

add_library(cib_refraction STATIC
  snell.cc
  flat_refraction.cc
  wave_refraction.cc
  flat_port.cc
  refracted_intersection.cc
  okamoto_scenario.cc
  okamoto_reference.cc
  tank_scenario.cc
  tank_reference.cc
)
target_include_directories(cib_refraction PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CIB_REFRACTION_REPO}/host)
target_link_libraries(cib_refraction PUBLIC cib_refraction_model Eigen3::Eigen Ceres::ceres nlohmann_json::nlohmann_json)

# The scenarios run through the engine (host/adjust's Adjustment, added after this folder: the name
# cib_adjust resolves at generation): `cib simulate okamoto` and `cib simulate tank`. Built only for
# the targets that link it.
add_library(cib_refraction_sim STATIC EXCLUDE_FROM_ALL
  okamoto_engine.cc
  okamoto_simulation.cc
  tank_engine.cc
)
target_link_libraries(cib_refraction_sim PUBLIC cib_refraction cib_adjust)

# Speed benchmark (tools/bench/refraction, docs/benchmarks.md).
if(EXISTS ${CIB_REFRACTION_REPO}/tools/bench/refraction/CMakeLists.txt)
  add_subdirectory(${CIB_REFRACTION_REPO}/tools/bench/refraction ${CMAKE_BINARY_DIR}/tools/bench/refraction)
endif()
