#include "session_store.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace cib::station {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

[[noreturn]] void Fail(const std::string& what, const std::string& path) {
  throw SessionError(path + ": " + what + ": " + std::strerror(errno));
}

void FsyncPath(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) Fail("cannot open for fsync", path);
  if (::fsync(fd) != 0) {
    ::close(fd);
    Fail("fsync failed", path);
  }
  ::close(fd);
}

void WriteAll(int fd, const char* p, size_t n, const std::string& path) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      Fail("write failed", path);
    }
    p += w;
    n -= static_cast<size_t>(w);
  }
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw SessionError(path + ": cannot read");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

json RecordToJson(const FrameRecord& r) {
  json j = {{"block", r.block},
          {"stop", r.stop},
          {"attempt", r.attempt},
          {"position", r.position},
          {"alpha_deg", r.alpha_deg},
          {"alpha_sigma_deg", r.alpha_sigma_deg},
          {"t_trigger_mcu_us", r.t_trigger_mcu_us},
          {"t_exposure_mcu_us", r.t_exposure_mcu_us},
          {"t_exposure_host_us", r.t_exposure_host_us},
          {"file", r.file},
          {"image", r.image_id}};
  if (!r.originals.empty()) j["originals"] = r.originals;
  if (!r.metadata.empty()) j["metadata"] = r.metadata;
  return j;
}

FrameRecord RecordFromJson(const json& j) {
  FrameRecord r;
  r.block = j.at("block").get<int>();
  r.stop = j.at("stop").get<int>();
  r.attempt = j.at("attempt").get<int>();
  r.position = j.at("position").get<int32_t>();
  r.alpha_deg = j.at("alpha_deg").get<double>();
  r.alpha_sigma_deg = j.at("alpha_sigma_deg").get<double>();
  r.t_trigger_mcu_us = j.at("t_trigger_mcu_us").get<int64_t>();
  r.t_exposure_mcu_us = j.at("t_exposure_mcu_us").get<int64_t>();
  r.t_exposure_host_us = j.at("t_exposure_host_us").get<int64_t>();
  r.file = j.at("file").get<std::string>();
  r.image_id = j.at("image").get<std::string>();
  if (j.contains("originals")) r.originals = j.at("originals").get<std::vector<std::string>>();
  if (j.contains("metadata")) r.metadata = j.at("metadata");
  return r;
}

}  // namespace

void WriteFileAtomic(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) Fail("cannot create", tmp);
  WriteAll(fd, bytes.data(), bytes.size(), tmp);
  if (::fsync(fd) != 0) {
    ::close(fd);
    Fail("fsync failed", tmp);
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) Fail("cannot rename into place", path);
  FsyncPath(fs::path(path).parent_path().string(), O_RDONLY | O_DIRECTORY);
}

void AppendLineDurable(const std::string& path, const std::string& line) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) Fail("cannot open for appending", path);
  const std::string l = line + "\n";
  WriteAll(fd, l.data(), l.size(), path);
  if (::fsync(fd) != 0) {
    ::close(fd);
    Fail("fsync failed", path);
  }
  ::close(fd);
}

std::string SessionIdProblem(const std::string& id) {
  if (id.empty()) return "must not be empty";
  if (id.size() > 100) return "must be at most 100 characters (got " + std::to_string(id.size()) + ")";
  for (const char c : id)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.')
      return "must be a plain name (letters, digits, '-', '_', '.'), inside the sessions folder (got \"" + id + "\")";
  if (id[0] == '.') return "must not start with '.' (got \"" + id + "\")";
  return "";
}

int SessionCounts::Events(const std::string& kind) const {
  const auto it = events.find(kind);
  return it == events.end() ? 0 : it->second;
}

SessionCounts CountSession(const std::string& dir) {
  SessionCounts c;
  const SessionState st = SessionStore::Load(dir);
  c.frames = static_cast<int>(st.frames.size());
  std::set<std::pair<int, int>> stops;
  for (const FrameRecord& f : st.frames) stops.insert({f.block, f.stop});
  c.stops_with_frame = static_cast<int>(stops.size());
  for (const auto& b : st.plan.stops) c.stops_planned += static_cast<int>(b.size());
  std::ifstream events(fs::path(dir) / "events.jsonl");
  std::string line;
  while (std::getline(events, line)) {
    const json e = json::parse(line, nullptr, false);
    if (e.is_object() && e.contains("kind") && e["kind"].is_string()) ++c.events[e["kind"].get<std::string>()];
  }
  return c;
}

