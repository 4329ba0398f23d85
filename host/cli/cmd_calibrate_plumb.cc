// `cib render-plumb --out DIR [...]` and `cib calibrate-plumb DIR --camera FILE [...]`: the
// plumb-line calibration of issue 8 (host/calibrate/plumb/plumb_command.h), standalone until it is
// wired as `cib render --calibration plumb` and `cib calibrate plumb DIR`.
#include <iostream>
#include <memory>

#include "calibrate/plumb/plumb_command.h"
#include "commands.h"

namespace {

using cib::calibrate::plumb::CalibratePlumbArgs;
using cib::calibrate::plumb::PlumbRenderOptions;

struct RenderPlumbArgs {
  std::string out_dir, camera_path;
  PlumbRenderOptions options;
  bool bright = false;
};

cib::cli::CommandRegistrar render_reg("render-plumb", [](CLI::App& app) -> cib::cli::RunFn {
  auto args = std::make_shared<RenderPlumbArgs>();
  auto* cmd = app.add_subcommand("render-plumb", "render plumb-line images with a known camera (PNG + plumb_truth.json)");
  cmd->add_option("--out", args->out_dir, "output folder")->required();
  cmd->add_option("--camera", args->camera_path, "camera (cib-project/1 or JSON with \"camera\"); default: built-in");
  cmd->add_option("--rolls", args->options.rolls_deg, "camera roll of each image (deg)")->delimiter(',');
  cmd->add_option("--lines", args->options.lines_per_image, "lines per image");
  cmd->add_option("--extent", args->options.extent, "fraction of the frame the lines spread over");
  cmd->add_option("--length", args->options.length, "fraction of the frame the lines run along");
  cmd->add_option("--width", args->options.width_px, "line width (px)");
  cmd->add_option("--noise", args->options.noise_grey, "sensor noise sigma (grey levels)");
  cmd->add_option("--blur", args->options.blur_px, "Gaussian defocus sigma (px)");
  cmd->add_option("--bend", args->options.bent_line, "index of a line to bend (bad-data tests)");
  cmd->add_option("--sag", args->options.bent_sag_px, "bow of the bent line (px)");
  cmd->add_flag("--bright", args->bright, "bright lines on a dark background (thesis Fig. 18)");
  cmd->add_flag("--one-direction", args->options.single_direction, "every image with the first roll's lines");
  cmd->add_option("--seed", args->options.seed, "noise seed");
  return [args]() -> int {
    args->options.dark_lines = !args->bright;
    return cib::calibrate::plumb::RunRenderPlumb(args->out_dir, args->camera_path, args->options, std::cout,
                                                 std::cerr);
  };
});

cib::cli::CommandRegistrar calibrate_reg("calibrate-plumb", [](CLI::App& app) -> cib::cli::RunFn {
  auto args = std::make_shared<CalibratePlumbArgs>();
  auto* cmd = app.add_subcommand("calibrate-plumb", "solve the lens distortion from images of straight lines");
  cmd->add_option("dir", args->dir, "folder of plumb-line images")->required();
  cmd->add_option("--camera", args->camera_path, "camera whose c, cx, cy, a, b are held fixed")->required();
  cmd->add_option("--out", args->out_dir, "folder for camera.json and the report (default DIR/calibration)");
  cmd->add_option("--estimate", args->estimate, "distortion parameters to solve (default k1,k2,p1,p2)")->delimiter(',');
  cmd->add_option("--fix", args->fix, "distortion parameters to hold at the camera's values")->delimiter(',');
  cmd->add_flag("--from-zero", args->from_zero, "start from zero distortion instead of the camera's");
  cmd->add_flag("--keep-bent", args->keep_bent, "keep lines that are not straight (only warn)");
  cmd->add_option("--polarity", args->measure.polarity, "dark, bright or auto");
  cmd->add_option("--step", args->measure.step_px, "spacing of the centroids along a line (px)");
  cmd->add_option("--max-width", args->measure.max_width_px, "widest line expected (px)");
  return [args]() -> int { return cib::calibrate::plumb::RunCalibratePlumb(*args, std::cout, std::cerr); };
});

}  // namespace
