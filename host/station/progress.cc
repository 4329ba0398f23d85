#include "station/progress.h"

namespace cib::station {

void TerminalProgress::Bar(const std::string& label, int done, int total, const std::string& tail) {
  const int width = 30, filled = total > 0 ? done * width / total : 0;
  std::fprintf(out_, "\r  %-12s [%s%s] %s", label.c_str(), std::string(static_cast<size_t>(filled), '#').c_str(),
               std::string(static_cast<size_t>(width - filled), '.').c_str(), tail.c_str());
  bar_open_ = done < total;
  if (!bar_open_) std::fputc('\n', out_);
  std::fflush(out_);
}

void TerminalProgress::Block(int block, int done, int total) {
  if (!enabled_ || total <= 0) return;
  const char* name = block == 0 ? "I" : "II";
  if (block != last_block_) last_tenth_ = -1;
  last_block_ = block;
  const int tenth = done * 10 / total;
  if (tty_) {
    char tail[32];
    std::snprintf(tail, sizeof tail, "%3d/%d stops", done, total);
    Bar(std::string("block ") + name, done, total, tail);
  } else if (done == total || tenth != last_tenth_) {
    std::fprintf(out_, "  block %s: %d/%d stops\n", name, done, total);
    std::fflush(out_);
  }
  last_tenth_ = tenth;
}

void TerminalProgress::Adjust(const std::string& blocks, int step, int steps, const std::string& what) {
  if (!enabled_ || !tty_ || steps <= 0) return;
  char tail[40];
  std::snprintf(tail, sizeof tail, "%-24s", what.c_str());
  Bar("adjust " + blocks, step, steps, tail);
}

void TerminalProgress::Line(const std::string& text) {
  if (!enabled_) return;
  if (bar_open_) std::fputc('\n', out_);
  bar_open_ = false;
  std::fprintf(out_, "%s\n", text.c_str());
  std::fflush(out_);
}

}  // namespace cib::station
