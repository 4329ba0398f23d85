#include "drive_application.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "station/station_config.h"

namespace cib::station {

int32_t AppliedDrive::Target(const Drive& drive, double angle_deg) const {
  if (model && correct_stops) return model->TargetFor(angle_deg, datum);
  return static_cast<int32_t>(drive.Microsteps(angle_deg + drive.Degrees(datum)));
}

double AppliedDrive::AlphaDeg(const Drive& drive, int64_t position) const {
  if (model) return drive.Degrees(datum) + model->AngleDeg(position, datum);
  return drive.Degrees(position);
}

AppliedDrive ChooseAppliedDrive(const StationConfig& config, std::optional<int64_t> device_id,
                                const std::optional<DriveModel>& saved, int64_t datum) {
  AppliedDrive a;
  a.datum = datum;
  const std::string dir = DriveModelsDir(config);
  std::error_code ec;
  if (saved) {
    a.model = saved;
    a.model_source = "the model this session started with (drive-model.json)";
  } else if (dir.empty()) {
    a.model_source = "none: no station.toml, so no models folder";
  } else if (!std::filesystem::is_directory(dir, ec)) {
    a.model_source = "none: no models folder " + dir + " (`cib drive learn` makes it)";
  } else if (!device_id) {
    a.model_source = "none: the firmware did not identify itself in time";
  } else if ((a.model = LoadDriveModel(dir, *device_id))) {
    a.model_source = DriveModelPath(dir, *device_id);
  } else {
    a.model_source = "none learned for firmware " + DeviceIdText(*device_id) + " (" + dir + "; `cib drive learn`)";
  }
  if (a.model) {
    const Drive& m = a.model->drive;
    if (m.microsteps_per_rev != config.drive.microsteps_per_rev || m.gear_ratio != config.drive.gear_ratio)
      throw DriveModelError(a.model_source + ": learned on " + std::to_string(m.microsteps_per_rev) + " x 1:" +
                            std::to_string(m.gear_ratio) + ", the station is " +
                            std::to_string(config.drive.microsteps_per_rev) + " x 1:" +
                            std::to_string(config.drive.gear_ratio) + ": learn it again");
    a.model_source += ", learned " + a.model->learned_utc + " from " + std::to_string(a.model->sessions.size()) +
                      " session(s)";
    a.correct_stops = config.correct_stops;
  }
  char buf[160];
  if (config.alpha_prior_deg >= 0) {
    a.alpha_prior_deg = config.alpha_prior_deg;
    std::snprintf(buf, sizeof buf, "station.toml [drive] alpha_prior_deg = %g", config.alpha_prior_deg);
    a.prior_source = config.alpha_prior_deg > 0 ? buf : std::string(buf) + ": none";
  } else if (a.model) {
    a.alpha_prior_deg = a.model->sigma_deg;
    std::snprintf(buf, sizeof buf, "the drive model's residual sigma (%.5f deg = %.2f\")", a.model->sigma_deg,
                  a.model->sigma_deg * 3600.0);
    a.prior_source = buf;
  } else {
    // As the station did before it could learn: sparse sessions (few stops, little overlap) need the
    // priors to determine alpha at all, though the resolution says nothing of the drive's accuracy.
    a.alpha_prior_deg = config.drive.ResolutionDeg();
    std::snprintf(buf, sizeof buf,
                  "the drive's resolution (%.5f deg): no drive model learned, so not the drive's accuracy "
                  "(`cib drive learn`)",
                  a.alpha_prior_deg);
    a.prior_source = buf;
  }
  return a;
}

}  // namespace cib::station
