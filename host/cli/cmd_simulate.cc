// `cib simulate heikkinen`: thesis Chapter 4 (Tables 1 and 2, Fig. 7) by Monte-Carlo, with every
// setting overridable; --json writes cib-simulation/1, --write-project writes one run as
// cib-project/1 with its ground truth beside it.
// `cib simulate okamoto` and `cib simulate tank`: the two-media scenarios of docs/refraction.md
// through the engine (okamoto_simulation.h, tank_engine.h), same --runs --seed --json --write-project.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "okamoto_engine.h"
#include "okamoto_simulation.h"
#include "simulate_heikkinen.h"
#include "simulate_network.h"
#include "tank_engine.h"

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

void WriteJson(const std::string& path, const nlohmann::json& j) { std::ofstream(path) << j.dump(1) << "\n"; }

// `cib simulate okamoto`: Okamoto's Tables 2-7 (check-point sigma X, Y, Z against the paper).
int RunOkamoto(const cib::adjust::refraction::OkamotoSimulationOptions& o, const std::string& json_path,
               const std::string& write_dir) {
  using namespace cib::adjust::refraction;
  if (!write_dir.empty()) {
    OkamotoOptions so;
    so.depth_m = o.depth_m;
    so.simultaneous = o.simultaneous;
    so.seed = o.seed * 1000003u;  // the first run's
    const OkamotoScenario sc = MakeOkamotoScenario(so);
    std::filesystem::create_directories(write_dir);
    std::ofstream(write_dir + "/project.json") << nlohmann::json::parse(OkamotoProjectJson(sc, OkamotoRayModel::kWave,
                                                                                           o.amplitude_sigma_m))
                                                      .dump(1)
                                               << "\n";
    nlohmann::json t = {{"format", "cib-truth/1"}, {"images", nlohmann::json::array()}, {"points", nlohmann::json::array()}};
    for (const OkamotoImageTruth& im : sc.images) {
      InterfaceModel w;
      w.type = InterfaceType::kWave;
      w.wave = im.wave;
      t["images"].push_back({{"id", im.id}, {"omega", im.omega_deg}, {"phi", im.phi_deg}, {"kappa", im.kappa_deg},
                             {"X0", im.x0_m}, {"Y0", im.y0_m}, {"Z0", im.z0_m}, {"waves", InterfaceToJson(w)["waves"]}});
    }
    for (const OkamotoPointTruth& p : sc.points)
      t["points"].push_back({{"id", p.id}, {"X", p.xyz_m[0]}, {"Y", p.xyz_m[1]}, {"Z", p.xyz_m[2]}, {"control", p.control}});
    WriteJson(write_dir + "/truth.json", t);
    std::cout << "wrote " << write_dir << "/project.json and truth.json\n";
    return cib::cli::kExitOk;
  }
  const nlohmann::json j = RunOkamotoSimulation(o);
  std::printf("okamoto: depth %.0f m, %s photography, %d runs, seed %llu, photo noise 10 um, %d check points\n",
              o.depth_m, o.simultaneous ? "simultaneous" : "non-simultaneous", o.runs,
              static_cast<unsigned long long>(o.seed), 221);
  auto row = [](const char* name, const nlohmann::json& s) {
    std::printf("  %-28s sX %.3f  sY %.3f  sZ %.3f m\n", name, s[0].get<double>(), s[1].get<double>(), s[2].get<double>());
  };
  row("engine (cib adjust)", j["check_points"]["sigma_m"]);
  if (j.contains("reference")) row("reference adjustment", j["reference"]["check_points"]["sigma_m"]);
  if (j.contains("paper")) {
    row(("paper, Table " + j["paper"]["table"].get<std::string>()).c_str(), j["paper"]["sigma_m"]);
    const nlohmann::json& r = j["paper"]["ratio"];
    std::printf("  %-28s    %.2f      %.2f      %.2f\n", "ratio engine / paper", r[0].get<double>(), r[1].get<double>(),
                r[2].get<double>());
  }
  if (j.contains("straight_rays")) row("engine, straight rays", j["straight_rays"]["check_points"]["sigma_m"]);
  std::printf("  sigma0 %.3f, converged %d/%d, %.1f iterations, %.3f s per run", j["sigma0_mean"].get<double>(),
              j["converged_runs"].get<int>(), o.runs, j["iterations_mean"].get<double>(),
              j["seconds_per_run"].get<double>());
  if (j.contains("reference"))
    std::printf("; engine - reference: max point difference %.2g m", j["reference"]["max_point_difference_m"].get<double>());
  std::printf("\n");
  if (j.contains("max_amplitude_difference_m"))
    std::printf("  amplitude constraint (sigma %g m): max |A_L - A_R| %.2g m\n", o.amplitude_sigma_m,
                j["max_amplitude_difference_m"].get<double>());
  if (j.contains("straight_rays"))
    std::printf("  slowdown of the whole adjustment per iteration, wave vs straight rays: x %.1f\n",
                j["straight_rays"]["slowdown_per_iteration"].get<double>());
  if (!json_path.empty()) WriteJson(json_path, j);
  return j["converged_runs"].get<int>() == o.runs ? cib::cli::kExitOk : cib::cli::kExitNotConverged;
}

