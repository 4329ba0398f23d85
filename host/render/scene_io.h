// Scene files: JSON "cib-scene/1" (described in docs/measure.md) <-> Scene.
#ifndef CIB_RENDER_SCENE_IO_H
#define CIB_RENDER_SCENE_IO_H

#include <nlohmann/json.hpp>

#include <string>

#include "render/scene.h"

namespace cib::render {

// Parse and check; throws SceneError naming the field.
Scene SceneFromJson(const nlohmann::json& doc);
Scene ReadSceneFile(const std::string& path);
nlohmann::json SceneToJson(const Scene& scene);

// The spec's camera object (cib-project/1 "camera") <-> intrinsics.
nlohmann::json CameraToJson(const adjust::CameraIntrinsics& cam);
adjust::CameraIntrinsics CameraFromJson(const nlohmann::json& j, const std::string& field);

}  // namespace cib::render

#endif
