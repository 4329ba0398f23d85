// Station configuration: the TOML file an operator edits (see docs/station.md for every key).
// Loading validates every value; an error is one line naming the file, the key and the problem,
// e.g. "station.toml: mechanics.gear_ratio: must be an integer in 1 .. 10000 (got -3)".
#ifndef CIB_STATION_STATION_CONFIG_H
#define CIB_STATION_STATION_CONFIG_H

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "bus/bus_key.h"
#include "drive_application.h"
#include "capture/camera_setting.h"
#include "units.h"

namespace cib::station {

// Invalid configuration: what() is the one-line message; key() the offending key.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& key, const std::string& message) : std::runtime_error(message), key_(key) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

struct StationConfig {
  // [station] which serial port: "auto" (by USB ids), or a path (a pty for the emulator or QEMU).
  std::string port = "auto";
  int usb_vid = -1, usb_pid = -1;  // -1: any
  std::string usb_serial;          // empty: any

  // [mechanics]
  Drive drive;                        // microsteps_per_rev, gear_ratio
  double max_speed_deg_s = 30.0;      // bar speed (deg/s)
  double acceleration_deg_s2 = 60.0;  // (deg/s^2)
  double jerk_deg_s3 = 0.0;           // (deg/s^3); 0 = trapezoidal profile
  double step_pulse_us = 2.0;         // STEP high time (us)
  double backlash_takeup_deg = 0.5;   // overshoot before each stop (deg)
  int approach_direction = 1;         // +1 / -1

  // [homing]
  int homing_direction = -1;
  double homing_fast_deg_s = 10.0, homing_slow_deg_s = 1.0;
  double homing_backoff_deg = 2.0;
  double home_offset_deg = 0.0;         // bar angle of the switch edge (deg)
  double home_debounce_ms = 5.0;
  double lost_steps_threshold_deg = 0.05;

  // [trigger]
  bool trigger_usb = false;             // mode = "usb": the host triggers a gphoto2 camera at each stop;
                                        // "cable" (false): the firmware's shutter line
  double trigger_pulse_ms = 100.0;
  double focus_lead_ms = 0.0;           // 0: no focus line
  double min_trigger_interval_ms = 500.0;
  double settle_ms = 500.0;
  double exposure_timeout_ms = 1000.0;  // 0: no flash-sync feedback
  int trigger_retries = 2;

  // [safety]
  double heartbeat_timeout_ms = 2000.0;  // 0: off
  double motor_idle_timeout_s = 60.0;    // 0: never

  // [camera] "synthetic", "gphoto2:" / "gphoto2:MODEL" / "gphoto2:usb:BUS,DEV", "aravis:[DEVICE-ID]",
  // "v4l2:/dev/videoN",
  // "gstreamer:PIPELINE", "files:DIR"
  std::string camera_source = "synthetic";
  bool keep_on_card = false;             // gphoto2: captures stay on the camera's card (else RAM, or deleted)
  double busy_timeout_s = 10.0;          // a camera busy or silent longer than this stops the session
  std::string scene;                     // scene file of the synthetic camera ("" = built-in default)
  double frame_timeout_ms = 5000.0;      // a trigger with no frame after this is re-shot
  int max_reshoots = 3;                  // per stop, then the stop is flagged
  std::string trigger_line = "Line0";    // aravis: the camera's input the shutter line is wired to
  capture::CameraSetting exposure_us;    // aravis: microseconds, "auto", or as the camera is
  capture::CameraSetting gain;           // aravis: the camera's unit (dB on most), "auto", or as it is

  // [blocks]
  int stops_per_block = 30;
  int blocks = 2;                        // 1 or 2 (block II after turning the camera 180 deg)
  int block_direction = 1;
  std::vector<double> positions_deg;     // explicit stop angles (deg); empty = equal spacing

  // [output]
  std::string output_folder = "sessions";

  // [bus]
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  std::string bus_key_file;  // the station's key (bus/bus_key.h); "" = bus::DefaultBusKeyPath()

  // [http] the operator's page served by cibd (host/web/web_server.h)
  std::string http_listen = "127.0.0.1:8080";  // ADDRESS:PORT, or "off"
  int http_max_viewers = 64;                   // live streams at once
  std::string http_notify;                     // apprise URL(s) told of block solutions and faults ("" = none)

  // [drive] the learned drive model (`cib drive learn`, station/drive_model.h) and how sessions use it
  std::string drive_models = "drive-models";  // its folder, relative to the folder of station.toml
  double alpha_prior_deg = -1;   // sigma of alpha priors: -1 = the model's when there is one, else
                                 // the drive's resolution; 0 = none; > 0 = this sigma (deg)
  bool correct_stops = true;     // command the model's corrected stop targets when there is a model

  // Not a key: the folder of the station.toml this came from ("" when parsed from text).
  std::string config_dir;
  // Not a key: what the session applies of the learned drive model, chosen once the firmware has
  // identified itself (RunSession: ChooseAppliedDrive, drive_application.h). Default-constructed:
  // the nominal drive and no priors, until something chooses.
  AppliedDrive applied_drive;
};

// The station's bus key ([bus] key_file or the default), made on first use. Throws ConfigError
// (key bus.key_file) naming the file and the fix when it cannot be used (e.g. readable by others).
bus::BusKey LoadStationKey(const StationConfig& config);

// The station's models folder (absolute or relative to config_dir); "" when the configuration came
// from no file (then no model is kept or used).
std::string DriveModelsDir(const StationConfig& config);

// Parse and validate a TOML document; `origin` names it in error messages (a file name).
StationConfig ParseStationConfig(const std::string& toml_text, const std::string& origin);
// Read, parse and validate a TOML file.
StationConfig LoadStationConfig(const std::string& path);
// The configuration as a TOML document, every key with its value (defaults included; a camera
// setting left to the camera and an empty positions list are left out, as they mean that), which
// ParseStationConfig reads back to the same configuration: what a session records it ran with.
std::string StationConfigToml(const StationConfig& config);

}  // namespace cib::station

#endif