// `cib simulate tank`: the circular block over a tank, with and without the flat model.
int RunTank(const cib::adjust::refraction::TankSimulationOptions& o, const std::string& json_path,
            const std::string& write_dir) {
  using namespace cib::adjust::refraction;
  if (!write_dir.empty()) {
    const TankScenario sc = MakeTankScenario(o.seed * 1000003u, o.noise_px);  // the first run's
    std::filesystem::create_directories(write_dir);
    std::ofstream(write_dir + "/project.json") << sc.project.dump(1) << "\n";
    std::ofstream(write_dir + "/project-no-interface.json") << nlohmann::json::parse(TankProjectJson(sc, false)).dump(1)
                                                            << "\n";
    WriteJson(write_dir + "/truth.json", TankTruthJson(sc));
    std::cout << "wrote " << write_dir << "/project.json, project-no-interface.json and truth.json\n";
    return cib::cli::kExitOk;
  }
  const nlohmann::json j = RunTankSimulation(o);
  std::printf("tank: circular block of 36 images over a tank, 216 targets 0.2-0.9 m deep (24 control), %.2f px noise, "
              "%d runs, seed %llu\n",
              o.noise_px, o.runs, static_cast<unsigned long long>(o.seed));
  std::printf("  %-20s %-26s %-29s %7s %9s %8s %9s %6s\n", "ray model", "check RMS X Y Z (m)", "mean X Y Z (m)", "sigma0",
              "|e/sigma|", "<3sigma", "|dr| mm", "conv");
  for (const char* key : {"with_refraction", "without_refraction"}) {
    const nlohmann::json& r = j[key];
    const nlohmann::json &s = r["check_points"]["sigma_m"], &m = r["check_points"]["mean_m"];
    std::printf("  %-20s %.4f %.4f %.4f    %+.4f %+.4f %+.4f  %7.3f %9.2f %7.1f%% %9.2f %3d/%d\n",
                key == std::string("with_refraction") ? "flat refraction" : "straight rays", s[0].get<double>(),
                s[1].get<double>(), s[2].get<double>(), m[0].get<double>(), m[1].get<double>(), m[2].get<double>(),
                r["sigma0_mean"].get<double>(), r["normalized_rms"].get<double>(), 100.0 * r["within_3sigma"].get<double>(),
                r["radius_error_mm"].get<double>(), r["converged_runs"].get<int>(), o.runs);
  }
  std::printf("  seconds per run %.3f (refraction) / %.3f (straight); slowdown per iteration x %.2f\n",
              j["with_refraction"]["seconds_per_run"].get<double>(), j["without_refraction"]["seconds_per_run"].get<double>(),
              j["slowdown_per_iteration"].get<double>());
  if (!json_path.empty()) WriteJson(json_path, j);
  return j["with_refraction"]["converged_runs"].get<int>() == o.runs ? cib::cli::kExitOk : cib::cli::kExitNotConverged;
}

// `cib simulate network`: one simulated network of set-ups (simulate_network.h) adjusted with every
// statistic: its size, the time of the whole adjustment, sigma0, the largest error of a set-up pose
// coordinate in units of its sigma, each set-up and tie (docs/adjust.md "Set-ups").
int RunNetworkScenario(const NetworkScenario& sc, const std::string& write_dir) {
  NetworkTruth truth;
  const auto t0 = std::chrono::steady_clock::now();
  Project p = MakeNetworkProject(sc, &truth);
  if (!write_dir.empty()) {
    std::filesystem::create_directories(write_dir);
    SaveProject(p, write_dir + "/project.json");
  }
  const auto t1 = std::chrono::steady_clock::now();
  Adjustment adj(std::move(p));
  const SolveReport rep = adj.Solve();
  const auto t2 = std::chrono::steady_clock::now();
  double worst = 0.0;
  for (int su = 1; su < adj.num_setups(); ++su)
    for (int k = 0; k < 6; ++k) {
      const double sigma = adj.Sigma(adj.setup_params(su), k);
      if (sigma > 0.0) worst = std::max(worst, std::abs(adj.setup_params(su)[k] - truth.setups[su][k]) / sigma);
    }
  const Statistics& st = adj.statistics();
  std::printf("network: %d set-ups, %zu images, %zu targets, %d rows, %d unknowns; %s in %d iterations\n", sc.setups,
              [&] { size_t n = 0; for (const auto& b : adj.project().blocks) n += b.images.size(); return n; }(),
              adj.project().points.size(), st.rows, st.unknowns, rep.converged ? "converged" : "NOT converged", rep.iterations);
  std::printf("simulate %.3f s; adjustment with every statistic %.3f s; sigma0 %.4f; largest set-up pose error %.2f sigma\n",
              std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count(), st.sigma0, worst);
  std::cout << SetupsText(adj);
  return rep.converged ? cib::cli::kExitOk : cib::cli::kExitNotConverged;
}

