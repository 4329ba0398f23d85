// How a session uses its station's learned drive model (drive_model.h), decided once the firmware
// has said who it is:
//
//  * stop targets: the microstep whose angle through the model is nearest the stop's nominal angle
//    (always approached from the same side, as before: the firmware's take-up);
//  * each image's initial alpha: the model's angle of the commanded microstep, not the nominal one;
//  * alpha priors: every alpha a weighted observation with the model's residual sigma.
//
// Angles are measured from the datum, the first stop of the first block (the adjustment holds its
// alpha at 0). Without a model everything is as the nominal drive says and the priors have the
// drive's resolution as their sigma, as before there was a model (sparse sessions need them to
// determine alpha at all; the report says that this is not the drive's accuracy), unless
// station.toml sets [drive] alpha_prior_deg.
// The choice and where each number came from go into the session's report.
#ifndef CIB_STATION_DRIVE_APPLICATION_H
#define CIB_STATION_DRIVE_APPLICATION_H

#include <cstdint>
#include <optional>
#include <string>

#include "station/drive_model.h"
#include "station/units.h"

namespace cib::station {

struct StationConfig;

struct AppliedDrive {
  std::optional<DriveModel> model;   // the station's model, when it has one and it is used
  bool correct_stops = false;        // stop targets through the model
  int64_t datum = 0;                 // the datum's position (microsteps): the first stop
  double alpha_prior_deg = 0;        // sigma of the alpha priors, 0 = none
  std::string model_source;          // one line: which model, or why none
  std::string prior_source;          // one line: where the prior's sigma came from

  // The position to command for angle_deg from the datum: through the model when it corrects stops,
  // else the nominal drive's.
  int32_t Target(const Drive& drive, double angle_deg) const;
  // The initial alpha of an image shot at position (deg): the model's angle, or the nominal one.
  double AlphaDeg(const Drive& drive, int64_t position) const;
};

// The drive a session of config applies, for the firmware device_id (nullopt: it did not identify):
// the model of the station's models folder (or `saved`, the copy a resumed session keeps), and the
// configuration's choices. A models folder that does not exist means no model (nothing learned).
// Throws DriveModelError for a damaged model file or one learned on another drive geometry.
AppliedDrive ChooseAppliedDrive(const StationConfig& config, std::optional<int64_t> device_id,
                                const std::optional<DriveModel>& saved, int64_t datum);

}  // namespace cib::station

#endif
