// The phases of a station session and what an observer may see of it: the one state that the
// acquisition publishes (the terminal lines, the bus's session_state, the operator's page).
//
//   idle -> identify -> configure -> home -> block I [-> reshoot] -> adjust
//        -> turn -> block II [-> reshoot] -> adjust -> done
//
// A pause (block, reshoot -> pausing -> paused -> block or reshoot) holds the station between stops;
// the camera unplugged holds the block too (-> camera -> block once it is back, from the first stop
// without a good frame);
// a firmware reset goes back to identify from any phase with the firmware in use and the block then
// continues at its first stop without a good frame; the operator's abort goes to stopping, then
// aborted; a fault from any phase ends in fault. Transition() is the one place that says which
// changes are allowed; the acquisition never changes its phase any other way.
#ifndef CIB_STATION_ACQUISITION_PHASE_H
#define CIB_STATION_ACQUISITION_PHASE_H

#include <string>

namespace cib::station {

enum class Phase {
  kIdle,       // not started
  kIdentify,   // waiting for the firmware's handshake
  kConfigure,  // clearing faults, sending the drive and trigger configuration
  kHome,       // homing
  kTurn,       // the operator turns the camera 180 deg on the bar before block II
  kBlock,      // the firmware's block program shoots the block's stops
  kReshoot,    // the host shoots again, one at a time, the stops without a good frame
  kPausing,    // a pause is asked: the current stop is finished and the frames in flight come in
  kPaused,     // the station holds
  kCamera,     // the camera is unplugged: the block holds until it is back
  kAdjust,     // the completed blocks are adjusted
  kStopping,   // the operator's abort: a controlled stop, the frames in flight come in
  kDone,       // every block shot and adjusted
  kAborted,    // stopped by the operator; `cib resume` continues it
  kFault,      // stopped by a fault; what was stored stays stored
};

// The phase's name as the session's state ("identify", "block", "paused", ...): manifest.json,
// the bus's session_state.state, the terminal's "[block] ..." lines.
const char* PhaseName(Phase phase);

// Whether the acquisition may go from `from` to `to` (the diagram above). Staying in a phase with a
// new message is allowed in every phase that is not an end.
bool TransitionAllowed(Phase from, Phase to);

// An end: done, aborted or fault.
bool IsFinal(Phase phase);

// What an observer sees of a running session, as one value (a snapshot; see
// Acquisition::status() and AcquisitionCallbacks::on_status).
struct AcquisitionStatus {
  Phase phase = Phase::kIdle;
  std::string message;        // the phase's one line ("block I: 30 stops", "I-07 flagged: ...")
  int block = -1;             // current block (0 = I, 1 = II), -1 before the first
  int stop = -1;              // stop last reached or shot in the current block, -1 none yet
  int stops_done = 0;         // stops of the current block with a good frame or given up (flagged)
  int stops_total = 0;        // stops of the current block
  int frames_stored = 0;      // frames written to the session (every attempt)
  int good_stops = 0;         // stops of the blocks finished so far with a usable frame
  int reshoots = 0;           // host-paced re-shots
  int flagged = 0;            // stops given up after max_reshoots
  int orphans = 0;            // frames with no trigger, kept aside
  int resets = 0;             // firmware resets survived
  int missed_exposures = 0;   // trigger attempts without flash-sync feedback
  std::string fault;          // the last fault's one line ("" none)
};

}  // namespace cib::station

#endif