SessionStore SessionStore::Create(const std::string& root, const std::string& id, const SessionPlan& plan,
                                  const std::string& station_toml) {
  const std::string problem = SessionIdProblem(id);
  if (!problem.empty()) throw SessionError("session id: " + problem);
  const fs::path dir = fs::path(root) / id;
  std::error_code ec;
  fs::create_directories(root, ec);
  if (!fs::create_directory(dir, ec)) {
    if (ec) throw SessionError(dir.string() + ": cannot create the session directory: " + ec.message());
    throw SessionError(dir.string() + ": a session with this id exists already (use cib resume)");
  }
  fs::create_directory(dir / "frames");
  fs::create_directory(dir / "results");
  SessionStore s(dir.string());
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  s.manifest_ = {{"format", "cib-acquisition/1"},
                 {"id", id},
                 {"created_unix_s", std::chrono::duration_cast<std::chrono::seconds>(now).count()},
                 {"plan", {{"stops", plan.stops}}},
                 {"state", "created"}};
  WriteFileAtomic((dir / "station.toml").string(), station_toml);
  s.WriteManifest();
  return s;
}

// A crash during an append can leave a partial last line; cut it off before appending again, so
// that it cannot become a damaged record in the middle of the file. Returns whether it cut.
static bool TrimPartialLastLine(const fs::path& path) {
  if (!fs::exists(path)) return false;
  const std::string text = ReadFile(path.string());
  if (text.empty() || text.back() == '\n') return false;
  const size_t keep = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  fs::resize_file(path, keep);
  FsyncPath(path.string(), O_WRONLY);
  return true;
}

SessionStore SessionStore::Open(const std::string& dir) {
  SessionStore s(dir);
  try {
    s.manifest_ = json::parse(ReadFile((fs::path(dir) / "manifest.json").string()));
  } catch (const json::exception& e) {
    throw SessionError(dir + "/manifest.json: not a cib-acquisition/1 manifest: " + e.what());
  }
  if (s.manifest_.value("format", "") != "cib-acquisition/1")
    throw SessionError(dir + "/manifest.json: format is not cib-acquisition/1");
  return s;
}

SessionStore SessionStore::OpenForAppend(const std::string& dir) {
  SessionStore s = Open(dir);
  for (const char* name : {"frames.jsonl", "events.jsonl"})
    if (TrimPartialLastLine(fs::path(dir) / name))
      s.RecordEvent("repaired", {{"file", name}, {"what", "partial last record from an interrupted write removed"}});
  return s;
}

void SessionStore::WriteManifest() { WriteFileAtomic((fs::path(dir_) / "manifest.json").string(), manifest_.dump(2) + "\n"); }

void SessionStore::SetState(const std::string& state) {
  manifest_["state"] = state;
  WriteManifest();
}

void SessionStore::SetPlan(const SessionPlan& plan) {
  manifest_["plan"] = {{"stops", plan.stops}};
  WriteManifest();
}

FrameRecord SessionStore::StoreFrame(FrameRecord record, const std::vector<FrameFile>& files) {
  const std::string base = "frames/" + record.image_id + (record.attempt ? "-a" + std::to_string(record.attempt) : "");
  record.file.clear();
  record.originals.clear();
  std::set<std::string> used;
  for (const FrameFile& f : files) {
    std::string name = base + "." + f.ext;
    for (int n = 2; !used.insert(name).second; ++n) name = base + "-" + std::to_string(n) + "." + f.ext;
    WriteFileAtomic((fs::path(dir_) / name).string(), std::string(f.bytes.begin(), f.bytes.end()));
    if (record.file.empty()) record.file = name;
    if (f.original) record.originals.push_back(name);
  }
  AppendLineDurable((fs::path(dir_) / "frames.jsonl").string(), RecordToJson(record).dump());
  return record;
}

FrameRecord SessionStore::StoreFrame(FrameRecord record, const std::vector<uint8_t>& image, const std::string& ext) {
  return StoreFrame(std::move(record), {FrameFile{ext, image, false}});
}

