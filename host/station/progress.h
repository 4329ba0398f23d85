// What `cib run` shows while a session runs: a bar per block and one per adjustment on a terminal;
// on anything else (a log, CI) plain lines only — a line per tenth of a block, no bars and no
// carriage returns — so logs stay readable.
#ifndef CIB_STATION_PROGRESS_H
#define CIB_STATION_PROGRESS_H

#include <cstdio>
#include <string>

#include "cib/session_state.hpp"

namespace cib::station {

class TerminalProgress {
 public:
  // out: where to write (stderr); enabled: false prints nothing; tty: out is a terminal.
  TerminalProgress(std::FILE* out, bool enabled, bool tty) : out_(out), enabled_(enabled), tty_(tty) {}

  // The session's state (session_model.h): the bar of its current block.
  void Show(const cib::session_state& state) { Block(state.block, state.stops_done, state.stops_total); }
  // Stops with a good frame of the block (0 = I, 1 = II) out of its total.
  void Block(int block, int done, int total);
  // Step `step` of `steps` of the adjustment of `blocks` ("I", "I+II"), what it does; step == steps
  // ends it. Terminal only: the adjustment's summary line follows in any case.
  void Adjust(const std::string& blocks, int step, int steps, const std::string& what);
  // A line of its own (a state, a warning); ends a bar in progress first.
  void Line(const std::string& text);

 private:
  void Bar(const std::string& label, int done, int total, const std::string& tail);

  std::FILE* out_;
  bool enabled_, tty_;
  bool bar_open_ = false;  // a bar is on the terminal's current line
  int last_tenth_ = -1;
  int last_block_ = -1;
};

}  // namespace cib::station

#endif
