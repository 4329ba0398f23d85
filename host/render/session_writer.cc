#include "render/session_writer.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

#include "common/json_fields.h"
#include "render/scene_io.h"

namespace cib::render {

using nlohmann::json;

RenderWork SessionWork(const Scene& scene, const SessionOptions& options) {
  RenderWork w;
  w.pixels = static_cast<double>(scene.camera.width) * scene.camera.height;
  w.side_px = std::max(scene.camera.width, scene.camera.height);
  for (const BlockPlan& b : scene.blocks) w.frames += b.stops;
  w.blur_px = options.blur_px.value_or(scene.imaging.blur_px);
  w.motion_blur_px = scene.imaging.motion_blur_px;
  return w;
}

void CheckOverrides(const SessionOptions& options) {
  using json_fields::Describe;
  if (options.noise_grey && !json_fields::Within(0, 255).Contains(*options.noise_grey))
    throw SceneError("--noise", "must be in 0 .. 255 grey levels (got " + Describe(*options.noise_grey) + ")");
  if (options.blur_px && !json_fields::NonNegative().Contains(*options.blur_px))
    throw SceneError("--blur", "must be >= 0 px (got " + Describe(*options.blur_px) + ")");
}

void CheckSessionOptions(const Scene& scene, const SessionOptions& options) {
  CheckOverrides(options);
  CheckRenderBudget(SessionWork(scene, options), options.blur_px ? "--blur" : "imaging.blur_px", "imaging.motion_blur_px",
                    "camera.width x camera.height");
}

nlohmann::json RenderSession(const Scene& scene, const SessionOptions& options,
                             const std::function<void(const SessionFrame&)>& sink, nlohmann::json* session_meta) {
  CheckScene(scene);
  CheckSessionOptions(scene, options);
  const FrameRenderer renderer(scene);
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);

  json truth;
  truth["format"] = "cib-project/1";
  truth["camera"] = CameraToJson(scene.camera);
  truth["model"] = "basic";
  truth["blocks"] = json::array();
  truth["observations"] = json::array();
  truth["frames"] = json::array();
  json meta;
  meta["format"] = "cib-session/1";
  meta["scene"] = scene.name;
  meta["camera"] = CameraToJson(scene.camera);
  meta["blocks"] = json::array();

  for (size_t bi = 0; bi < scene.blocks.size(); ++bi) {
    const BlockPlan& block = scene.blocks[bi];
    json tb = {{"id", block.id},          {"type", "circular"},        {"omega", block.omega_deg},
               {"phi", block.phi_deg},     {"kappa", block.kappa_deg},  {"radius", block.radius_m},
               {"height", block.height_m}, {"images", json::array()}};
    json mb = {{"id", block.id},
               {"omega", block.nominal.omega_deg},
               {"phi", block.nominal.phi_deg},
               {"kappa", block.nominal.kappa_deg},
               {"radius", block.nominal.radius_m},
               {"images", json::array()}};
    if (bi > 0) tb["estimate"] = json::array({"height"});
    for (int k = 0; k < block.stops; ++k) {
      SessionFrame f;
      f.image_id = ImageId(block, k);
      f.block = static_cast<int>(bi);
      f.stop = k;
      f.nominal_alpha_deg = NominalAlphaDeg(block, k);
      // The first image of the first block defines alpha = 0 (the datum): no jitter there.
      const double jitter = (bi == 0 && k == 0) ? 0.0 : block.alpha_jitter_deg * normal(rng);
      f.true_alpha_deg = f.nominal_alpha_deg + jitter;
      f.gain = std::clamp(1.0 + scene.imaging.exposure_sigma * normal(rng), 0.5, 1.5);
      FrameConditions cond;
      cond.gain = f.gain;
      cond.noise_grey = options.noise_grey.value_or(scene.imaging.noise_grey);
      cond.blur_px = options.blur_px.value_or(scene.imaging.blur_px);
      cond.motion_blur_px = scene.imaging.motion_blur_px;
      cond.seed = rng();
      f.frame = renderer.Render(BlockPose(block, f.true_alpha_deg), cond);
      tb["images"].push_back({{"id", f.image_id}, {"alpha", f.true_alpha_deg}});
      mb["images"].push_back(
          {{"id", f.image_id}, {"stop", k}, {"alpha", f.nominal_alpha_deg}, {"file", f.image_id + ".png"}});
      json hidden = json::array();
      for (const TargetTruth& t : f.frame.truth) {
        if (t.visible) {
          truth["observations"].push_back({{"image", f.image_id},
                                           {"point", scene.targets[t.target].id},
                                           {"u", t.u},
                                           {"v", t.v},
                                           {"diameter_px", t.diameter_px}});
        } else {
          hidden.push_back({{"point", scene.targets[t.target].id}, {"u", t.u}, {"v", t.v}, {"why", t.why_not}});
        }
      }
      truth["frames"].push_back({{"image", f.image_id}, {"gain", f.gain}, {"noise_grey", cond.noise_grey},
                                 {"blur_px", cond.blur_px}, {"not_visible", hidden}});
      sink(f);
    }
    truth["blocks"].push_back(tb);
    meta["blocks"].push_back(mb);
  }
  truth["points"] = json::array();
  meta["targets"] = json::array();
  for (const Target& t : scene.targets) {
    truth["points"].push_back({{"id", t.id}, {"X", t.center[0]}, {"Y", t.center[1]}, {"Z", t.center[2]}});
    json mt = {{"point", t.id}, {"kind", TargetKindName(t.kind)}, {"diameter", t.diameter_m}};
    if (t.kind == TargetKind::kCoded) mt["code"] = t.code;
    meta["targets"].push_back(mt);
  }
  truth["distances"] = json::array();
  meta["distances"] = json::array();
  for (const Distance& d : scene.distances) {
    // The truth holds the true distance; the station knows it from a calibration with error sigma.
    truth["distances"].push_back({{"from", d.from}, {"to", d.to}, {"d", d.d_m}, {"sigma", d.sigma_m}});
    const double calibrated = d.d_m + d.sigma_m * normal(rng);
    meta["distances"].push_back({{"from", d.from}, {"to", d.to}, {"d", calibrated}, {"sigma", d.sigma_m}});
  }
  if (session_meta) *session_meta = meta;
  return truth;
}

void WriteSession(const Scene& scene, const SessionOptions& options, const std::string& dir) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  json meta;
  const json truth = RenderSession(
      scene, options,
      [&](const SessionFrame& f) {
        const std::string path = (fs::path(dir) / (f.image_id + ".png")).string();
        if (!cv::imwrite(path, f.frame.image)) throw std::runtime_error(path + ": cannot write frame");
      },
      &meta);
  std::ofstream(fs::path(dir) / "session.json") << meta.dump(1) << "\n";
  std::ofstream(fs::path(dir) / "truth.json") << truth.dump(1) << "\n";
}

}  // namespace cib::render
