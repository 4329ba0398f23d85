// `cib run`'s progress output: bars for the blocks and the adjustment on a terminal, clean lines in
// a log (no carriage returns, a line per tenth of a block, no adjustment bar).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "station/progress.h"

namespace cib::station {
namespace {

// Runs f on a TerminalProgress writing into a memory buffer; returns what it wrote.
template <typename F>
std::string Output(bool tty, F f) {
  char* buf = nullptr;
  size_t size = 0;
  std::FILE* out = ::open_memstream(&buf, &size);
  {
    TerminalProgress p(out, true, tty);
    f(p);
  }
  std::fclose(out);
  std::string s(buf, size);
  std::free(buf);
  return s;
}

void Session(TerminalProgress& p) {
  for (int done = 0; done <= 30; ++done) p.Block(0, done, 30);
  for (int k = 0; k <= 4; ++k) p.Adjust("I", k, 4, k == 4 ? "done" : "solving");
  p.Block(1, 0, 30);
  p.Block(1, 7, 30);
  p.Line("  II-07: unusable frame (blurred)");
  for (int done = 8; done <= 30; ++done) p.Block(1, done, 30);
}

TEST(TerminalProgress, ALogGetsPlainLinesOnly) {
  const std::string log = Output(false, Session);
  EXPECT_EQ(log.find('\r'), std::string::npos) << log;
  EXPECT_EQ(log.find('#'), std::string::npos) << log;       // no bars
  EXPECT_EQ(log.find("adjust"), std::string::npos) << log;  // the adjustment's summary line says it
  // A line per tenth of each block (0, 3, 6, ... 30 of 30), and the line given.
  EXPECT_NE(log.find("  block I: 0/30 stops\n"), std::string::npos) << log;
  EXPECT_NE(log.find("  block I: 3/30 stops\n"), std::string::npos) << log;
  EXPECT_EQ(log.find("  block I: 4/30 stops\n"), std::string::npos) << log;
  EXPECT_NE(log.find("  block I: 30/30 stops\n"), std::string::npos) << log;
  EXPECT_NE(log.find("  block II: 0/30 stops\n"), std::string::npos) << log;  // a new block starts its count
  EXPECT_NE(log.find("  block II: 30/30 stops\n"), std::string::npos) << log;
  EXPECT_NE(log.find("II-07: unusable frame"), std::string::npos) << log;
  int lines = 0;
  for (char c : log) lines += c == '\n';
  // Block I: tenths 0..10 (11 lines); II: 0, 7 (tenth 2), then tenths 3..10 (10 lines); the line.
  EXPECT_EQ(lines, 11 + 10 + 1) << log;
}

TEST(TerminalProgress, ATerminalGetsBarsForTheBlocksAndTheAdjustment) {
  const std::string tty = Output(true, Session);
  EXPECT_NE(tty.find("\r  block I      [###############...............]  15/30 stops"), std::string::npos) << tty;
  EXPECT_NE(tty.find("\r  block I      [##############################]  30/30 stops\n"), std::string::npos) << tty;
  EXPECT_NE(tty.find("\r  adjust I     [######################........] solving"), std::string::npos) << tty;
  EXPECT_NE(tty.find("\r  adjust I     [##############################] done"), std::string::npos) << tty;
  // A line in the middle of a bar starts on a line of its own.
  EXPECT_NE(tty.find(" 7/30 stops\n  II-07: unusable frame"), std::string::npos) << tty;
}

TEST(TerminalProgress, DisabledPrintsNothing) {
  char* buf = nullptr;
  size_t size = 0;
  std::FILE* out = ::open_memstream(&buf, &size);
  {
    TerminalProgress p(out, false, true);
    Session(p);
  }
  std::fclose(out);
  EXPECT_EQ(size, 0u);
  std::free(buf);
}

}  // namespace
}  // namespace cib::station
