// The learned model of a station's drive ("cib-drive-model/1"): where the bar really is at a
// commanded position, beyond the nominal conversion of units.h. `cib drive learn` fits it
// (drive_learning.h) to the adjusted alpha of sessions; it is kept per station, by the firmware's
// device_id, in the models folder of the station's configuration ([drive] models); a session with a
// model commands corrected stop targets, starts each image at the model's alpha and adds the alpha
// as an observation weighted with the model's residual sigma.
//
// The model, in degrees of the bar, for a position p (microsteps from home) with the worm's phase
// psi = 2 pi p / M (M = microsteps_per_rev: one worm turn per motor turn):
//
//   E(p) = s * deg(p) + sum_k [ a_k cos(k psi) + b_k sin(k psi) ]        the drive's angle error
//   theta(p) = deg(p) - deg(p_d) + E(p) - E(p_d)                          the bar's angle from p_d
//
// deg(p) is Drive::Degrees (the nominal ratio), s the ratio's scale error, a_k, b_k the periodic
// error's harmonics. Only differences of E are observable: an adjustment holds alpha of the first
// image of its first block at 0 (its datum), so the bar's angle at home — the home offset — is the
// datum and theta is measured from the datum's position p_d. What remains constant within a block
// (block II's camera, turned on the bar, sits a little off the bar's line) is a per-block offset of
// the learning, not part of the drive. Backlash: every stop is approached from the same side (the
// firmware's take-up), so it is a constant too; the model carries it only when the sessions had
// stops approached from both sides (then theta of a stop approached from side +-1 adds +-beta/2).
#ifndef CIB_STATION_DRIVE_MODEL_H
#define CIB_STATION_DRIVE_MODEL_H

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "station/units.h"

namespace cib::station {

class DriveModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DriveHarmonic {
  int k = 1;                           // multiple of the worm's turn
  double cos_deg = 0, sin_deg = 0;     // a_k, b_k
  double sigma_cos_deg = 0, sigma_sin_deg = 0;
  double AmplitudeDeg() const;         // sqrt(a^2 + b^2)
  double PhaseDeg() const;             // phi with a cos + b sin = A sin(k psi + phi)
};

// A constant of one block of one session (not part of the drive; reported with the fit).
struct DriveBlockOffset {
  std::string session, block;
  double value_deg = 0, sigma_deg = 0;
};

struct DriveModel {
  int64_t device_id = 0;               // the firmware's identify_reply.device_id
  Drive drive;                         // the nominal geometry it was learned on
  double scale = 0, sigma_scale = 0;   // s (dimensionless)
  std::vector<DriveHarmonic> harmonics;
  bool backlash_estimated = false;     // only with stops approached from both sides
  double backlash_deg = 0, sigma_backlash_deg = 0;
  double sigma_deg = 0;                // residual sigma of the fit: the sigma of alpha priors
  double rms_before_deg = 0;           // RMS of (adjusted alpha - commanded angle)
  double rms_after_deg = 0;            // RMS of the fit's residuals
  double mean_alpha_sigma_deg = 0;     // mean sigma of the adjusted alpha learned from
  double sigma0 = 0;                   // a-posteriori sigma0 of the fit (weights 1 / sigma_alpha^2)
  int observations = 0, unknowns = 0;
  std::string learned_utc;             // "2026-12-18T10:00:00Z"
  std::vector<std::string> sessions;   // what it was learned from
  std::vector<DriveBlockOffset> offsets;
  std::vector<std::string> parameter_names;    // order of the correlation matrix
  std::vector<std::vector<double>> correlation;

  // The periodic part of E at position p (degrees).
  double PeriodicDeg(int64_t position) const;
  // E(p) (degrees).
  double ErrorDeg(int64_t position) const;
  // theta(p): the bar's angle at p from the datum position (degrees).
  double AngleDeg(int64_t position, int64_t datum) const;
  // The position whose theta is nearest to angle_deg (the corrected stop target).
  int32_t TargetFor(double angle_deg, int64_t datum) const;

  nlohmann::json ToJson() const;
  // Throws DriveModelError naming origin and the field.
  static DriveModel FromJson(const nlohmann::json& doc, const std::string& origin);
};

// A station's models folder holds one file per firmware: DIR/<device id, 16 hex digits>.json.
std::string DriveModelPath(const std::string& dir, int64_t device_id);
// The model of device_id in dir, if there is one (a damaged file is an error, never ignored).
std::optional<DriveModel> LoadDriveModel(const std::string& dir, int64_t device_id);
// Write it atomically; creates dir. Returns the path.
std::string SaveDriveModel(const std::string& dir, const DriveModel& model);
// "0x0000000000000001"
std::string DeviceIdText(int64_t device_id);

}  // namespace cib::station

#endif
