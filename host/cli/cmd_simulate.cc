// `cib simulate heikkinen`: thesis Chapter 4 (Tables 1 and 2, Fig. 7) by Monte-Carlo, with every
// setting overridable; --json writes cib-simulation/1, --write-project writes one run as
// cib-project/1 with its ground truth beside it.
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "simulate_heikkinen.h"

namespace {

using namespace cib::adjust;

void WriteProjectAndTruth(const HeikkinenScenario& s, const std::string& dir) {
  std::filesystem::create_directories(dir);
  const HeikkinenTruth truth = MakeHeikkinenScene(s);
  std::mt19937_64 rng(s.seed * 1000003ULL + 17);
  HeikkinenTruth gross;
  const Project p = MakeHeikkinenProject(s, truth, rng, &gross);
  SaveProject(p, dir + "/project.json");
  nlohmann::json t;
  t["format"] = "cib-truth/1";
  t["blocks"] = nlohmann::json::array();
  for (size_t b = 0; b < truth.blocks.size(); ++b) {
    nlohmann::json jb = {{"id", p.blocks[b].id}, {"omega", RadToDeg(truth.blocks[b][0])},
                         {"phi", RadToDeg(truth.blocks[b][1])}, {"kappa", RadToDeg(truth.blocks[b][2])},
                         {"radius", truth.blocks[b][3]}, {"images", nlohmann::json::array()}};
    for (size_t i = 0; i < truth.alpha_rad[b].size(); ++i)
      jb["images"].push_back({{"id", p.blocks[b].images[i].id}, {"alpha", RadToDeg(truth.alpha_rad[b][i])}});
    t["blocks"].push_back(jb);
  }
  t["points"] = nlohmann::json::array();
  for (size_t k = 0; k < truth.points.size(); ++k)
    t["points"].push_back(
        {{"id", truth.point_ids[k]}, {"X", truth.points[k][0]}, {"Y", truth.points[k][1]}, {"Z", truth.points[k][2]}});
  t["gross"] = gross.gross;
  std::ofstream(dir + "/truth.json") << t.dump(1) << "\n";
}

cib::cli::CommandRegistrar reg("simulate", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Monte-Carlo simulation of a named scenario (heikkinen)");
  auto s = std::make_shared<HeikkinenScenario>();
  auto scenario = std::make_shared<std::string>();
  auto json_path = std::make_shared<std::string>();
  auto write_dir = std::make_shared<std::string>();
  auto order = std::make_shared<std::string>("eq28");
  auto model = std::make_shared<std::string>("basic");
  auto seed = std::make_shared<uint64_t>(1);
  auto no_staged = std::make_shared<bool>(false);
  auto quiet = std::make_shared<bool>(false);
  cmd->add_option("scenario", *scenario, "scenario name: heikkinen")->required();
  cmd->add_option("--noise", s->noise_px, "image noise sigma (px)")->capture_default_str();
  cmd->add_option("--runs", s->runs, "Monte-Carlo runs")->capture_default_str();
  cmd->add_option("--seed", *seed, "random seed (scene and noise)")->capture_default_str();
  cmd->add_option("--points", s->points, "tie points")->capture_default_str();
  cmd->add_option("--radius", s->radius_m, "bar radius (m)")->capture_default_str();
  cmd->add_option("--images-per-block", s->images_per_block, "images per circular block")->capture_default_str();
  cmd->add_option("--blocks", s->blocks, "1 or 2 circular blocks")->capture_default_str();
  cmd->add_option("--min-distance", s->min_distance_m, "minimum point distance (m)")->capture_default_str();
  cmd->add_option("--max-distance", s->max_distance_m, "maximum point distance (m)")->capture_default_str();
  cmd->add_option("--scale-distance", s->scale_distance_m, "distance of the scale bar's midpoint (m)")->capture_default_str();
  cmd->add_option("--scale-azimuth", s->scale_azimuth_deg, "azimuth of the scale bar's midpoint (deg)")->capture_default_str();
  cmd->add_option("--scale-length", s->scale_length_m, "scale distance (m)")->capture_default_str();
  cmd->add_option("--scale-sigma", s->scale_sigma_m, "sigma of the scale distance (m), 0 = hard")->capture_default_str();
  cmd->add_option("--rotation-order", *order, "eq28 (R0*M, default) or eq30 (M*R0)")->capture_default_str();
  cmd->add_option("--model", *model, "basic, tilt or tilt-roll")->capture_default_str();
  cmd->add_option("--alpha-prior", s->alpha_prior_deg, "sigma of alpha priors (deg), 0 = none")->capture_default_str();
  cmd->add_option("--perturb-angles", s->perturb_angles_deg, "initial-value error bound of omega, phi, kappa, alpha (deg)");
  cmd->add_option("--perturb-radius", s->perturb_radius_m, "initial-value error bound of r (m)");
  cmd->add_option("--perturb-points", s->perturb_points_m, "initial-value error bound of point coordinates (m)");
  cmd->add_option("--gross-fraction", s->gross_fraction, "fraction of image points with a gross error");
  cmd->add_option("--gross-min", s->gross_min_sigma, "smallest gross error (sigma)");
  cmd->add_option("--gross-max", s->gross_max_sigma, "largest gross error (sigma)");
  cmd->add_flag("--snoop", s->snoop, "data snooping in every run");
  cmd->add_flag("--no-staged", *no_staged, "no staged fallback");
  cmd->add_option("--json", *json_path, "write cib-simulation/1 to this file");
  cmd->add_option("--write-project", *write_dir, "write one run as DIR/project.json and DIR/truth.json");
  cmd->add_flag("--quiet", *quiet, "no progress lines");
  return [=]() -> int {
    if (*scenario != "heikkinen") {
      std::cerr << "cib simulate: scenario: unknown \"" << *scenario << "\" (known: heikkinen)\n";
      return cib::cli::kExitInvalidInput;
    }
    HeikkinenScenario sc = *s;
    sc.seed = *seed;
    sc.staged_fallback = !*no_staged;
    if (*order == "eq28") sc.order = RotationOrder::kBlockThenImage;
    else if (*order == "eq30") sc.order = RotationOrder::kImageThenBlock;
    else {
      std::cerr << "cib simulate: --rotation-order: must be eq28 or eq30\n";
      return cib::cli::kExitInvalidInput;
    }
    if (*model == "basic") sc.model = BlockModel::kBasic;
    else if (*model == "tilt") sc.model = BlockModel::kTilt;
    else if (*model == "tilt-roll") sc.model = BlockModel::kTiltRoll;
    else {
      std::cerr << "cib simulate: --model: must be basic, tilt or tilt-roll\n";
      return cib::cli::kExitInvalidInput;
    }
    try {
      sc.Check();
    } catch (const std::invalid_argument& e) {
      std::cerr << "cib simulate: " << e.what() << "\n";
      return cib::cli::kExitInvalidInput;
    }
    if (!write_dir->empty()) {
      WriteProjectAndTruth(sc, *write_dir);
      std::cout << "wrote " << *write_dir << "/project.json and truth.json\n";
      return cib::cli::kExitOk;
    }
    const HeikkinenSummary sum = RunHeikkinen(sc, *quiet);
    std::cout << SummaryText(sum);
    if (!json_path->empty()) std::ofstream(*json_path) << SummaryJson(sum) << "\n";
    return sum.converged == sum.runs_done ? cib::cli::kExitOk : cib::cli::kExitNotConverged;
  };
});

}  // namespace
