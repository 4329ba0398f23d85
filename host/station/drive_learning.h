// Learning a station's drive from its sessions (`cib drive learn`): the adjusted alpha of every
// image, set against the angle its commanded microsteps stand for, measure the drive itself. The
// model (drive_model.h) is fitted by weighted least squares to all of them at once:
//
//   y_i = alpha_i - (deg(p_i) - deg(p_d))                       what the adjustment saw
//       = E(p_i) - E(p_d) + d_{s,b} + v_i                        weight 1 / sigma_alpha_i^2
//
// p_d is the position of the session's datum image (alpha held at 0), d_{s,b} an offset per
// session for each block but the datum's, and v_i the residual. Unknowns: the scale, a_k and b_k
// of `harmonics` harmonics of the worm's turn, the backlash when the stops were approached from
// both sides, the offsets. sigma and correlations are a posteriori (sigma0^2 N^-1).
//
// Each session is adjusted again from its project.json with every alpha prior removed (a session
// that ran with priors had its alpha pulled towards the nominal angles, which would hide the drive).
// A session is refused, with the reason, when: its directory lacks what learning needs
// (station.toml, project.json, frames.jsonl, session.json), it names no firmware (firmware.json)
// or another one than the rest, its drive geometry differs, its adjustment does not converge, or
// the firmware detected lost steps in it (FAULT_LOST_STEPS in events.jsonl: after a slipped belt
// the microsteps no longer say where the bar was). Learning needs at least one session left and
// 2 * harmonics + 1 distinct worm phases among its stops (equal stops whose spacing is a whole
// number of worm turns — 30 stops at 1:90 — see one phase only).
#ifndef CIB_STATION_DRIVE_LEARNING_H
#define CIB_STATION_DRIVE_LEARNING_H

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "station/drive_model.h"

namespace cib::station {

// Nothing could be learned: the message says why (every session's reason).
class DriveLearningError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DriveLearningOptions {
  int harmonics = 2;  // of the worm's turn, 1 .. 6
};

// One adjusted alpha used by the fit.
struct DriveObservation {
  std::string session, block, image;
  int64_t position = 0, datum = 0;  // microsteps
  int side = 1, datum_side = 1;     // the sides the stop and the datum were approached from (+1 / -1)
  bool datum_block = true;          // in the datum's block (no offset of its own)
  double y_deg = 0;                 // alpha - (deg(p) - deg(p_d))
  double sigma_deg = 0;             // sigma of the adjusted alpha
  double residual_deg = 0;          // v after the fit
};

struct DriveLearningSession {
  std::string dir;
  bool used = false;
  std::string refused;              // why not, when not used
  int images = 0;                   // alpha used from it
};

struct DriveLearning {
  DriveModel model;
  std::vector<DriveLearningSession> sessions;
  std::vector<DriveObservation> observations;
  std::vector<std::string> notes;   // e.g. "backlash: not observable (...)"
};

// Fit the drive model to the sessions (directories). Throws DriveLearningError when no session is
// usable or the stops cannot determine the harmonics.
DriveLearning LearnDrive(const std::vector<std::string>& session_dirs, const DriveLearningOptions& options);

// The least-squares fit itself, on given observations (sets their residual_deg): what LearnDrive
// does after reading the sessions, and what a truth comparison does with the emulator's truth.
// The model's device_id and sessions are left empty. notes gets what could not be estimated.
DriveModel FitDriveModel(std::vector<DriveObservation>* observations, const Drive& drive, int harmonics,
                         std::vector<std::string>* notes = nullptr);

// The truth a learning is tested against, for simulated sessions: the same fit to the bar's true
// errors at each stored frame's shutter press (SESSION/emulator-truth.jsonl, noise-free), relative
// to the datum stop I-00 as the adjustment measures them. Throws DriveLearningError when a session
// has no truth log or a frame has no press in it.
DriveModel TruthDriveModel(const std::vector<std::string>& session_dirs, const Drive& drive, int harmonics);

// The firmware identity a session recorded (SESSION/firmware.json, written by the session when the
// firmware identified itself); throws DriveLearningError naming the file when it is absent or names
// more than one device.
int64_t SessionDeviceId(const std::string& session_dir);

}  // namespace cib::station

#endif
