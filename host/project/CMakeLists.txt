# cib_project: the typed cib-project/1 and cib-result/1 (their I/O and validation), restriction to
# blocks, and the target field. No Ceres, no OpenCV: every module links it cheaply. The parsed
# water surface and housing come from cib_refraction_model (Eigen only, host/adjust/refraction).
find_package(nlohmann_json REQUIRED)

add_library(cib_project STATIC
  json_stream.cc
  observation_table.cc
  project_io.cc
  validate.cc
  restrict.cc
  result_io.cc
  target_field.cc)
target_include_directories(cib_project PUBLIC ${PROJECT_SOURCE_DIR}/host)
target_link_libraries(cib_project PUBLIC cib_refraction_model nlohmann_json::nlohmann_json)
