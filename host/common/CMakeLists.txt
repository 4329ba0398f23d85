# cib_common: what every document reader of the host shares (json_fields.h: refusals that name the
# field and the value; camera_json.h: the camera object and its warnings).
find_package(nlohmann_json REQUIRED)
add_library(cib_common STATIC json_fields.cc camera_json.cc)
target_include_directories(cib_common PUBLIC ${PROJECT_SOURCE_DIR}/host)
target_link_libraries(cib_common PUBLIC nlohmann_json::nlohmann_json)
