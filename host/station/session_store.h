// The session directory: everything an acquisition produces, written as it happens so that a crash
// loses at most the frame in flight, and read back by `cib resume`.
//
//   SESSION/manifest.json     cib-acquisition/1: id, creation time, plan, state (replaced atomically)
//   SESSION/station.toml      the configuration the session ran with
//   SESSION/frames/           frame images (written to a temporary name, then renamed)
//   SESSION/frames.jsonl      one JSON line per stored frame: block, stop, attempt, microsteps, alpha,
//                             MCU and host times, file (appended and fsync'ed)
//   SESSION/events.jsonl      flagged stops, orphan frames, faults, resets (appended and fsync'ed)
//   SESSION/project.json      cib-project/1 with the observations so far (replaced atomically)
//   SESSION/results/*.json    cib-result/1 per adjustment (replaced atomically)
//   SESSION/firmware.json     every identification of the firmware (replaced atomically): which
//                             station's drive the session measured
//
// "Atomically" is write to NAME.tmp, fsync, rename over NAME, fsync the directory: a reader sees the
// old or the new file, never half of one. A crash during an append leaves at most one partial last
// line in a .jsonl file; Load() ignores it and says so in its warnings.
#ifndef CIB_STATION_SESSION_STORE_H
#define CIB_STATION_SESSION_STORE_H

#include <cstdint>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cib::station {

class SessionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One stored frame, paired with its stop.
struct FrameRecord {
  int block = 0;               // 0 = I, 1 = II
  int stop = 0;                // stop index in the block
  int attempt = 0;             // shot attempt at this stop (0 first)
  int32_t position = 0;        // microsteps at exposure
  double alpha_deg = 0.0;      // alpha initial value: the drive's angle of the microsteps (deg)
  double alpha_sigma_deg = 0;  // the sigma of its prior (deg; 0 = no prior: drive_application.h)
  int64_t t_trigger_mcu_us = 0, t_exposure_mcu_us = 0;  // MCU times (us)
  int64_t t_exposure_host_us = 0;                       // exposure mapped to host time (us since epoch)
  std::string file;            // relative to the session directory, e.g. "frames/I-07.png": the one measured
  std::string image_id;        // id in cib-project/1, e.g. "I-07"
  std::vector<std::string> originals;  // the camera's own files, byte for byte ("frames/I-07.jpg", "frames/I-07.nef")
  nlohmann::json metadata = nlohmann::json::object();  // what the camera says of the frame (model, its file names, EXIF)
};

// One file of a stored frame.
struct FrameFile {
  std::string ext;             // "png", "jpg", "nef" (lower case)
  std::vector<uint8_t> bytes;
  bool original = false;       // the camera's own file (listed in FrameRecord::originals)
};

// The plan of a session: blocks and their stops (microsteps).
struct SessionPlan {
  std::vector<std::vector<int32_t>> stops;  // stops[block][k] = position of stop k (microsteps)
};

// What Load() found.
struct SessionState {
  std::string id;
  std::string state;                        // last state written ("block", "done", "fault", ...)
  SessionPlan plan;
  std::vector<FrameRecord> frames;          // in the order they were stored
  std::vector<std::string> warnings;        // e.g. a partial last line ignored
  // The stored frame of (block, stop), the last attempt that was stored; nullptr if none.
  const FrameRecord* FrameOf(int block, int stop) const;
  // First (block, stop) of the plan without a frame; false when every stop has one.
  bool NextStop(int* block, int* stop) const;
};

// What a session folder holds, counted from its files: a report says what is on disk, also after
// an abort, a fault or a resume (the counts cover every run of the session).
struct SessionCounts {
  int frames = 0;                     // frame records of frames.jsonl whose file exists
  int stops_with_frame = 0;           // distinct (block, stop) among them
  int stops_planned = 0;              // stops of the plan
  std::map<std::string, int> events;  // events.jsonl lines by kind ("reshoot", "flagged", "orphan_frame", ...)
  int Events(const std::string& kind) const;
};
SessionCounts CountSession(const std::string& dir);

// A session id is one plain name inside the sessions folder: letters, digits, '-', '_', '.', not
// starting with '.', at most 100 characters. Returns "" if it is one, otherwise what is wrong.
std::string SessionIdProblem(const std::string& id);

class SessionStore {
 public:
  // Create SESSION = root/id (fails if it exists or if the id is not a plain name, SessionIdProblem)
  // with its manifest and configuration copy.
  static SessionStore Create(const std::string& root, const std::string& id, const SessionPlan& plan,
                             const std::string& station_toml);
  // Open an existing session for appending (resume): a partial last line left by a crash in a
  // .jsonl file is cut off first (and the repair recorded in events.jsonl).
  static SessionStore OpenForAppend(const std::string& dir);
  // Read a session back; tolerant of a crash mid-write (see warnings).
  static SessionState Load(const std::string& dir);

  const std::string& dir() const { return dir_; }

  // Store the frame's files as frames/<image_id>[-a<attempt>].<ext> and record it: `file` is the
  // first, the one measured; the originals are listed. Every file is on disk before the record is,
  // so a record never points at a missing file. Returns the record as stored.
  FrameRecord StoreFrame(FrameRecord record, const std::vector<FrameFile>& files);
  // The same for one encoded image (e.g. PNG bytes).
  FrameRecord StoreFrame(FrameRecord record, const std::vector<uint8_t>& image, const std::string& ext);
  // Append an event (flagged stop, orphan frame, fault, reset ...) with its kind and fields.
  void RecordEvent(const std::string& kind, nlohmann::json fields);
  // Replace the manifest's state.
  void SetState(const std::string& state);
  // Replace the manifest's plan (the stops corrected through the drive model, before the first one).
  void SetPlan(const SessionPlan& plan);
  // Replace project.json / results/<name>.json.
  void WriteProject(const nlohmann::json& project);
  void WriteResult(const std::string& name, const nlohmann::json& result);

 private:
  explicit SessionStore(std::string dir) : dir_(std::move(dir)) {}
  static SessionStore Open(const std::string& dir);  // read the manifest
  void WriteManifest();
  std::string dir_;
  nlohmann::json manifest_;
};

// What the firmware said of itself when it identified (identify_reply).
struct FirmwareIdentity {
  int64_t device_id = 0, boot_id = 0, build_id = 0;
  int port = 0, firmware_version = 0;
};

// SESSION/firmware.json ("cib-firmware/1"): {"identities": [{"device_id": "0x...", "boot_id": ...,
// "build_id": ..., "port": ..., "firmware_version": ...}, ...]}, one entry per identification (a
// reset re-identifies). Add() may be called from the link's thread.
class FirmwareRecord {
 public:
  explicit FirmwareRecord(std::string session_dir) : path_(std::move(session_dir) + "/firmware.json") {}
  void Add(const FirmwareIdentity& identity);

 private:
  std::string path_;
  std::mutex mu_;
  nlohmann::json doc_ = {{"format", "cib-firmware/1"}, {"identities", nlohmann::json::array()}};
};
// The identities a session recorded; throws SessionError when the file is missing or damaged.
std::vector<FirmwareIdentity> LoadFirmwareRecord(const std::string& session_dir);

// Write bytes to path atomically (tmp, fsync, rename, fsync of the directory).
void WriteFileAtomic(const std::string& path, const std::string& bytes);
// Append one line and fsync.
void AppendLineDurable(const std::string& path, const std::string& line);

}  // namespace cib::station

#endif
