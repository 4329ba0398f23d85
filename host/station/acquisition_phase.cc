#include "acquisition_phase.h"

namespace cib::station {

const char* PhaseName(Phase phase) {
  switch (phase) {
    case Phase::kIdle: return "idle";
    case Phase::kIdentify: return "identify";
    case Phase::kConfigure: return "configure";
    case Phase::kHome: return "home";
    case Phase::kTurn: return "turn";
    case Phase::kBlock: return "block";
    case Phase::kReshoot: return "reshoot";
    case Phase::kPausing: return "pausing";
    case Phase::kPaused: return "paused";
    case Phase::kCamera: return "camera";
    case Phase::kAdjust: return "adjust";
    case Phase::kStopping: return "stopping";
    case Phase::kDone: return "done";
    case Phase::kAborted: return "aborted";
    case Phase::kFault: return "fault";
  }
  return "?";
}

bool IsFinal(Phase phase) { return phase == Phase::kDone || phase == Phase::kAborted || phase == Phase::kFault; }

namespace {

// The phases in which a block is under way (its program, its re-shots, or a hold of them).
bool InBlock(Phase p) {
  return p == Phase::kBlock || p == Phase::kReshoot || p == Phase::kPausing || p == Phase::kPaused || p == Phase::kCamera;
}

}  // namespace

bool TransitionAllowed(Phase from, Phase to) {
  if (IsFinal(from)) return false;
  if (to == from || to == Phase::kFault) return true;
  switch (to) {
    case Phase::kIdle: return false;
    // The preparation: first, and again after a reset, whenever it is seen (not while stopping).
    case Phase::kIdentify: return from != Phase::kStopping;
    case Phase::kConfigure: return from == Phase::kIdentify;
    case Phase::kHome: return from == Phase::kConfigure;
    case Phase::kTurn: return from == Phase::kHome || from == Phase::kAdjust;
    // A block starts after the preparation, the turn or the previous block's adjustment, and goes on
    // after a pause or between the program and its re-shots (a reset restarts the program).
    case Phase::kBlock: return from == Phase::kHome || from == Phase::kTurn || from == Phase::kAdjust || InBlock(from);
    case Phase::kReshoot: return InBlock(from);
    case Phase::kPausing: return from == Phase::kBlock || from == Phase::kReshoot || from == Phase::kCamera;
    case Phase::kCamera: return InBlock(from);
    case Phase::kPaused: return InBlock(from);
    case Phase::kAdjust: return from == Phase::kBlock || from == Phase::kReshoot;
    case Phase::kStopping: return from != Phase::kIdle;
    case Phase::kDone: return from == Phase::kAdjust || from == Phase::kHome;
    case Phase::kAborted: return from == Phase::kStopping;
    case Phase::kFault: return true;
  }
  return false;
}

}  // namespace cib::station
