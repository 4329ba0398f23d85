#include "drive_learning.h"

#include <Eigen/Dense>

#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "station/block_adjuster.h"
#include "station/emulator_truth.h"
#include "station/session_store.h"
#include "station/station_config.h"

extern "C" {
#include "cib/codes.h"
}

namespace cib::station {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A session's reason for being refused.
class Refused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string ReadText(const fs::path& path) {
  std::ifstream f(path);
  if (!f) throw Refused("no " + path.filename().string() + " (" + path.string() + ")");
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

json ReadJson(const fs::path& path) {
  try {
    return json::parse(ReadText(path));
  } catch (const json::parse_error& e) {
    throw Refused(path.string() + ": not JSON (" + e.what() + ")");
  }
}

// A lost-steps fault in events.jsonl: the microsteps after it do not say where the bar was.
void RefuseLostSteps(const fs::path& events) {
  std::ifstream f(events);
  const char* lost = cib_code_name(CIB_FAULT_LOST_STEPS);
  std::string line;
  while (std::getline(f, line)) {
    json e;
    try {
      e = json::parse(line);
    } catch (const json::parse_error&) {
      continue;  // a partial last line after a crash: SessionStore::Load reports it
    }
    if (e.value("kind", "") != "fault" || e.value("code", "") != lost) continue;
    std::ostringstream m;
    m << "the firmware detected lost steps (" << lost << ": the home switch was " << e.value("detail", 0)
      << " microsteps off at position " << e.value("position", 0)
      << "): a slipped belt or a stall, so its microsteps no longer say where the bar was";
    throw Refused(m.str());
  }
}

struct SessionData {
  StationConfig config;
  int64_t device_id = 0;
  std::string datum_block;  // the block of the image whose alpha the adjustment held
  std::vector<DriveObservation> observations;
  Eigen::MatrixXd covariance;  // of the observations' alpha (deg^2), from the adjustment
};

SessionData ReadSession(const std::string& dir, const std::string& label) {
  const fs::path d(dir);
  if (!fs::is_directory(d)) throw Refused("not a session directory");
  SessionData s;
  try {
    s.config = ParseStationConfig(ReadText(d / "station.toml"), (d / "station.toml").string());
  } catch (const ConfigError& e) {
    throw Refused(e.what());
  }
  try {
    s.device_id = SessionDeviceId(dir);
  } catch (const DriveLearningError& e) {
    throw Refused(e.what());
  }
  RefuseLostSteps(d / "events.jsonl");
  // Where each stored frame was shot, and which frame each image of the project is.
  std::map<std::string, int32_t> position_of_file;
  for (const FrameRecord& f : SessionStore::Load(dir).frames) position_of_file[f.file] = f.position;
  std::map<std::string, int32_t> position_of_image;
  for (const json& b : ReadJson(d / "session.json").value("blocks", json::array()))
    for (const json& im : b.value("images", json::array())) {
      auto it = position_of_file.find(im.value("file", ""));
      if (it != position_of_file.end()) position_of_image[im.value("id", "")] = it->second;
    }
  // Without alpha priors: learning must see the drive's error, not the priors' pull to the nominal.
  const project::Project project = WithoutAlphaPriors(project::LoadProject((d / "project.json").string()));
  std::vector<std::string> ids;
  for (const project::BlockSpec& b : project.blocks)
    if (b.circular && !b.images.empty()) ids.push_back(b.id);
  if (ids.empty()) throw Refused("project.json has no circular block with images");
  BlockSolution sol;
  try {
    sol = AdjustBlocks(project, ids, nullptr, 0.0, nullptr, "", nullptr, /*alpha_covariance=*/true);
  } catch (const std::exception& e) {
    throw Refused(std::string("its adjustment failed: ") + e.what());
  }
  if (!sol.converged) throw Refused("its adjustment (alpha priors removed) did not converge: " + sol.message);
  // The datum: the image whose alpha the adjustment held (sigma 0), in the first block.
  int64_t datum = 0;
  bool have_datum = false;
  for (const project::BlockResult& b : sol.result.blocks)
    for (const project::ImageResult& im : b.images)
      if (!have_datum && im.sigma_alpha_deg == 0.0 && position_of_image.count(im.id)) {
        have_datum = true;
        s.datum_block = b.id;
        datum = position_of_image[im.id];
      }
  if (!have_datum) throw Refused("its adjustment held no image's alpha (no datum image with a stored frame)");
  const Drive& drive = s.config.drive;
  const int side = s.config.backlash_takeup_deg > 0 ? s.config.approach_direction : s.config.block_direction;
  for (const project::BlockResult& b : sol.result.blocks) {
    for (const project::ImageResult& im : b.images) {
      auto it = position_of_image.find(im.id);
      if (!(im.sigma_alpha_deg > 0) || it == position_of_image.end()) continue;
      DriveObservation o;
      o.session = label;
      o.block = b.id;
      o.image = im.id;
      o.position = it->second;
      o.datum = datum;
      o.side = o.datum_side = side;
      o.datum_block = o.block == s.datum_block;
      o.y_deg = std::remainder(im.alpha_deg - (drive.Degrees(o.position) - drive.Degrees(datum)), 360.0);
      o.sigma_deg = im.sigma_alpha_deg;
      s.observations.push_back(o);
    }
  }
  if (s.observations.size() < 3) throw Refused("fewer than 3 adjusted alpha with a stored frame");
  std::map<std::string, size_t> row;
  for (size_t i = 0; i < sol.alpha_images.size(); ++i) row[sol.alpha_images[i]] = i;
  const int n = static_cast<int>(s.observations.size());
  s.covariance.resize(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      s.covariance(i, j) = sol.alpha_covariance_deg2.at(row.at(s.observations[static_cast<size_t>(i)].image))
                               .at(row.at(s.observations[static_cast<size_t>(j)].image));
  return s;
}

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

// The unknowns of the fit and the observation equations' design.
struct Design {
  int harmonics = 2;
  bool backlash = false;
  std::vector<std::pair<std::string, std::string>> offsets;  // (session, block)
  std::map<std::pair<std::string, std::string>, int> offset_column;
  std::vector<std::string> names;
  int Unknowns() const { return static_cast<int>(names.size()); }
};

Design MakeDesign(const std::vector<DriveObservation>& obs, int harmonics) {
  Design d;
  d.harmonics = harmonics;
  d.names.push_back("scale");
  for (int k = 1; k <= harmonics; ++k) {
    d.names.push_back("a" + std::to_string(k));
    d.names.push_back("b" + std::to_string(k));
  }
  for (const DriveObservation& o : obs) d.backlash |= o.side != o.datum_side;
  if (d.backlash) d.names.push_back("backlash");
  for (const DriveObservation& o : obs) {
    if (o.datum_block) continue;
    const auto key = std::make_pair(o.session, o.block);
    if (d.offset_column.count(key)) continue;
    d.offset_column[key] = static_cast<int>(d.names.size());
    d.offsets.push_back(key);
    d.names.push_back("offset " + o.block + " of " + o.session);
  }
  return d;
}

Eigen::RowVectorXd Row(const Design& d, const DriveObservation& o, const Drive& drive) {
  Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(d.Unknowns());
  r(0) = drive.Degrees(o.position) - drive.Degrees(o.datum);
  const double m = drive.microsteps_per_rev;
  const double u = static_cast<double>(o.position % drive.microsteps_per_rev) / m;
  const double ud = static_cast<double>(o.datum % drive.microsteps_per_rev) / m;
  for (int k = 1; k <= d.harmonics; ++k) {
    r(2 * k - 1) = std::cos(2 * kPi * k * u) - std::cos(2 * kPi * k * ud);
    r(2 * k) = std::sin(2 * kPi * k * u) - std::sin(2 * kPi * k * ud);
  }
  int c = 1 + 2 * d.harmonics;
  if (d.backlash) r(c++) = (o.side - o.datum_side) / 2.0;
  auto it = d.offset_column.find({o.session, o.block});
  if (it != d.offset_column.end()) r(it->second) = 1.0;
  return r;
}

// Distinct worm phases (to a microstep) among the stops and the datums.
size_t DistinctPhases(const std::vector<DriveObservation>& obs, int32_t m) {
  std::set<int64_t> phases;
  for (const DriveObservation& o : obs) {
    phases.insert(((o.position % m) + m) % m);
    phases.insert(((o.datum % m) + m) % m);
  }
  return phases.size();
}

DriveModel Fit(std::vector<DriveObservation>* observations, const Drive& drive, int harmonics, const Eigen::MatrixXd& weight,
               std::vector<std::string>* notes);

}  // namespace

int64_t SessionDeviceId(const std::string& session_dir) {
  std::vector<FirmwareIdentity> ids;
  try {
    ids = LoadFirmwareRecord(session_dir);
  } catch (const SessionError& e) {
    throw DriveLearningError(std::string(e.what()) + ": it cannot say which station's drive it measured");
  }
  std::set<int64_t> devices;
  for (const FirmwareIdentity& id : ids) devices.insert(id.device_id);
  if (devices.empty()) throw DriveLearningError(session_dir + "/firmware.json: no firmware identified itself");
  if (devices.size() > 1) {
    std::string list;
    for (int64_t d : devices) list += (list.empty() ? "" : ", ") + DeviceIdText(d);
    throw DriveLearningError("the firmware changed during the session (devices " + list + ")");
  }
  return *devices.begin();
}

DriveLearning LearnDrive(const std::vector<std::string>& session_dirs, const DriveLearningOptions& options) {
  if (options.harmonics < 1 || options.harmonics > 6) throw DriveLearningError("harmonics: must be 1 .. 6");
  DriveLearning out;
  std::vector<SessionData> used;
  for (const std::string& dir : session_dirs) {
    DriveLearningSession s;
    s.dir = dir;
    try {
      SessionData data = ReadSession(dir, dir);
      if (!used.empty()) {
        const Drive& a = used.front().config.drive;
        const Drive& b = data.config.drive;
        if (a.microsteps_per_rev != b.microsteps_per_rev || a.gear_ratio != b.gear_ratio)
          throw Refused("its drive is " + std::to_string(b.microsteps_per_rev) + " x 1:" + std::to_string(b.gear_ratio) +
                        ", the others' " + std::to_string(a.microsteps_per_rev) + " x 1:" + std::to_string(a.gear_ratio));
        if (data.device_id != used.front().device_id)
          throw Refused("it is another station's (firmware " + DeviceIdText(data.device_id) + ", the others' " +
                        DeviceIdText(used.front().device_id) + ")");
      }
      s.used = true;
      s.images = static_cast<int>(data.observations.size());
      used.push_back(std::move(data));
    } catch (const Refused& e) {
      s.refused = e.what();
    }
    out.sessions.push_back(s);
  }
  if (used.empty()) {
    std::string why;
    for (const DriveLearningSession& s : out.sessions) why += "\n  " + s.dir + ": " + s.refused;
    throw DriveLearningError("no session to learn from:" + why);
  }
  // Weights: the inverse of each session's covariance of its alpha (one adjustment's alpha are
  // correlated); sessions are independent of each other.
  size_t n = 0;
  for (const SessionData& s : used) n += s.observations.size();
  Eigen::MatrixXd weight = Eigen::MatrixXd::Zero(static_cast<int>(n), static_cast<int>(n));
  int at = 0;
  for (const SessionData& s : used) {
    const int k = static_cast<int>(s.observations.size());
    Eigen::LDLT<Eigen::MatrixXd> ldlt(s.covariance);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0).all())
      throw DriveLearningError(s.observations.front().session + ": the covariance of its adjusted alpha is not regular");
    weight.block(at, at, k, k) = ldlt.solve(Eigen::MatrixXd::Identity(k, k));
    at += k;
    for (const DriveObservation& o : s.observations) out.observations.push_back(o);
  }
  const Drive drive = used.front().config.drive;
  out.model = Fit(&out.observations, drive, options.harmonics, weight, &out.notes);
  out.model.device_id = used.front().device_id;
  for (const SessionData& s : used) out.model.sessions.push_back(s.observations.front().session);
  return out;
}

