// The session's observable state, in one typed model: phase, block, stop k of n, frames, re-shoots,
// flagged stops, the last frame (thumbnail, targets, usable, re-shot), the fault with what to do,
// the time left, and each block's solution. It is cib::session_state (proto/session_state.lcm), the
// message cibd publishes on CIB_SESSION at every change; the web page (host/web), `cib status` and
// the terminal progress bars (progress.h) all read it instead of formatting their own.
//
// The session (session_runner.cc) feeds it from the acquisition: its status (AcquisitionStatus, at
// every change of the explicit phase, the stop and the counts: acquisition_phase.h), and the two
// things the status has no room for, the last frame (with its thumbnail) and each block's solution.
// Time is passed in (us since the Unix epoch), so the model is pure logic. The estimate of the time
// left is the mean time per stop done of the session so far times the stops left (all blocks), -1
// before two stops.
#ifndef CIB_STATION_SESSION_MODEL_H
#define CIB_STATION_SESSION_MODEL_H

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

#include "cib/session_state.hpp"
#include "measure/session_measurer.h"
#include "station/acquisition_phase.h"
#include "station/block_adjuster.h"
#include "station/session_store.h"

namespace cib::station {

class SessionModel {
 public:
  SessionModel(const std::string& session, int n_blocks, int stops_per_block);

  // Each returns the new state (to publish).
  const cib::session_state& Status(const AcquisitionStatus& status, int64_t now_us);
  const cib::session_state& Frame(const FrameRecord& frame, const measure::FrameQuality& quality,
                                  const std::string& thumbnail, int64_t now_us);
  const cib::session_state& Solution(const BlockSolution& solution, int64_t now_us);
  // The code of the fault that stopped the session (the status has its text): the advice with it.
  const cib::session_state& Fault(int code, const std::string& text, int64_t now_us);

  const cib::session_state& state() const { return s_; }

 private:
  cib::session_state s_{};
  int stops_per_block_;
  int64_t first_done_us_ = 0;  // when the first stop of the session was done
  int done_ = 0;               // stops done since (all blocks)
};

// The block_solution message of a solution (also what CIB_SOLUTION carries).
cib::block_solution SolutionMessage(const BlockSolution& s, const std::string& session, int64_t now_us);
// The state as JSON for the web page and scripts (docs/daemon.md, "GET /api/status").
nlohmann::json SessionStateJson(const cib::session_state& s);
// What an operator can do about a code of proto/codes.def, one line ("" if nothing to say).
std::string FaultAdvice(int code);
// Name and message of a code ("" for 0 or a code not in the list).
std::string CodeName(int code);
std::string CodeMessage(int code);

}  // namespace cib::station

#endif
