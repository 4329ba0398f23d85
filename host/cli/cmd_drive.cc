// `cib drive learn SESSION...`: fit the station's drive model (worm periodic error, ratio scale,
// block offsets; backlash when observable) to the adjusted alpha of sessions, print it with its
// sigma, correlations and the residual RMS before and after, draw the periodic error against the
// worm's phase, and keep the model in the station's configuration, by the firmware's identity.
// `cib drive show` prints a kept model. See docs/drive.md.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "station/drive_learning.h"
#include "station/drive_model.h"
#include "station/drive_plot.h"
#include "station/station_config.h"

namespace {

using cib::station::DriveLearning;
using cib::station::DriveModel;

struct DriveOptions {
  std::vector<std::string> sessions;
  std::string config_path, models_dir, plot_path, json_path;
  int harmonics = 2;
  bool dry_run = false;
};

std::string Arcmin(double deg, double sigma_deg) {
  char b[64];
  std::snprintf(b, sizeof b, "%+.3f' +- %.3f'", deg * 60.0, sigma_deg * 60.0);
  return b;
}

// The models folder: --models, else the [drive] models of --config.
std::string ModelsDir(const DriveOptions& o) {
  if (!o.models_dir.empty()) return o.models_dir;
  if (o.config_path.empty()) return "";
  return cib::station::DriveModelsDir(cib::station::LoadStationConfig(o.config_path));
}

void PrintModel(const DriveModel& m, std::ostream& out) {
  out << "  station (firmware)  " << cib::station::DeviceIdText(m.device_id) << ", " << m.drive.microsteps_per_rev
      << " microsteps x 1:" << m.drive.gear_ratio << ", worm turn = " << m.drive.microsteps_per_rev << " microsteps = "
      << 360.0 / m.drive.gear_ratio << " deg of the bar\n";
  char b[256];
  std::snprintf(b, sizeof b, "  ratio scale         %+.3e +- %.1e (%+.3f' over a revolution)\n", m.scale, m.sigma_scale,
                m.scale * 360.0 * 60.0);
  out << b;
  for (const auto& h : m.harmonics) {
    // Propagated sigma of the amplitude (the correlation of a and b of one harmonic is small).
    const double a = h.AmplitudeDeg();
    const double sa = a > 0 ? std::hypot(h.cos_deg * h.sigma_cos_deg, h.sin_deg * h.sigma_sin_deg) / a : 0.0;
    std::snprintf(b, sizeof b, "  harmonic %d          amplitude %.3f' +- %.3f', phase %+.1f deg (cos %s, sin %s)\n", h.k,
                  a * 60.0, sa * 60.0, h.PhaseDeg(), Arcmin(h.cos_deg, h.sigma_cos_deg).c_str(),
                  Arcmin(h.sin_deg, h.sigma_sin_deg).c_str());
    out << b;
  }
  if (m.backlash_estimated) out << "  backlash            " << Arcmin(m.backlash_deg, m.sigma_backlash_deg) << "\n";
  for (const auto& o : m.offsets)
    out << "  offset of block " << o.block << "  " << Arcmin(o.value_deg, o.sigma_deg) << "  (" << o.session << ")\n";
  std::snprintf(b, sizeof b,
                "  residual RMS        before %.4f deg (%.2f'), after %.4f deg (%.2f'); mean sigma of the adjusted "
                "alpha %.4f deg\n",
                m.rms_before_deg, m.rms_before_deg * 60, m.rms_after_deg, m.rms_after_deg * 60, m.mean_alpha_sigma_deg);
  out << b;
  std::snprintf(b, sizeof b, "  alpha prior sigma   %.4f deg (%.2f'): the residual sigma of the fit, %d alpha, %d unknowns, "
                "sigma0 %.2f\n", m.sigma_deg, m.sigma_deg * 60, m.observations, m.unknowns, m.sigma0);
  out << b;
  std::string corr;
  for (size_t i = 0; i < m.correlation.size(); ++i)
    for (size_t j = i + 1; j < m.correlation.size(); ++j)
      if (std::abs(m.correlation[i][j]) > 0.5) {
        std::snprintf(b, sizeof b, "%s%s/%s %+.2f", corr.empty() ? "" : ", ", m.parameter_names[i].c_str(),
                      m.parameter_names[j].c_str(), m.correlation[i][j]);
        corr += b;
      }
  out << "  correlations > 0.5  " << (corr.empty() ? "none" : corr) << "\n";
}

int Learn(const DriveOptions& o) {
  const std::string models = ModelsDir(o);
  if (models.empty() && !o.dry_run)
    throw std::invalid_argument("say where the station keeps its drive model: --config station.toml (its [drive] "
                                "models folder) or --models DIR, or --dry-run");
  cib::station::DriveLearningOptions lo;
  lo.harmonics = o.harmonics;
  DriveLearning l;
  try {
    l = cib::station::LearnDrive(o.sessions, lo);
  } catch (const cib::station::DriveLearningError& e) {
    std::cerr << "cib drive learn: " << e.what() << "\n";
    return cib::cli::kExitInvalidInput;
  }
  for (const auto& s : l.sessions)
    std::cout << (s.used ? "  learning from " : "  refused ") << s.dir << ": "
              << (s.used ? std::to_string(s.images) + " adjusted alpha" : s.refused) << "\n";
  std::cout << "drive model\n";
  PrintModel(l.model, std::cout);
  for (const std::string& n : l.notes) std::cout << "  " << n << "\n";
  if (!o.dry_run) {
    const std::string path = cib::station::SaveDriveModel(models, l.model);
    std::cout << "model: " << path << " (sessions of firmware " << cib::station::DeviceIdText(l.model.device_id)
              << " use it from now on)\n";
  }
  std::string plot = o.plot_path;
  if (plot.empty() && !o.dry_run) {
    plot = cib::station::DriveModelPath(models, l.model.device_id);
    plot = plot.substr(0, plot.size() - 5) + ".png";
  }
  if (!plot.empty()) {
    cib::station::PlotDriveLearning(l, plot);
    std::cout << "plot: " << plot << "\n";
  }
  if (!o.json_path.empty()) {
    nlohmann::json j = {{"model", l.model.ToJson()}, {"sessions", nlohmann::json::array()}, {"notes", l.notes}};
    for (const auto& s : l.sessions) j["sessions"].push_back({{"dir", s.dir}, {"used", s.used}, {"refused", s.refused}, {"images", s.images}});
    nlohmann::json obs = nlohmann::json::array();
    for (const auto& x : l.observations)
      obs.push_back({{"session", x.session}, {"image", x.image}, {"position", x.position}, {"datum", x.datum},
                     {"y", x.y_deg}, {"sigma", x.sigma_deg}, {"residual", x.residual_deg}});
    j["observations"] = obs;
    std::ofstream(o.json_path) << j.dump(1) << "\n";
  }
  int refused = 0;
  for (const auto& s : l.sessions) refused += !s.used;
  return refused ? cib::cli::kExitNotConverged : cib::cli::kExitOk;
}

cib::cli::CommandRegistrar drive_reg("drive", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("drive", cib::cli::Summary("drive"));
  cmd->require_subcommand(1);
  auto o = std::make_shared<DriveOptions>();
  auto* learn = cmd->add_subcommand("learn", "fit the drive model to the adjusted alpha of sessions and keep it");
  learn->add_option("sessions", o->sessions, "session directories")->required()->check(CLI::ExistingDirectory);
  learn->add_option("--config,-c", o->config_path, "station configuration (its [drive] models folder keeps the model)")
      ->check(CLI::ExistingFile);
  learn->add_option("--models", o->models_dir, "the models folder (instead of --config's)");
  learn->add_option("--harmonics", o->harmonics, "harmonics of the worm's turn to fit")->check(CLI::Range(1, 6))->capture_default_str();
  learn->add_option("--plot", o->plot_path, "PNG of the periodic error against the worm's phase (default: beside the model)");
  learn->add_option("--json", o->json_path, "write the model, the sessions and every alpha used as JSON");
  learn->add_flag("--dry-run", o->dry_run, "fit and print, keep nothing");
  auto* show = cmd->add_subcommand("show", "print the drive model kept for a firmware");
  auto device = std::make_shared<std::string>();
  show->add_option("device", *device, "the firmware's device id (hex, as `cib drive learn` prints it)")->required();
  show->add_option("--config,-c", o->config_path, "station configuration")->check(CLI::ExistingFile);
  show->add_option("--models", o->models_dir, "the models folder");
  return [=]() -> int {
    if (learn->parsed()) return Learn(*o);
    const std::string models = ModelsDir(*o);
    if (models.empty()) throw std::invalid_argument("--config or --models: where the station keeps its models");
    char* end = nullptr;
    const int64_t id = static_cast<int64_t>(std::strtoull(device->c_str(), &end, 16));
    if (end && *end) throw std::invalid_argument("device: not a hex number (\"" + *device + "\")");
    const auto m = cib::station::LoadDriveModel(models, id);
    if (!m) {
      std::cerr << "cib drive show: no model of " << cib::station::DeviceIdText(id) << " in " << models << "\n";
      return cib::cli::kExitInvalidInput;
    }
    std::cout << "drive model learned " << m->learned_utc << " from " << m->sessions.size() << " session(s)\n";
    PrintModel(*m, std::cout);
    return cib::cli::kExitOk;
  };
});

}  // namespace
