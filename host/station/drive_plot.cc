#include "drive_plot.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "plot/plot.h"

namespace cib::station {
namespace {

constexpr double kArcmin = 60.0;  // arcminutes per degree: the plots' unit

// The worm's phase of a position (degrees, 0 .. 360).
double PhaseDeg(int64_t position, int32_t m) {
  const int64_t r = ((position % m) + m) % m;
  return 360.0 * static_cast<double>(r) / m;
}

struct Points {
  std::vector<double> x, y, sigma;
};

}  // namespace

void PlotDriveLearning(const DriveLearning& learning, const std::string& png_path) {
  const DriveModel& model = learning.model;
  const int32_t m = model.drive.microsteps_per_rev;
  std::map<std::pair<std::string, std::string>, double> offset;
  for (const DriveBlockOffset& o : model.offsets) offset[{o.session, o.block}] = o.value_deg;
  // Per session: the periodic error seen (the fitted scale and offsets taken off), and the residuals.
  std::map<std::string, Points> seen, residual;
  for (const DriveObservation& o : learning.observations) {
    auto it = offset.find({o.session, o.block});
    const double non_periodic = model.scale * (model.drive.Degrees(o.position) - model.drive.Degrees(o.datum)) +
                                (it == offset.end() ? 0.0 : it->second) - model.PeriodicDeg(o.datum);
    const double x = PhaseDeg(o.position, m);
    const std::string name = std::filesystem::path(o.session).filename().string();
    seen[name].x.push_back(x);
    seen[name].y.push_back((o.y_deg - non_periodic) * kArcmin);
    seen[name].sigma.push_back(o.sigma_deg * kArcmin);
    residual[name].x.push_back(x);
    residual[name].y.push_back(-o.residual_deg * kArcmin);  // observed minus model
    residual[name].sigma.push_back(o.sigma_deg * kArcmin);
  }
  std::vector<double> cx, cy;
  for (int i = 0; i <= 360; ++i) {
    cx.push_back(i);
    cy.push_back(model.PeriodicDeg(static_cast<int64_t>(std::llround(i / 360.0 * m))) * kArcmin);
  }
  plot::Figure f("drive " + DeviceIdText(model.device_id) + ": alpha error against the worm's phase", 1000, 820);
  plot::Axes& top = f.Add("periodic error: adjusted alpha with the fitted scale and block offsets taken off",
                          "phase of the worm's turn (degrees, 0 = home)", "alpha error (arcmin)");
  for (auto& [name, p] : seen) top.ErrorBars(name + " (alpha ± 1σ)", p.x, p.y, p.sigma);
  top.Line("fitted, " + std::to_string(model.harmonics.size()) + " harmonics", cx, cy).width = 2.5;
  char note[160];
  for (const DriveHarmonic& h : model.harmonics) {
    std::snprintf(note, sizeof note, "harmonic %d: %.3f' at %+.1f°", h.k, h.AmplitudeDeg() * kArcmin, h.PhaseDeg());
    top.notes.push_back(note);
  }
  top.x_range = plot::Range{0, 360};
  plot::Axes& bottom = f.Add("residuals of the fit", "phase of the worm's turn (degrees, 0 = home)", "residual (arcmin)");
  for (auto& [name, p] : residual) bottom.ErrorBars(name, p.x, p.y, p.sigma);
  bottom.x_range = plot::Range{0, 360};
  std::snprintf(note, sizeof note, "RMS %.3f' after, %.2f' before", model.rms_after_deg * kArcmin, model.rms_before_deg * kArcmin);
  bottom.notes.push_back(note);
  std::snprintf(note, sizeof note, "mean σ of the adjusted alpha %.3f'", model.mean_alpha_sigma_deg * kArcmin);
  bottom.notes.push_back(note);
  std::string base = png_path;
  if (base.size() > 4 && base.substr(base.size() - 4) == ".png") base.resize(base.size() - 4);
  plot::Write(f, base, plot::kPng);
}

}  // namespace cib::station