void SessionStore::RecordEvent(const std::string& kind, json fields) {
  fields["kind"] = kind;
  fields["t_unix_us"] =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  AppendLineDurable((fs::path(dir_) / "events.jsonl").string(), fields.dump());
}

void SessionStore::WriteProject(const json& project) {
  WriteFileAtomic((fs::path(dir_) / "project.json").string(), project.dump(1) + "\n");
}

void SessionStore::WriteResult(const std::string& name, const json& result) {
  WriteFileAtomic((fs::path(dir_) / "results" / (name + ".json")).string(), result.dump(1) + "\n");
}

SessionState SessionStore::Load(const std::string& dir) {
  const SessionStore s = Open(dir);  // read only: a partial last line is reported, not cut
  SessionState st;
  st.id = s.manifest_.value("id", "");
  st.state = s.manifest_.value("state", "");
  try {
    st.plan.stops = s.manifest_.at("plan").at("stops").get<std::vector<std::vector<int32_t>>>();
  } catch (const json::exception& e) {
    throw SessionError(dir + "/manifest.json: plan.stops: " + e.what());
  }
  const fs::path frames = fs::path(dir) / "frames.jsonl";
  if (!fs::exists(frames)) return st;
  std::istringstream in(ReadFile(frames.string()));
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    const bool last = in.peek() == std::char_traits<char>::eof();
    try {
      FrameRecord r = RecordFromJson(json::parse(line));
      if (!fs::exists(fs::path(dir) / r.file)) {
        st.warnings.push_back("frames.jsonl:" + std::to_string(n) + ": " + r.file + " is missing; record ignored");
        continue;
      }
      st.frames.push_back(std::move(r));
    } catch (const json::exception& e) {
      // Only the last line can be partial (a crash during the append); anything else is damage.
      if (!last) throw SessionError(dir + "/frames.jsonl:" + std::to_string(n) + ": damaged record: " + e.what());
      st.warnings.push_back("frames.jsonl:" + std::to_string(n) + ": partial last record ignored (interrupted write)");
    }
  }
  return st;
}

const FrameRecord* SessionState::FrameOf(int block, int stop) const {
  const FrameRecord* found = nullptr;
  for (const auto& f : frames)
    if (f.block == block && f.stop == stop) found = &f;
  return found;
}

bool SessionState::NextStop(int* block, int* stop) const {
  for (size_t b = 0; b < plan.stops.size(); ++b)
    for (size_t k = 0; k < plan.stops[b].size(); ++k)
      if (!FrameOf(static_cast<int>(b), static_cast<int>(k))) {
        *block = static_cast<int>(b);
        *stop = static_cast<int>(k);
        return true;
      }
  return false;
}

void FirmwareRecord::Add(const FirmwareIdentity& id) {
  std::lock_guard<std::mutex> lock(mu_);
  char hex[32];
  std::snprintf(hex, sizeof hex, "0x%016llx", static_cast<unsigned long long>(id.device_id));
  doc_["identities"].push_back({{"device_id", hex}, {"boot_id", id.boot_id}, {"build_id", id.build_id},
                                {"port", id.port}, {"firmware_version", id.firmware_version}});
  WriteFileAtomic(path_, doc_.dump(1) + "\n");
}

std::vector<FirmwareIdentity> LoadFirmwareRecord(const std::string& session_dir) {
  const std::string path = session_dir + "/firmware.json";
  if (!fs::exists(path)) throw SessionError(path + ": missing (sessions record their firmware since issue 16)");
  json doc;
  try {
    doc = json::parse(ReadFile(path));
  } catch (const json::parse_error& e) {
    throw SessionError(path + ": not JSON (" + e.what() + ")");
  }
  std::vector<FirmwareIdentity> out;
  for (const json& j : doc.value("identities", json::array())) {
    FirmwareIdentity id;
    const std::string hex = j.value("device_id", "");
    char* end = nullptr;
    id.device_id = static_cast<int64_t>(std::strtoull(hex.c_str(), &end, 16));
    if (hex.empty() || (end && *end)) throw SessionError(path + ": device_id: not a hex number (\"" + hex + "\")");
    id.boot_id = j.value("boot_id", int64_t{0});
    id.build_id = j.value("build_id", int64_t{0});
    id.port = j.value("port", 0);
    id.firmware_version = j.value("firmware_version", 0);
    out.push_back(id);
  }
  return out;
}

}  // namespace cib::station
