// Scene files: JSON "cib-scene/1" (described in docs/measure.md) <-> Scene.
#ifndef CIB_RENDER_SCENE_IO_H
#define CIB_RENDER_SCENE_IO_H

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "render/scene.h"

namespace cib::render {

// Parse and check (CheckScene); throws SceneError naming the field and the value. Legal but
// suspicious values and unknown fields are added to warnings (when given).
Scene SceneFromJson(const nlohmann::json& doc, std::vector<std::string>* warnings = nullptr);
Scene ReadSceneFile(const std::string& path, std::vector<std::string>* warnings = nullptr);
nlohmann::json SceneToJson(const Scene& scene);

// The spec's camera object (cib-project/1 "camera") <-> intrinsics.
nlohmann::json CameraToJson(const adjust::CameraIntrinsics& cam);
adjust::CameraIntrinsics CameraFromJson(const nlohmann::json& j, const std::string& field,
                                        std::vector<std::string>* warnings = nullptr);

}  // namespace cib::render

#endif