DriveModel FitDriveModel(std::vector<DriveObservation>* observations, const Drive& drive, int harmonics,
                         std::vector<std::string>* notes) {
  const int n = static_cast<int>(observations->size());
  Eigen::MatrixXd weight = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    const double s = (*observations)[static_cast<size_t>(i)].sigma_deg;
    weight(i, i) = 1.0 / (s * s);
  }
  return Fit(observations, drive, harmonics, weight, notes);
}

namespace {

// Generalised least squares: x = (A' W A)^-1 A' W y, Q = sigma0^2 (A' W A)^-1, v = A x - y.
DriveModel Fit(std::vector<DriveObservation>* observations, const Drive& drive, int harmonics, const Eigen::MatrixXd& weight,
               std::vector<std::string>* notes) {
  std::vector<DriveObservation>& obs = *observations;
  const int32_t m = drive.microsteps_per_rev;
  const size_t phases = DistinctPhases(obs, m);
  if (phases < static_cast<size_t>(2 * harmonics + 1))
    throw DriveLearningError("the stops of these sessions sample the worm's turn (" + std::to_string(m) +
                             " microsteps) at " + std::to_string(phases) + " distinct phase(s); " +
                             std::to_string(harmonics) + " harmonics need at least " + std::to_string(2 * harmonics + 1) +
                             " (equal stops a whole number of worm turns apart all sit at one phase: shoot a "
                             "number of stops that does not divide the worm's turns per revolution, e.g. 32 at 1:90)");
  const Design d = MakeDesign(obs, harmonics);
  const int n = static_cast<int>(obs.size()), u = d.Unknowns();
  if (n <= u) throw DriveLearningError(std::to_string(n) + " alpha for " + std::to_string(u) + " unknowns: nothing to learn from");
  Eigen::MatrixXd A(n, u);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    const DriveObservation& o = obs[static_cast<size_t>(i)];
    A.row(i) = Row(d, o, drive);
    y(i) = o.y_deg;
  }
  const Eigen::MatrixXd N = A.transpose() * weight * A;
  // Regularity on the scaled normal matrix (unit diagonal): a parameter the data cannot see.
  const Eigen::VectorXd scale_n = N.diagonal().cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd Ns = scale_n.asDiagonal() * N * scale_n.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Ns);
  if (!N.diagonal().allFinite() || (N.diagonal().array() <= 0).any() || eig.eigenvalues().minCoeff() < 1e-10)
    throw DriveLearningError("the stops of these sessions cannot separate the drive's parameters (" +
                             std::to_string(phases) + " distinct worm phases); shoot more, or different, stops");
  const Eigen::MatrixXd Ninv = N.inverse();
  const Eigen::VectorXd x = Ninv * (A.transpose() * weight * y);
  const Eigen::VectorXd v = A * x - y;
  const double sigma0 = std::sqrt(v.dot(weight * v) / (n - u));
  const Eigen::MatrixXd Q = sigma0 * sigma0 * Ninv;
  auto sig = [&](int j) { return std::sqrt(Q(j, j)); };

  DriveModel model;
  model.drive = drive;
  model.scale = x(0);
  model.sigma_scale = sig(0);
  for (int k = 1; k <= harmonics; ++k) model.harmonics.push_back({k, x(2 * k - 1), x(2 * k), sig(2 * k - 1), sig(2 * k)});
  const int c = 1 + 2 * harmonics;
  if (d.backlash) {
    model.backlash_estimated = true;
    model.backlash_deg = x(c);
    model.sigma_backlash_deg = sig(c);
  } else if (notes) {
    notes->push_back("backlash: not observable (every stop was approached from the same side, as the firmware's "
                     "backlash take-up makes it, so it is a constant that the datum absorbs)");
  }
  for (const auto& key : d.offsets) {
    const int j = d.offset_column.at(key);
    model.offsets.push_back({key.first, key.second, x(j), sig(j)});
  }
  double ss_before = 0, ss_after = 0, sum_sigma = 0;
  for (int i = 0; i < n; ++i) {
    obs[static_cast<size_t>(i)].residual_deg = v(i);
    ss_before += y(i) * y(i);
    ss_after += v(i) * v(i);
    sum_sigma += obs[static_cast<size_t>(i)].sigma_deg;
  }
  model.rms_before_deg = std::sqrt(ss_before / n);
  model.rms_after_deg = std::sqrt(ss_after / n);
  model.sigma_deg = std::sqrt(ss_after / (n - u));
  model.mean_alpha_sigma_deg = sum_sigma / n;
  model.sigma0 = sigma0;
  model.observations = n;
  model.unknowns = u;
  model.learned_utc = UtcNow();
  model.parameter_names = d.names;
  model.correlation.assign(static_cast<size_t>(u), std::vector<double>(static_cast<size_t>(u), 0.0));
  for (int i = 0; i < u; ++i)
    for (int j = 0; j < u; ++j) model.correlation[static_cast<size_t>(i)][static_cast<size_t>(j)] = Q(i, j) / (sig(i) * sig(j));
  return model;
}

}  // namespace

