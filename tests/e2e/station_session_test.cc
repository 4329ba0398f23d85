// End to end: complete 2 x 30-stop sessions against the firmware emulator with the synthetic
// camera, and the fault campaign of issue 6 — each case a test: link byte errors and drops, the
// camera dropping frames, a stuck home switch, a firmware reset mid-block, the emulator killed and
// restarted mid-block, the station process killed and the session resumed. Every session must
// complete (or stop with a clear fault), and no frame may be lost, duplicated or paired with the
// wrong stop.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <lcm/lcm-cpp.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render/default_scene.h"
#include "render/frame_renderer.h"
#include "support/session_checks.h"
#include "station/emulator_process.h"
#include "station/session_plan.h"
#include "station/session_runner.h"
#include "station/session_store.h"
#include "support/bus_support.h"

namespace cib::station {
namespace {
namespace fs = std::filesystem;
using testing::CheckFrames;
using testing::CheckImagesShowTheirStops;
using testing::CountLines;

// The sessions' bus key in the temporary folder of this process, not in ~/.config.
const bool kTestKey = (cib::test::TestBusKey(), true);

class StationSession : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("cib_e2e_" + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(root_);
  }

  RunOptions Options(std::vector<std::string> emulator_args = {}) {
    RunOptions o;
    o.emulator = true;
    o.emulator_program = CIB_EMULATOR_PATH;
    o.emulator_args = {"--speed=8"};
    o.emulator_args.insert(o.emulator_args.end(), emulator_args.begin(), emulator_args.end());
    o.output = (root_ / "sessions").string();
    o.session_id = "s";
    o.wait_for_operator = false;
    o.bus = false;
    o.progress = false;
    return o;
  }

  fs::path root_;
};

TEST_F(StationSession, CompleteSessionPairsEveryFrameWithItsStopAndAdjusts) {
  RunOptions o = Options();
  o.bus = true;  // and the bus is recorded with the session, on a bus of this test alone
  const int port = 60000 + static_cast<int>(::getpid() % 5000);
  std::ofstream(root_ / "station.toml") << "[bus]\nurl = \"udpm://239.255.76.67:" << port << "?ttl=0\"\n";
  o.config_path = (root_ / "station.toml").string();
  const RunResult r = RunSession(o);
  ASSERT_EQ(r.exit_code, 0) << r.message;
  EXPECT_EQ(r.summary.good_stops, 60);
  EXPECT_EQ(r.summary.flagged, 0);
  EXPECT_EQ(r.summary.orphans, 0);
  ASSERT_EQ(r.summary.solutions.size(), 2u);
  EXPECT_EQ(r.summary.solutions[0].blocks, "I");
  EXPECT_EQ(r.summary.solutions[1].blocks, "I+II");
  EXPECT_TRUE(r.summary.solutions[1].converged);
  EXPECT_GT(r.summary.solutions[1].n_observations, 200);
  // The observations' sigma come from the matching: sigma0 must be of order one.
  EXPECT_GT(r.summary.solutions[1].sigma0, 0.5);
  EXPECT_LT(r.summary.solutions[1].sigma0, 2.0);
  CheckFrames(r.session_dir);
  CheckImagesShowTheirStops(r.session_dir);
  EXPECT_TRUE(fs::exists(r.report_path));
  EXPECT_TRUE(fs::exists(fs::path(r.session_dir) / "results" / "I+II.json"));
  EXPECT_TRUE(fs::exists(fs::path(r.session_dir) / "project.json"));
  // Every block solution has its plots in the session folder.
  for (const char* blocks : {"I", "I+II"})
    for (const char* f : {"summary.txt", "residuals.png", "residuals.svg", "point_sigma.png", "plan.svg"})
      EXPECT_TRUE(fs::exists(fs::path(r.session_dir) / "plots" / blocks / f)) << blocks << "/" << f;
  EXPECT_TRUE(r.summary.solutions[1].report_error.empty()) << r.summary.solutions[1].report_error;
  // The LCM log of the session holds the firmware's trigger events, republished unchanged.
  const fs::path log = fs::path(r.session_dir) / "bus.lcmlog";
  if (!fs::exists(log) || fs::file_size(log) == 0) {
    std::cerr << "note: no bus log (LCM multicast unavailable here? try: ip route add 224.0.0.0/4 dev lo)\n";
    return;
  }
  lcm::LogFile file(log.string(), "r");
  ASSERT_TRUE(file.good());
  int triggers = 0, solutions = 0;
  while (const lcm::LogEvent* e = file.readNextEvent()) {
    triggers += std::string(e->channel) == "CIB_TRIGGER";
    solutions += std::string(e->channel) == "CIB_SOLUTION";
  }
  EXPECT_GE(triggers, 60);
  EXPECT_EQ(solutions, 2);
}

TEST_F(StationSession, LinkByteErrorsAndDropsLoseNothing) {
  const RunResult r = RunSession(Options({"--rx-corrupt=0.001", "--tx-corrupt=0.001", "--rx-drop=0.001",
                                          "--tx-drop=0.001", "--seed=5"}));
  ASSERT_EQ(r.exit_code, 0) << r.message;
  EXPECT_EQ(r.summary.good_stops, 60);
  EXPECT_EQ(r.summary.flagged, 0);
  CheckFrames(r.session_dir);
}

TEST_F(StationSession, ACameraDroppingFramesIsReShot) {
  RunOptions o = Options();
  o.camera_drop_rate = 0.05;
  const RunResult r = RunSession(o);
  ASSERT_EQ(r.exit_code, 0) << r.message;
  EXPECT_EQ(r.summary.good_stops, 60);
  EXPECT_GT(r.summary.reshoots, 0);
  EXPECT_EQ(r.summary.flagged, 0);
  CheckFrames(r.session_dir);
}

TEST_F(StationSession, AStuckHomeSwitchStopsTheSessionWithItsFault) {
  const RunResult r = RunSession(Options({"--switch-stuck=1"}));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.message.find("FAULT_HOME_NOT_FOUND"), std::string::npos) << r.message;
  EXPECT_EQ(r.summary.frames_stored, 0);
  std::ifstream report(r.report_path);
  std::stringstream ss;
  ss << report.rdbuf();
  EXPECT_NE(ss.str().find("FAULT_HOME_NOT_FOUND"), std::string::npos);
}