cib::cli::CommandRegistrar reg("simulate", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", cib::cli::Summary("simulate"));
  auto s = std::make_shared<HeikkinenScenario>();
  auto scenario = std::make_shared<std::string>();
  auto json_path = std::make_shared<std::string>();
  auto write_dir = std::make_shared<std::string>();
  auto order = std::make_shared<std::string>("eq28");
  auto model = std::make_shared<std::string>("basic");
  auto seed = std::make_shared<uint64_t>(1);
  auto no_staged = std::make_shared<bool>(false);
  auto quiet = std::make_shared<bool>(false);
  cmd->add_option("scenario", *scenario, "scenario name: heikkinen, okamoto, tank or network")->required();
  auto net = std::make_shared<NetworkScenario>();
  cmd->add_option("--setups", net->setups, "network: set-ups along the room")->capture_default_str();
  cmd->add_option("--spacing", net->spacing_m, "network: distance between set-ups (m)")->capture_default_str();
  cmd->add_option("--weak-setup", net->weak_setup, "network: this set-up (0-based, >= 1) shares only --weak-targets targets");
  cmd->add_option("--weak-targets", net->weak_targets, "network: targets the weak set-up shares")->capture_default_str();
  cmd->add_flag("--levelled", net->levelled, "network: every set-up but the first is levelled (4 parameters)");
  auto okamoto = std::make_shared<cib::adjust::refraction::OkamotoSimulationOptions>();
  auto photography = std::make_shared<std::string>("simultaneous");
  cmd->add_option("--depth", okamoto->depth_m, "okamoto: water depth (m); Tables 2-7 have 5, 10, 20")->capture_default_str();
  cmd->add_option("--photography", *photography, "okamoto: simultaneous or non-simultaneous")->capture_default_str();
  cmd->add_option("--amplitude-sigma", okamoto->amplitude_sigma_m,
                  "okamoto, non-simultaneous: sigma of the amplitude constraint (m), 0 = hard")->capture_default_str();
  cmd->add_flag("--straight", okamoto->with_straight, "okamoto: also adjust with straight rays (bias, slowdown)");
  auto* noise_opt = cmd->add_option("--noise", s->noise_px, "image noise sigma (px); tank: default 0.2")->capture_default_str();
  auto* runs_opt = cmd->add_option("--runs", s->runs, "Monte-Carlo runs (okamoto, tank: default 10)")->capture_default_str();
  cmd->add_option("--seed", *seed, "random seed (scene and noise)")->capture_default_str();
  cmd->add_option("--points", s->points, "tie points")->capture_default_str();
  cmd->add_option("--radius", s->radius_m, "bar radius (m)")->capture_default_str();
  auto* ipb_opt = cmd->add_option("--images-per-block", s->images_per_block, "images per circular block (network: default 24)")
                      ->capture_default_str();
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
    const int refr_runs = runs_opt->count() ? s->runs : 10;
    try {
      if (*scenario == "okamoto") {
        cib::adjust::refraction::OkamotoSimulationOptions o = *okamoto;
        if (*photography != "simultaneous" && *photography != "non-simultaneous")
          throw std::invalid_argument("--photography: must be simultaneous or non-simultaneous");
        if (!(o.amplitude_sigma_m >= 0.0)) throw std::invalid_argument("--amplitude-sigma: must be >= 0 m");
        o.simultaneous = *photography == "simultaneous";
        o.runs = refr_runs;
        o.seed = *seed;
        return RunOkamoto(o, *json_path, *write_dir);
      }
      if (*scenario == "network") {
        NetworkScenario o = *net;
        o.seed = *seed;
        if (noise_opt->count()) o.noise_px = s->noise_px;
        if (ipb_opt->count()) o.images_per_block = s->images_per_block;
        o.Check();
        return RunNetworkScenario(o, *write_dir);
      }
      if (*scenario == "tank") {
        cib::adjust::refraction::TankSimulationOptions o;
        o.runs = refr_runs;
        o.seed = *seed;
        if (noise_opt->count()) o.noise_px = s->noise_px;
        return RunTank(o, *json_path, *write_dir);
      }
    } catch (const std::invalid_argument& e) {
      std::cerr << "cib simulate " << *scenario << ": " << e.what() << "\n";
      return cib::cli::kExitInvalidInput;
    }
    if (*scenario != "heikkinen") {
      std::cerr << "cib simulate: scenario: unknown \"" << *scenario << "\" (known: heikkinen, okamoto, tank, network)\n";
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
