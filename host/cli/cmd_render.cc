// `cib render SCENE.json --out DIR [--noise GREY] [--blur PX] [--seed S]`: the synthetic camera.
// Renders the two-block session of a scene file into DIR (frames, session.json, truth.json; see
// host/render/session_writer.h). `--emit-default-scene FILE` writes the built-in default scene.
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.h"
#include "render/default_scene.h"
#include "render/scene_io.h"
#include "render/session_writer.h"

namespace {

struct RenderArgs {
  std::string scene_path, out_dir, emit_default;
  double noise = -1, blur = -1;
  uint64_t seed = 1;
};

cib::cli::CommandRegistrar reg("render", [](CLI::App& app) -> cib::cli::RunFn {
  auto args = std::make_shared<RenderArgs>();
  auto* cmd = app.add_subcommand("render", "render a two-block station session of a scene (frames + truth.json)");
  cmd->add_option("scene", args->scene_path, "scene file (cib-scene/1 JSON)");
  cmd->add_option("--out", args->out_dir, "output folder");
  cmd->add_option("--noise", args->noise, "sensor noise sigma (grey levels), overrides the scene");
  cmd->add_option("--blur", args->blur, "Gaussian defocus sigma (px), overrides the scene");
  cmd->add_option("--seed", args->seed, "random seed (noise, exposure, alpha jitter)");
  cmd->add_option("--emit-default-scene", args->emit_default, "write the built-in default scene to this file");
  return [args]() -> int {
    if (!args->emit_default.empty()) {
      std::ofstream(args->emit_default) << cib::render::SceneToJson(cib::render::DefaultScene()).dump(1) << "\n";
      if (args->scene_path.empty()) return cib::cli::kExitOk;
    }
    if (args->scene_path.empty()) {
      std::cerr << "cib render: scene: a scene file is required\n";
      return cib::cli::kExitInvalidInput;
    }
    if (args->out_dir.empty()) {
      std::cerr << "cib render: --out: an output folder is required\n";
      return cib::cli::kExitInvalidInput;
    }
    const cib::render::Scene scene = cib::render::ReadSceneFile(args->scene_path);
    cib::render::SessionOptions opt;
    if (args->noise >= 0) opt.noise_grey = args->noise;
    if (args->blur >= 0) opt.blur_px = args->blur;
    opt.seed = args->seed;
    cib::render::WriteSession(scene, opt, args->out_dir);
    int frames = 0;
    for (const auto& b : scene.blocks) frames += b.stops;
    std::cout << "rendered " << frames << " frames of scene " << scene.name << " into " << args->out_dir << "\n";
    return cib::cli::kExitOk;
  };
});

}  // namespace