TEST_F(StationSession, AFirmwareResetMidBlockIsResumedAtTheFirstMissingStop) {
  // Virtual time: homing ends after about 20 s, a stop takes about 1.3 s: 45 s is inside block I.
  const RunResult r = RunSession(Options({"--reset-at-us=45000000"}));
  ASSERT_EQ(r.exit_code, 0) << r.message;
  EXPECT_EQ(r.summary.resets, 1);
  EXPECT_EQ(r.summary.good_stops, 60);
  CheckFrames(r.session_dir);
}

TEST_F(StationSession, TheEmulatorKilledAndRestartedMidBlock) {
  const std::string link = (root_ / "pty").string();
  EmulatorProcess emulator(CIB_EMULATOR_PATH, {"--speed=8"}, link);
  emulator.Start();
  std::ofstream(root_ / "station.toml") << "[station]\nport = \"" << link << "\"\n";
  RunOptions o = Options();
  o.emulator = false;
  o.config_path = (root_ / "station.toml").string();
  RunResult r;
  std::thread session([&] { r = RunSession(o); });
  const fs::path frames = root_ / "sessions" / "s" / "frames.jsonl";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  while (CountLines(frames) < 10 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_GE(CountLines(frames), 10);
  emulator.Kill();  // the board is gone
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  emulator.Start();  // and back, reset, at the same path
  session.join();
  ASSERT_EQ(r.exit_code, 0) << r.message;
  EXPECT_GE(r.summary.resets, 1);
  EXPECT_EQ(r.summary.good_stops, 60);
  CheckFrames(r.session_dir);
}

TEST_F(StationSession, TheStationProcessKilledAndTheSessionResumed) {
  const std::string cib = CIB_CLI_PATH;
  const std::string out = (root_ / "sessions").string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string emu = std::string("--emulator-program=") + CIB_EMULATOR_PATH;
    ::execl(cib.c_str(), cib.c_str(), "run", "--emulator", emu.c_str(), "--emulator-arg=--speed=8", "--yes", "--no-bus",
            "--no-progress", "--output", out.c_str(), "--session", "s", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const fs::path frames = root_ / "sessions" / "s" / "frames.jsonl";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  bool exited = false;
  while (CountLines(frames) < 40 && std::chrono::steady_clock::now() < deadline && !exited) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    exited = ::waitpid(pid, nullptr, WNOHANG) == pid;
  }
  ASSERT_FALSE(exited) << "cib run ended before it could be killed";
  ::kill(pid, SIGKILL);  // no chance to clean up: as a crash or a power cut of the station computer
  ::waitpid(pid, nullptr, 0);
  const int before = CountLines(frames);
  ASSERT_GE(before, 40);
  ASSERT_LT(before, 60) << "the session ended before it could be killed";

  RunOptions o = Options();
  o.resume_dir = (root_ / "sessions" / "s").string();
  const RunResult r = RunSession(o);
  ASSERT_EQ(r.exit_code, 0) << r.message;
  CheckFrames(r.session_dir);
  // Only the stops without a frame were shot again.
  EXPECT_LE(CountLines(frames), 60 + 2);  // at most the frame in flight at the kill is shot twice
}

// Ctrl-C in `cib run` is the operator's abort: a controlled stop, the session left "aborted" (exit 1),
// and `cib resume` completes it with every stop once.
TEST_F(StationSession, CtrlCAbortsTheSessionResumably) {
  const std::string cib = CIB_CLI_PATH;
  const std::string out = (root_ / "sessions").string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string emu = std::string("--emulator-program=") + CIB_EMULATOR_PATH;
    ::execl(cib.c_str(), cib.c_str(), "run", "--emulator", emu.c_str(), "--emulator-arg=--speed=8", "--yes", "--no-bus",
            "--no-progress", "--output", out.c_str(), "--session", "s", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const fs::path frames = root_ / "sessions" / "s" / "frames.jsonl";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  bool exited = false;
  while (CountLines(frames) < 10 && std::chrono::steady_clock::now() < deadline && !exited) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    exited = ::waitpid(pid, nullptr, WNOHANG) == pid;
  }
  ASSERT_FALSE(exited) << "cib run ended before the signal";
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const SessionState st = SessionStore::Load((root_ / "sessions" / "s").string());
  EXPECT_EQ(st.state, "aborted");
  const int before = CountLines(frames);
  ASSERT_LT(before, 60) << "the session completed before the abort";
  std::ifstream ev(root_ / "sessions" / "s" / "events.jsonl");
  std::stringstream events;
  events << ev.rdbuf();
  EXPECT_NE(events.str().find("\"aborted\""), std::string::npos) << events.str();
  // The report counts what is on disk (it said "frames stored: 0" with the frames there).
  std::ifstream rep(root_ / "sessions" / "s" / "report.txt");
  std::stringstream report;
  report << rep.rdbuf();
  EXPECT_NE(report.str().find("frames stored:             " + std::to_string(before) + "\n"), std::string::npos)
      << report.str();
  EXPECT_NE(report.str().find("stops with a stored frame: "), std::string::npos) << report.str();

  RunOptions o = Options();
  o.resume_dir = (root_ / "sessions" / "s").string();
  const RunResult r = RunSession(o);
  ASSERT_EQ(r.exit_code, 0) << r.message;
  CheckFrames(r.session_dir);
  EXPECT_LE(CountLines(frames), 60 + 1);  // at most the frame in flight at the abort twice
}

// A port that is not there is named at once (no 20 s wait for a firmware) and leaves no session
// folder; a session id that would leave the sessions folder is refused before anything is made.
TEST_F(StationSession, AMissingPortOrAnEscapingSessionIdIsRefusedBeforeAFolderIsMade) {
  RunOptions o;
  o.output = (root_ / "sessions").string();
  o.port = "/dev/ttyNOPE";
  o.session_id = "p";
  o.bus = false;
  o.progress = false;
  const auto t0 = std::chrono::steady_clock::now();
  RunResult r = RunSession(o);
  EXPECT_EQ(r.exit_code, 2) << r.message;
  EXPECT_NE(r.message.find("/dev/ttyNOPE"), std::string::npos) << r.message;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  EXPECT_FALSE(fs::exists(root_ / "sessions" / "p"));
  o = Options();
  o.session_id = "../../escape";
  r = RunSession(o);
  EXPECT_EQ(r.exit_code, 2) << r.message;
  EXPECT_NE(r.message.find("--session"), std::string::npos) << r.message;
  EXPECT_FALSE(fs::exists(root_.parent_path() / "escape"));
  EXPECT_FALSE(fs::exists(root_ / "escape"));
}

// The same session against the firmware's Cortex-M image (mps2-an385) under QEMU, in real time, on
// QEMU's `-serial pty` through the termios backend. Skipped, saying why, without QEMU or the image.
// Faster mechanics than a real bar (gear 10, 90 deg/s, 100 ms settle) keep it under a minute or two;
// tools/bench/station/qemu_session.sh runs the thesis-size session with the default configuration.
TEST_F(StationSession, CompleteSessionAgainstTheQemuImage) {
  const std::string qemu = CIB_QEMU_PATH, image = CIB_QEMU_IMAGE;
  if (qemu.empty() || !fs::exists(qemu)) GTEST_SKIP() << "qemu-system-arm not found";
  if (image.empty() || !fs::exists(image))
    GTEST_SKIP() << "mps2-an385 image not built (" << image << "): cmake --preset arm && cmake --build --preset arm, "
                 << "then configure with -DCIB_ARM_IMAGE_DIR=build/arm";
  std::ofstream(root_ / "station.toml") << "[mechanics]\ngear_ratio = 10\nmax_speed_deg_s = 90.0\n"
                                        << "acceleration_deg_s2 = 360.0\n\n[homing]\nfast_speed_deg_s = 30.0\n\n"
                                        << "[trigger]\nsettle_ms = 100.0\nmin_interval_ms = 200.0\npulse_ms = 50.0\n";
  RunOptions o = Options();
  o.qemu = true;
  o.qemu_program = qemu;
  o.qemu_image = image;
  o.emulator_args = {"--start-position=4000"};  // 45 deg from the switch (gear 10)
  o.config_path = (root_ / "station.toml").string();
  const RunResult r = RunSession(o);
  ASSERT_EQ(r.exit_code, 0) << r.message;
  EXPECT_EQ(r.summary.good_stops, 60);
  EXPECT_EQ(r.summary.flagged, 0);
  EXPECT_EQ(r.summary.orphans, 0);
  ASSERT_EQ(r.summary.solutions.size(), 2u);
  EXPECT_TRUE(r.summary.solutions[1].converged);
  Drive drive;
  drive.gear_ratio = 10;
  CheckFrames(r.session_dir, 60, drive);
  CheckImagesShowTheirStops(r.session_dir, drive);
  // The report says it was the Cortex-M image: QEMU's clock sync is in it.
  std::ifstream report(r.report_path);
  std::stringstream ss;
  ss << report.rdbuf();
  EXPECT_NE(ss.str().find("clock sync: residual"), std::string::npos);
  std::cout << ss.str();
}

// A setting QEMU cannot take is refused before anything starts, naming it.
TEST_F(StationSession, QemuRefusesTheEmulatorSpeed) {
  RunOptions o = Options();
  o.qemu = true;
  o.qemu_image = "/nonexistent.elf";
  const RunResult r = RunSession(o);  // Options() asks for --speed=8
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.message.find("--speed"), std::string::npos) << r.message;
  o.emulator_args = {};
  const RunResult missing = RunSession(o);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.message.find("/nonexistent.elf"), std::string::npos) << missing.message;
}

}  // namespace
}  // namespace cib::station