DriveModel TruthDriveModel(const std::vector<std::string>& session_dirs, const Drive& drive, int harmonics) {
  std::vector<DriveObservation> obs;
  for (const std::string& dir : session_dirs) {
    const std::string log_path = dir + "/emulator-truth.jsonl";
    if (!fs::exists(log_path)) throw DriveLearningError(dir + ": no emulator-truth.jsonl (not a session against cibfw-sim)");
    EmulatorTruthLog log(log_path);
    const SessionState st = SessionStore::Load(dir);
    const FrameRecord* datum = st.FrameOf(0, 0);
    if (!datum) throw DriveLearningError(dir + ": no frame of stop I-00, the datum");
    auto error_deg = [&](const FrameRecord& f) {
      const std::optional<double> e = log.BarErrorSteps(f.t_trigger_mcu_us);
      if (!e) throw DriveLearningError(dir + ": no press in the truth log for " + f.file);
      return *e * drive.ResolutionDeg();
    };
    const double e_datum = error_deg(*datum);
    for (size_t b = 0; b < st.plan.stops.size(); ++b)
      for (size_t k = 0; k < st.plan.stops[b].size(); ++k) {
        const FrameRecord* f = st.FrameOf(static_cast<int>(b), static_cast<int>(k));
        if (!f || f == datum) continue;
        DriveObservation o;
        o.session = dir;
        o.block = b == 0 ? "I" : "II";
        o.image = f->image_id;
        o.position = f->position;
        o.datum = datum->position;
        o.datum_block = b == 0;
        o.y_deg = error_deg(*f) - e_datum;
        o.sigma_deg = 1e-4;  // noise-free: equal weights
        obs.push_back(o);
      }
  }
  return FitDriveModel(&obs, drive, harmonics);
}

}  // namespace cib::station
