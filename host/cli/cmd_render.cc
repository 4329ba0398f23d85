// `cib render SCENE.json --out DIR [--noise GREY] [--blur PX] [--seed S]`: the synthetic camera.
// Renders the two-block session of a scene file into DIR (frames, session.json, truth.json; see
// host/render/session_writer.h). `--emit-default-scene FILE` writes the built-in default scene.
// `cib render --calibration board|field --out DIR [--camera JSON] [--poses N] [--tilt DEG] [--no-rolls]
// [--pincushion] [--noise G] [--blur PX] [--seed S]`: a calibration session with a known camera
// (host/render/calibration_scenes.h, docs/calibration.md). `--calibration plumb` renders straight
// lines instead ([--lines N] [--rolls 0,90,180] [--bright] [--bend I --sag PX] [--one-direction]:
// host/calibrate/plumb/plumb_render.h).
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "calibrate/plumb/plumb_command.h"
#include "commands.h"
#include "common/json_fields.h"
#include "render/calibration_scenes.h"
#include "render/default_scene.h"
#include "render/scene_io.h"
#include "render/session_writer.h"

namespace {

struct RenderArgs {
  std::string scene_path, out_dir, emit_default;
  std::optional<double> noise, blur;
  int64_t seed = 1;
  std::string calibration, camera_path;
  std::optional<int> poses;
  double tilt = 40.0;
  bool no_rolls = false, pincushion = false;
  cib::calibrate::plumb::PlumbRenderOptions plumb;  // --calibration plumb
  bool bright = false;
};

// `--calibration board|field`: the calibration session of host/render/calibration_scenes.h.
int RenderCalibration(const RenderArgs& args) {
  using cib::render::CalibrationPlan;
  CalibrationPlan plan;
  if (args.out_dir.empty()) throw cib::render::SceneError("--out", "an output folder is required");
  if (args.calibration == "plumb") {
    cib::calibrate::plumb::PlumbRenderOptions o = args.plumb;
    o.dark_lines = !args.bright;
    if (args.noise) o.noise_grey = *args.noise;
    if (args.blur) o.blur_px = *args.blur;
    o.seed = args.seed;
    return cib::calibrate::plumb::RunRenderPlumb(args.out_dir, args.camera_path, o, std::cout, std::cerr);
  }
  if (args.calibration == "board") {
    plan.kind = CalibrationPlan::Kind::kBoard;
  } else if (args.calibration == "field") {
    plan.kind = CalibrationPlan::Kind::kField;
  } else {
    std::cerr << "cib render: --calibration: must be board, field or plumb, not \"" << args.calibration << "\"\n";
    return cib::cli::kExitInvalidInput;
  }
  plan.camera = cib::render::DefaultCalibrationCamera(!args.pincushion);
  if (!args.camera_path.empty()) {
    std::ifstream in(args.camera_path);
    if (!in) {
      std::cerr << "cib render: --camera: cannot read " << args.camera_path << "\n";
      return cib::cli::kExitInvalidInput;
    }
    try {
      nlohmann::json j = nlohmann::json::parse(in);
      if (j.contains("camera")) j = j["camera"];  // a project or a camera.json
      std::vector<std::string> warnings;
      plan.camera = cib::render::CameraFromJson(j, "camera", &warnings);
      for (const std::string& w : warnings) std::cerr << "cib render: warning: --camera: " << w << "\n";
    } catch (const std::exception& e) {
      std::cerr << "cib render: --camera: " << e.what() << "\n";
      return cib::cli::kExitInvalidInput;
    }
  }
  plan.images = args.poses.value_or(plan.kind == CalibrationPlan::Kind::kBoard ? 12 : 20);
  plan.max_tilt_deg = args.tilt;
  plan.rolls = !args.no_rolls;
  if (args.noise) plan.noise_grey = *args.noise;
  if (args.blur) plan.blur_px = *args.blur;
  plan.seed = args.seed;
  cib::render::RenderWork work;
  work.pixels = static_cast<double>(plan.camera.width) * plan.camera.height;
  work.side_px = std::max(plan.camera.width, plan.camera.height);
  work.frames = plan.images;
  work.blur_px = plan.blur_px;
  cib::render::CheckRenderBudget(work, "--blur", "--blur", "--poses");
  const int n = cib::render::WriteCalibrationSession(plan, args.out_dir);
  std::cout << "rendered " << n << " " << args.calibration << " calibration frames into " << args.out_dir << "\n";
  return cib::cli::kExitOk;
}

// A station session of a scene file (or --emit-default-scene).
int RenderScene(const RenderArgs& args) {
  if (!args.emit_default.empty()) {
    std::ofstream out(args.emit_default);
    out << cib::render::SceneToJson(cib::render::DefaultScene()).dump(1) << "\n";
    out.close();
    if (!out) throw cib::render::SceneError("--emit-default-scene", "cannot write " + args.emit_default);
    if (args.scene_path.empty()) return cib::cli::kExitOk;
  }
  if (args.scene_path.empty()) throw cib::render::SceneError("scene", "a scene file is required");
  if (args.out_dir.empty()) throw cib::render::SceneError("--out", "an output folder is required");
  std::vector<std::string> warnings;
  const cib::render::Scene scene = cib::render::ReadSceneFile(args.scene_path, &warnings);
  for (const std::string& w : warnings) std::cerr << "cib render: warning: " << w << "\n";
  cib::render::SessionOptions opt;
  opt.noise_grey = args.noise;
  opt.blur_px = args.blur;
  opt.seed = args.seed;
  cib::render::CheckSessionOptions(scene, opt);
  cib::render::WriteSession(scene, opt, args.out_dir);
  int frames = 0;
  for (const auto& b : scene.blocks) frames += b.stops;
  std::cout << "rendered " << frames << " frames of scene " << scene.name << " into " << args.out_dir << "\n";
  return cib::cli::kExitOk;
}

// The flags every kind of render shares, checked before any work (docs/errors.md).
void CheckFlags(const RenderArgs& a) {
  using cib::json_fields::Describe;
  using cib::render::SceneError;
  cib::render::SessionOptions overrides;
  overrides.noise_grey = a.noise;
  overrides.blur_px = a.blur;
  cib::render::CheckOverrides(overrides);
  if (a.seed < 0) throw SceneError("--seed", "must be a whole number >= 0 (got " + std::to_string(a.seed) + ")");
  if (a.poses && (*a.poses < 1 || *a.poses > 200))
    throw SceneError("--poses", "must be a whole number in 1 .. 200 (got " + std::to_string(*a.poses) + ")");
  if (!cib::json_fields::Within(0, 80).Contains(a.tilt))
    throw SceneError("--tilt", "must be in 0 .. 80 deg (got " + Describe(a.tilt) + ")");
}

cib::cli::CommandRegistrar reg("render", [](CLI::App& app) -> cib::cli::RunFn {
  auto args = std::make_shared<RenderArgs>();
  auto* cmd = app.add_subcommand("render", "render a two-block station session of a scene (frames + truth.json)");
  cmd->add_option("scene", args->scene_path, "scene file (cib-scene/1 JSON)");
  cmd->add_option("--out", args->out_dir, "output folder");
  cmd->add_option("--noise", args->noise, "sensor noise sigma (grey levels), overrides the scene");
  cmd->add_option("--blur", args->blur, "Gaussian defocus sigma (px), overrides the scene");
  cmd->add_option("--seed", args->seed, "random seed (noise, exposure, alpha jitter)");
  cmd->add_option("--emit-default-scene", args->emit_default, "write the built-in default scene to this file");
  cmd->add_option("--calibration", args->calibration, "render a calibration session instead: board, field or plumb");
  cmd->add_option("--camera", args->camera_path, "calibration: the true camera (JSON camera object or a file holding one)");
  cmd->add_option("--poses", args->poses, "calibration: number of photographs (board 12, field 20)");
  cmd->add_option("--tilt", args->tilt, "calibration: largest tilt of the views (deg, 0 = all parallel to the board)");
  cmd->add_flag("--no-rolls", args->no_rolls, "calibration: no 90 deg rolls of the camera between views");
  cmd->add_flag("--pincushion", args->pincushion, "calibration: default camera with pincushion instead of barrel distortion");
  cmd->add_option("--rolls", args->plumb.rolls_deg, "plumb: camera roll of each image (deg)")->delimiter(',');
  cmd->add_option("--lines", args->plumb.lines_per_image, "plumb: lines per image");
  cmd->add_option("--width", args->plumb.width_px, "plumb: line width (px)");
  cmd->add_option("--extent", args->plumb.extent, "plumb: fraction of the frame the lines spread over");
  cmd->add_option("--length", args->plumb.length, "plumb: fraction of the frame the lines run along");
  cmd->add_flag("--bright", args->bright, "plumb: bright lines on a dark background (thesis Fig. 18)");
  cmd->add_option("--bend", args->plumb.bent_line, "plumb: index of a line to bend (bad-data tests)");
  cmd->add_option("--sag", args->plumb.bent_sag_px, "plumb: bow of the bent line (px)");
  cmd->add_flag("--one-direction", args->plumb.single_direction, "plumb: every image with the first roll's lines");
  return [args]() -> int {
    try {
      CheckFlags(*args);
      return args->calibration.empty() ? RenderScene(*args) : RenderCalibration(*args);
    } catch (const cib::render::SceneError& e) {
      std::cerr << "cib render: " << e.what() << "\n";
      return cib::cli::kExitInvalidInput;
    }
  };
});

}  // namespace
