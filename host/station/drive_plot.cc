#include "drive_plot.h"

#include <plplot.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <vector>

namespace cib::station {
namespace {

constexpr double kArcmin = 60.0;  // arcminutes per degree: the plots' unit

// The worm's phase of a position (degrees, 0 .. 360).
double PhaseDeg(int64_t position, int32_t m) {
  const int64_t r = ((position % m) + m) % m;
  return 360.0 * static_cast<double>(r) / m;
}

struct Series {
  std::vector<PLFLT> x, y, lo, hi;
};

void Limits(const std::vector<Series>& series, const std::vector<PLFLT>& curve, PLFLT* lo, PLFLT* hi) {
  *lo = 1e300;
  *hi = -1e300;
  for (const Series& s : series)
    for (size_t i = 0; i < s.y.size(); ++i) {
      *lo = std::min(*lo, s.lo[i]);
      *hi = std::max(*hi, s.hi[i]);
    }
  for (PLFLT v : curve) {
    *lo = std::min(*lo, v);
    *hi = std::max(*hi, v);
  }
  const PLFLT pad = 0.08 * std::max<PLFLT>(*hi - *lo, 1e-3);
  *lo -= pad;
  *hi += pad;
}

void DrawSeries(const std::vector<Series>& series) {
  const PLINT colours[] = {9, 1, 3, 13, 8, 11};
  for (size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    plcol0(colours[k % 6]);
    const PLINT n = static_cast<PLINT>(s.x.size());
    plerry(n, s.x.data(), s.lo.data(), s.hi.data());
    plpoin(n, s.x.data(), s.y.data(), 17);
  }
}

}  // namespace

void PlotDriveLearning(const DriveLearning& learning, const std::string& png_path) {
  const DriveModel& model = learning.model;
  const int32_t m = model.drive.microsteps_per_rev;
  // Per session: the periodic error seen (the fitted non-periodic parts taken off) and the residuals.
  std::map<std::string, size_t> index;
  std::vector<Series> seen, residual;
  std::vector<std::string> names;
  std::map<std::pair<std::string, std::string>, double> offset;
  for (const DriveBlockOffset& o : model.offsets) offset[{o.session, o.block}] = o.value_deg;
  for (const DriveObservation& o : learning.observations) {
    if (!index.count(o.session)) {
      index[o.session] = seen.size();
      seen.emplace_back();
      residual.emplace_back();
      names.push_back(std::filesystem::path(o.session).filename().string());
    }
    Series& s = seen[index[o.session]];
    Series& r = residual[index[o.session]];
    auto it = offset.find({o.session, o.block});
    const double non_periodic = model.scale * (model.drive.Degrees(o.position) - model.drive.Degrees(o.datum)) +
                                (it == offset.end() ? 0.0 : it->second) - model.PeriodicDeg(o.datum);
    const double x = PhaseDeg(o.position, m);
    const double z = (o.y_deg - non_periodic) * kArcmin, e = o.sigma_deg * kArcmin;
    s.x.push_back(x);
    s.y.push_back(z);
    s.lo.push_back(z - e);
    s.hi.push_back(z + e);
    const double v = -o.residual_deg * kArcmin;  // observed minus model
    r.x.push_back(x);
    r.y.push_back(v);
    r.lo.push_back(v - e);
    r.hi.push_back(v + e);
  }
  std::vector<PLFLT> cx, cy;
  for (int i = 0; i <= 360; ++i) {
    cx.push_back(i);
    cy.push_back(model.PeriodicDeg(static_cast<int64_t>(std::llround(i / 360.0 * m))) * kArcmin);
  }
  std::error_code ec;
  std::filesystem::remove(png_path, ec);
  plsdev("pngcairo");
  plsfnam(png_path.c_str());
  plsetopt("geometry", "1100x850");
  plscolbg(255, 255, 255);  // white paper, black ink (colour 15)
  plscol0(15, 0, 0, 0);
  plinit();
  // Top: the periodic error and the fitted curve.
  pladv(0);
  plvpor(0.09, 0.97, 0.55, 0.92);
  PLFLT lo, hi;
  Limits(seen, cy, &lo, &hi);
  plwind(0, 360, lo, hi);
  plcol0(15);
  plbox("bcgnst", 45, 0, "bcgnstv", 0, 0);
  char title[256];
  std::snprintf(title, sizeof title, "drive %s: alpha error against the worm's phase (%d harmonics, sigma %.2f')",
                DeviceIdText(model.device_id).c_str(), static_cast<int>(model.harmonics.size()),
                model.sigma_deg * kArcmin);
  pllab("", "periodic error (arcmin)", title);
  DrawSeries(seen);
  plcol0(15);
  plwidth(2.0);
  plline(static_cast<PLINT>(cx.size()), cx.data(), cy.data());
  plwidth(1.0);
  // Legend as text in the top panel: the colours are the sessions, the line the fit.
  for (size_t k = 0; k < names.size(); ++k) {
    const PLINT colours[] = {9, 1, 3, 13, 8, 11};
    plcol0(colours[k % 6]);
    plmtex("t", -1.5 - 1.3 * static_cast<double>(k), 0.02, 0.0, ("* " + names[k]).c_str());
  }
  plcol0(15);
  plmtex("t", -1.5, 0.98, 1.0, "line: fitted periodic error");
  // Bottom: residuals of the fit.
  plvpor(0.09, 0.97, 0.08, 0.42);
  Limits(residual, {}, &lo, &hi);
  plwind(0, 360, lo, hi);
  plbox("bcgnst", 45, 0, "bcgnstv", 0, 0);
  char sub[256];
  std::snprintf(sub, sizeof sub, "residuals after the fit: RMS %.2f' (before %.2f'), mean sigma of alpha %.2f'",
                model.rms_after_deg * kArcmin, model.rms_before_deg * kArcmin, model.mean_alpha_sigma_deg * kArcmin);
  pllab("phase of the worm's turn (degrees, 0 = home)", "residual (arcmin)", sub);
  DrawSeries(residual);
  plend();
  if (!std::filesystem::exists(png_path) || std::filesystem::file_size(png_path) == 0)
    throw std::runtime_error(png_path + ": PLplot could not write the plot (is the cairo driver installed?)");
}

}  // namespace cib::station
