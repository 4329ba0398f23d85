#include "command_check.h"

#include <cmath>
#include <sstream>

#include "cib/codes.h"  // CIB_OK, CIB_ERR_BAD_ARGUMENT

namespace cib::bus {

namespace {

using C = cib::station_command;

CommandCheck Refuse(const std::string& field, const std::string& what) {
  CommandCheck r;
  r.status = CIB_ERR_BAD_ARGUMENT;
  r.field = field;
  r.message = field + " " + what;
  return r;
}

template <typename T>
std::string Num(T v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

template <typename T, typename L>
bool Outside(T v, L lo, L hi) {
  return v < lo || v > hi;
}

}  // namespace

std::string ActionName(int action) {
  switch (action) {
    case C::HOME: return "home";
    case C::JOG: return "jog";
    case C::STOP: return "stop";
    case C::ESTOP: return "estop";
    case C::PAUSE: return "pause";
    case C::RESUME: return "resume";
    case C::ABORT: return "abort";
    case C::CLEAR_FAULT: return "clear_fault";
    case C::RUN_BLOCK: return "run_block";
    case C::SHOOT: return "shoot";
    case C::STATUS: return "status";
    case C::TURNED: return "turned";
    case C::RESUME_SESSION: return "resume_session";
    default: return "action " + std::to_string(action);
  }
}

CommandCheck CheckCommand(const cib::station_command& c, const CommandLimits& lim) {
  if (c.client.size() > lim.max_client_len)
    return Refuse("client", "is " + Num(c.client.size()) + " characters long (at most " + Num(lim.max_client_len) + ")");
  switch (c.action) {
    case C::HOME: case C::STOP: case C::ESTOP: case C::PAUSE: case C::RESUME: case C::ABORT: case C::STATUS:
    case C::CLEAR_FAULT: case C::TURNED:
      break;  // no arguments (mask: every bit pattern is a valid set of faults)
    case C::RESUME_SESSION:
      // A folder name in the sessions folder: nothing that could lead out of it.
      if (c.session.empty() || c.session.size() > lim.max_client_len || c.session.find('/') != std::string::npos ||
          c.session.find('\\') != std::string::npos || c.session[0] == '.')
        return Refuse("session", "= \"" + c.session.substr(0, 64) + "\" must be the name of a session folder");
      if (c.operator_turn != 0 && c.operator_turn != 1) return Refuse("operator_turn", "must be 0 or 1");
      break;
    case C::JOG:
      if (!std::isfinite(c.angle_deg) || std::fabs(c.angle_deg) > lim.max_jog_deg)
        return Refuse("angle_deg", "= " + Num(c.angle_deg) + " out of range [-" + Num(lim.max_jog_deg) + ", " + Num(lim.max_jog_deg) + "] degrees");
      if (c.relative != 0 && c.relative != 1) return Refuse("relative", "= " + Num(int{c.relative}) + " must be 0 or 1");
      break;
    case C::RUN_BLOCK:
      if (c.operator_turn != 0 && c.operator_turn != 1) return Refuse("operator_turn", "must be 0 or 1");
      if (Outside(c.block, 0, lim.max_block)) return Refuse("block", "= " + Num(c.block) + " out of range [0, " + Num(lim.max_block) + "]");
      if (Outside(c.n_stops, 1, lim.max_stops)) return Refuse("n_stops", "= " + Num(c.n_stops) + " out of range [1, " + Num(lim.max_stops) + "]");
      if (Outside(c.stop, 0, c.n_stops - 1)) return Refuse("stop", "= " + Num(c.stop) + " out of range [0, " + Num(c.n_stops - 1) + "] (first stop to take)");
      break;
    case C::SHOOT:
      if (Outside(c.block, 0, lim.max_block)) return Refuse("block", "= " + Num(c.block) + " out of range [0, " + Num(lim.max_block) + "]");
      if (Outside(c.stop, 0, lim.max_stops - 1)) return Refuse("stop", "= " + Num(c.stop) + " out of range [0, " + Num(lim.max_stops - 1) + "]");
      if (!std::isfinite(c.angle_deg) || c.angle_deg < 0 || c.angle_deg >= 360)
        return Refuse("angle_deg", "= " + Num(c.angle_deg) + " out of range [0, 360) degrees");
      break;
    default: {
      CommandCheck r = Refuse("action", "= " + Num(int{c.action}) + " is not a station_command action");
      return r;
    }
  }
  return {};
}

}  // namespace cib::bus
