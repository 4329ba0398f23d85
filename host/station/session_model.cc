#include "station/session_model.h"

#include <algorithm>

extern "C" {
#include "cib/codes.h"
}

namespace cib::station {

using nlohmann::json;

SessionModel::SessionModel(const std::string& session, int n_blocks, int stops_per_block)
    : stops_per_block_(stops_per_block) {
  s_.session = session;
  s_.state = PhaseName(Phase::kIdle);
  s_.block = -1;
  s_.n_blocks = static_cast<int16_t>(n_blocks);
  s_.eta_s = -1;
}

const cib::session_state& SessionModel::Status(const AcquisitionStatus& a, int64_t now_us) {
  s_.utime = now_us;
  // Stops done since the last status, for the pace (a new block starts at 0; a resume's first
  // status comes with the stops it found done and counts none).
  const bool same_block = a.block == s_.block;
  const int newly = a.stops_done - (same_block ? s_.stops_done : 0);
  if (newly > 0 && (same_block || s_.block >= 0)) {
    if (first_done_us_ == 0) first_done_us_ = now_us;
    else done_ += newly;
  }
  s_.state = PhaseName(a.phase);
  s_.message = a.message;
  s_.block = static_cast<int16_t>(a.block);
  s_.stops_done = static_cast<int16_t>(a.stops_done);
  s_.stops_total = static_cast<int16_t>(a.stops_total);
  s_.frames = a.frames_stored;
  s_.reshoots = a.reshoots;
  s_.flagged = a.flagged;
  if (!a.fault.empty()) s_.fault = a.fault;
  const int left = std::max(0, a.stops_total - a.stops_done) + std::max(0, s_.n_blocks - 1 - a.block) * stops_per_block_;
  if (a.phase == Phase::kDone) s_.eta_s = 0;
  else if (done_ >= 1 && now_us > first_done_us_)
    s_.eta_s = 1e-6 * static_cast<double>(now_us - first_done_us_) / done_ * left;
  return s_;
}

const cib::session_state& SessionModel::Frame(const FrameRecord& f, const measure::FrameQuality& q,
                                              const std::string& thumbnail, int64_t now_us) {
  s_.utime = now_us;
  s_.last_image = f.image_id;
  s_.last_thumbnail = thumbnail;
  s_.last_targets = static_cast<int16_t>(q.targets_found);
  s_.last_usable = q.usable() ? 1 : 0;
  s_.last_reshot = f.attempt > 0 ? 1 : 0;
  return s_;
}

const cib::session_state& SessionModel::Solution(const BlockSolution& sol, int64_t now_us) {
  s_.utime = now_us;
  s_.solutions.push_back(SolutionMessage(sol, s_.session, now_us));
  s_.n_solutions = static_cast<int16_t>(s_.solutions.size());
  return s_;
}

const cib::session_state& SessionModel::Fault(int code, const std::string& text, int64_t now_us) {
  s_.utime = now_us;
  s_.fault_code = code;
  s_.fault = text;
  s_.advice = FaultAdvice(code);
  return s_;
}

cib::block_solution SolutionMessage(const BlockSolution& s, const std::string& session, int64_t now_us) {
  cib::block_solution bs{};
  bs.utime = now_us;
  bs.session = session;
  bs.blocks = s.blocks;
  bs.converged = s.converged;
  bs.iterations = s.iterations;
  bs.sigma0 = s.sigma0;
  bs.redundancy = s.redundancy;
  bs.n_points = s.n_points;
  bs.n_observations = s.n_observations;
  bs.n_rejected = s.n_rejected;
  bs.mean_point_sigma_m = s.mean_point_sigma_m;
  bs.max_point_sigma_m = s.max_point_sigma_m;
  bs.solve_seconds = s.seconds;
  bs.result_path = "results/" + s.blocks + ".json";
  bs.plots_path = s.report_files.empty() ? "" : "plots/" + s.blocks;
  return bs;
}

json SessionStateJson(const cib::session_state& s) {
  json sols = json::array();
  for (const cib::block_solution& b : s.solutions)
    sols.push_back({{"blocks", b.blocks},
                    {"converged", b.converged != 0},
                    {"iterations", b.iterations},
                    {"sigma0", b.sigma0},
                    {"redundancy", b.redundancy},
                    {"points", b.n_points},
                    {"observations", b.n_observations},
                    {"rejected", b.n_rejected},
                    {"mean_point_sigma_mm", b.mean_point_sigma_m * 1000.0},
                    {"max_point_sigma_mm", b.max_point_sigma_m * 1000.0},
                    {"solve_s", b.solve_seconds},
                    {"result", b.result_path},
                    {"plots", b.plots_path}});
  return {{"utime", s.utime},
          {"session", s.session},
          {"phase", s.state},
          {"block", s.block},
          {"blocks", s.n_blocks},
          {"stops_done", s.stops_done},
          {"stops_total", s.stops_total},
          {"frames", s.frames},
          {"reshoots", s.reshoots},
          {"flagged", s.flagged},
          {"eta_s", s.eta_s},
          {"last_frame",
           {{"image", s.last_image},
            {"thumbnail", s.last_thumbnail},
            {"targets", s.last_targets},
            {"usable", s.last_usable != 0},
            {"reshot", s.last_reshot != 0}}},
          {"fault", {{"code", s.fault_code}, {"name", CodeName(s.fault_code)},
                     {"text", s.fault}, {"advice", s.advice}}},
          {"message", s.message},
          {"solutions", sols}};
}

std::string CodeName(int code) {
  const char* n = code ? cib_code_name(code) : nullptr;
  return n ? n : "";
}

std::string CodeMessage(int code) {
  const char* n = code ? cib_code_message(code) : nullptr;
  return n ? n : "";
}

std::string FaultAdvice(int code) {
  switch (code) {
    case 0: return "";
    case CIB_FAULT_ESTOP_INPUT:
      return "release the emergency stop button, clear the fault, home, then resume the session";
    case CIB_FAULT_ESTOP_COMMAND: return "clear the fault, home, then resume the session (it kept every frame)";
    case CIB_FAULT_HOME_NOT_FOUND:
      return "check the home switch and its cable, and that the bar turns freely; then home again";
    case CIB_FAULT_HOME_NO_RELEASE: return "the switch stays pressed: check it is not stuck or shorted";
    case CIB_FAULT_HOME_CHATTER: return "the switch bounces: check its cable and mounting, or raise the debounce time";
    case CIB_FAULT_LOST_STEPS:
      return "the bar slipped or was blocked: check the worm gear and the motor current, home, then resume";
    case CIB_FAULT_EXPOSURE_MISSED:
    case CIB_FAULT_EXPOSURE_FAILED:
      return "no flash-sync feedback: check the camera is on, awake and cabled; then resume";
    case CIB_FAULT_HEARTBEAT: return "the host stopped talking to the station: check the USB cable, then resume";
    case CIB_FAULT_DRIVER: return "the stepper driver reports a fault: check its supply and the motor wiring";
    case CIB_LINK_CLOSED: return "the serial link closed: check the USB cable and the station's power";
    default: return "see docs/codes.csv; resume the session once the cause is fixed";
  }
}

}  // namespace cib::station
