// The acquisition flow against a fake firmware and a fake camera (tests/support): its phases, the
// re-shots, a firmware reset wherever it comes (counted once, the block continued at its first stop
// without a good frame), pause and resume, abort and resume, faults. The whole sessions against the
// emulator are in tests/e2e.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <thread>

#include "cib/codes.h"
#include "support/fake_camera.h"
#include "support/fake_station_link.h"
#include "render/default_scene.h"
#include "station/acquisition.h"

namespace cib::station {
namespace {
namespace fs = std::filesystem;
using testing::FakeCamera;
using testing::FakeStationLink;

constexpr int kStops = 8;  // per block, 45 deg apart: both blocks together are adjusted (block I alone is not)

class AcquisitionTest : public ::testing::Test {
 protected:
  AcquisitionTest()
      : config_(Config()), scene_(render::DefaultScene()), camera_(scene_, config_.drive, PlanFromConfig(config_)) {}
  static StationConfig Config() {
    StationConfig c;
    c.stops_per_block = kStops;
    c.frame_timeout_ms = 400;
    // What RunSession applies of the drive when the station has no model: the nominal drive, priors
    // at its resolution (8 stops 45 deg apart need them to determine alpha).
    c.applied_drive = ChooseAppliedDrive(c, std::nullopt, std::nullopt, 0);
    return c;
  }
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("cib_acq_" + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    store_.emplace(SessionStore::Create(root_.string(), "s", PlanFromConfig(config_), ""));
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(root_);
  }

  // With the fixture's camera, or another (a host-triggered one).
  AcquisitionSummary Run(const SessionState* resume = nullptr, capture::CameraSource* camera = nullptr) {
    AcquisitionCallbacks cb;
    cb.wait_for_turn = [](int) { return true; };
    cb.on_status = [this](const AcquisitionStatus& s) {
      std::lock_guard<std::mutex> l(mu_);
      if (phases_.empty() || phases_.back() != s.phase) phases_.push_back(s.phase);
      last_ = s;
    };
    const json description = SessionDescription(render::SessionSubjectOf(scene_), PlanFromConfig(config_), config_);
    Acquisition acq(config_, link_, camera ? *camera : camera_, *store_, description, cb);
    acq.SetControl(control_.get());
    return acq.Run(resume);
  }
  // Runs the session on a thread of its own (for the operator's requests from this one).
  void Start() {
    session_ = std::thread([this] {
      try {
        summary_ = Run();
      } catch (const AcquisitionError& e) {
        error_ = e.what();
      }
    });
  }
  void Join() { session_.join(); }
  std::string Commands() {
    std::string all;
    for (const std::string& c : link_.commands()) all += c + " ";
    return all;
  }

  template <typename F>
  bool WaitFor(F done, int seconds = 20) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    while (!done()) {
      if (std::chrono::steady_clock::now() > until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }
  std::vector<Phase> phases() {
    std::lock_guard<std::mutex> l(mu_);
    return phases_.empty() ? std::vector<Phase>{Phase::kIdle} : phases_;
  }
  bool Saw(Phase p) {
    const auto v = phases();
    return std::find(v.begin(), v.end(), p) != v.end();
  }
  int Frames() { return static_cast<int>(SessionStore::Load(store_->dir()).frames.size()); }
  int Events(const std::string& kind) {
    std::ifstream f(store_->dir() + "/events.jsonl");
    int n = 0;
    for (std::string line; std::getline(f, line);) n += json::parse(line).value("kind", "") == kind;
    return n;
  }

  using json = nlohmann::json;
  StationConfig config_;
  render::Scene scene_;
  FakeStationLink link_;
  FakeCamera camera_;
  std::unique_ptr<SessionControl> control_ = std::make_unique<SessionControl>();
  fs::path root_;
  std::optional<SessionStore> store_;
  std::mutex mu_;
  std::vector<Phase> phases_;
  AcquisitionStatus last_;
  std::thread session_;
  AcquisitionSummary summary_;
  std::string error_;
};

TEST(AcquisitionPhase, TheTransitionsAreThoseOfTheDiagram) {
  EXPECT_TRUE(TransitionAllowed(Phase::kIdle, Phase::kIdentify));
  EXPECT_FALSE(TransitionAllowed(Phase::kIdle, Phase::kBlock));
  EXPECT_TRUE(TransitionAllowed(Phase::kBlock, Phase::kIdentify));  // a reset
  EXPECT_TRUE(TransitionAllowed(Phase::kPaused, Phase::kIdentify));
  EXPECT_FALSE(TransitionAllowed(Phase::kBlock, Phase::kConfigure));
  EXPECT_FALSE(TransitionAllowed(Phase::kAdjust, Phase::kPausing));
  EXPECT_FALSE(TransitionAllowed(Phase::kStopping, Phase::kIdentify));
  EXPECT_TRUE(TransitionAllowed(Phase::kStopping, Phase::kAborted));
  EXPECT_FALSE(TransitionAllowed(Phase::kBlock, Phase::kAborted));
  for (Phase p : {Phase::kIdle, Phase::kHome, Phase::kBlock, Phase::kAdjust, Phase::kStopping})
    EXPECT_TRUE(TransitionAllowed(p, Phase::kFault)) << PhaseName(p);
  for (Phase end : {Phase::kDone, Phase::kAborted, Phase::kFault}) {
    EXPECT_TRUE(IsFinal(end));
    EXPECT_FALSE(TransitionAllowed(end, Phase::kIdentify)) << PhaseName(end);
    EXPECT_FALSE(TransitionAllowed(end, end)) << PhaseName(end);
  }
  EXPECT_STREQ(PhaseName(Phase::kPaused), "paused");
}

TEST_F(AcquisitionTest, ACompleteSessionGoesThroughItsPhasesInOrder) {
  const AcquisitionSummary s = Run();
  EXPECT_EQ(s.good_stops, 2 * kStops);
  EXPECT_EQ(s.frames_stored, 2 * kStops);
  EXPECT_EQ(s.reshoots, 0);
  EXPECT_EQ(s.resets, 0);
  ASSERT_FALSE(s.solutions.empty());
  EXPECT_EQ(s.solutions.back().blocks, "I+II");
  const std::vector<Phase> expected = {Phase::kIdentify, Phase::kConfigure, Phase::kHome,   Phase::kBlock, Phase::kAdjust,
                                       Phase::kTurn,     Phase::kBlock,     Phase::kAdjust, Phase::kDone};
  EXPECT_EQ(phases(), expected);
  const std::vector<std::string> commands = {"clear_fault", "configure", "home", "run_block", "run_block"};
  EXPECT_EQ(link_.commands(), commands);
  EXPECT_EQ(camera_.shutters().size(), static_cast<size_t>(2 * kStops));
  EXPECT_EQ(last_.good_stops, 2 * kStops);
  EXPECT_EQ(last_.frames_stored, 2 * kStops);
  EXPECT_EQ(last_.block, 1);
  EXPECT_EQ(last_.stops_done, kStops);
  EXPECT_EQ(SessionStore::Load(store_->dir()).state, "done");
}

TEST_F(AcquisitionTest, AFrameThatNeverCameIsShotAgainByTheHost) {
  camera_.Drop(0, 3);
  const AcquisitionSummary s = Run();
  EXPECT_EQ(s.good_stops, 2 * kStops);
  EXPECT_EQ(s.reshoots, 1);
  EXPECT_EQ(s.flagged, 0);
  EXPECT_EQ(link_.count("shoot"), 1);
  EXPECT_TRUE(Saw(Phase::kReshoot));
  EXPECT_EQ(Events("reshoot"), 1);
  EXPECT_EQ(Frames(), 2 * kStops);
}

TEST_F(AcquisitionTest, AStopWithoutAFrameAfterEveryReshootIsFlagged) {
  config_.max_reshoots = 2;
  camera_.Drop(1, 5, 100);
  const AcquisitionSummary s = Run();
  EXPECT_EQ(s.good_stops, 2 * kStops - 1);
  EXPECT_EQ(s.flagged, 1);
  EXPECT_EQ(link_.count("shoot"), 2);
  EXPECT_EQ(Events("flagged"), 1);
  EXPECT_EQ(last_.flagged, 1);
}

TEST_F(AcquisitionTest, AResetMidBlockIsCountedOnceAndTheBlockGoesOnAtItsFirstMissingStop) {
  bool once = true;
  link_.OnStop([&](int block, int stop) {
    if (block != 0 || stop != 4 || !once) return true;
    once = false;
    link_.Reset();
    return false;
  });
  const AcquisitionSummary s = Run();
  EXPECT_EQ(s.resets, 1);
  EXPECT_EQ(Events("firmware_reset"), 1);
  EXPECT_EQ(link_.count("home"), 2);
  const std::vector<std::pair<int, int>> programs = {{0, 0}, {0, 4}, {1, 0}};
  EXPECT_EQ(link_.run_blocks(), programs);
  EXPECT_EQ(s.good_stops, 2 * kStops);
  EXPECT_EQ(Frames(), 2 * kStops);
  const auto p = phases();
  const std::vector<Phase> again = {Phase::kBlock, Phase::kIdentify, Phase::kConfigure, Phase::kHome, Phase::kBlock};
  EXPECT_NE(std::search(p.begin(), p.end(), again.begin(), again.end()), p.end());
}

TEST_F(AcquisitionTest, AResetThatDropsACommandWhilePreparingIsCountedOnce) {
  link_.ResetOnCommand("home");
  const AcquisitionSummary s = Run();
  EXPECT_EQ(s.resets, 1);
  EXPECT_EQ(Events("firmware_reset"), 1);
  const std::vector<std::string> prepared = {"clear_fault", "configure", "home", "clear_fault", "configure", "home", "run_block"};
  const auto c = link_.commands();
  ASSERT_GE(c.size(), prepared.size());
  EXPECT_EQ(std::vector<std::string>(c.begin(), c.begin() + static_cast<long>(prepared.size())), prepared);
  EXPECT_EQ(link_.count("home"), 2);  // once again, not once per place that saw the reset
  EXPECT_EQ(s.good_stops, 2 * kStops);
}

// The operator's request at stop `stop` of block I, taken by the firmware at that stop: the hook
// waits until the program_control it causes has reached the fake.
std::function<bool(int, int)> AskAt(FakeStationLink& link, int stop, std::function<void()> ask) {
  auto once = std::make_shared<bool>(true);
  return [&link, stop, ask, once](int block, int k) {
    if (block != 0 || k != stop || !*once) return true;
    *once = false;
    const int before = link.count("program_control");
    ask();
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (link.count("program_control") == before && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return true;
  };
}

TEST_F(AcquisitionTest, APauseHoldsTheStationUntilResumed) {
  link_.OnStop(AskAt(link_, 2, [&] { control_->Pause(); }));
  Start();
  ASSERT_TRUE(WaitFor([&] { return phases().back() == Phase::kPaused; }));
  EXPECT_TRUE(control_->holding());
  const int held = Frames();
  EXPECT_EQ(held, 3);  // stops 0, 1, 2: the current stop is finished, its frame stored
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(Frames(), held) << "frames stored while paused";
  EXPECT_EQ(link_.triggers(), 3);
  EXPECT_EQ(control_->Resume(), "");
  Join();
  EXPECT_EQ(error_, "");
  EXPECT_EQ(summary_.good_stops, 2 * kStops);
  EXPECT_EQ(link_.count("program_control"), 2);  // PAUSE, RESUME
  EXPECT_EQ(link_.run_blocks().size(), 2u);
  EXPECT_EQ(Events("paused"), 1);
  EXPECT_EQ(Events("resumed"), 1);
}

TEST_F(AcquisitionTest, APauseAskedBeforeTheBlockHoldsItBeforeItsFirstStop) {
  EXPECT_EQ(control_->Pause(), "");
  Start();
  ASSERT_TRUE(WaitFor([&] { return phases().back() == Phase::kPaused; }));
  EXPECT_TRUE(control_->holding());
  EXPECT_EQ(link_.count("run_block"), 0);
  {
    std::lock_guard<std::mutex> l(mu_);
    EXPECT_NE(last_.message.find("before its first stop"), std::string::npos) << last_.message;
  }
  EXPECT_EQ(control_->Resume(), "");
  Join();
  EXPECT_EQ(error_, "") << Commands();
  EXPECT_EQ(summary_.good_stops, 2 * kStops);
  EXPECT_EQ(link_.count("program_control"), 0);  // nothing to pause: the program had not started
}

TEST_F(AcquisitionTest, AResetWhilePausedStartsTheProgramAgainOnlyOnResume) {
  link_.OnStop(AskAt(link_, 2, [&] { control_->Pause(); }));
  Start();
  ASSERT_TRUE(WaitFor([&] { return phases().back() == Phase::kPaused; }));
  link_.Reset();
  ASSERT_TRUE(WaitFor([&] { return link_.count("home") == 2 && phases().back() == Phase::kPaused; }));
  EXPECT_EQ(phases().back(), Phase::kPaused);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(link_.count("run_block"), 1) << "the program started again while paused";
  EXPECT_EQ(control_->Resume(), "");
  Join();
  EXPECT_EQ(error_, "");
  EXPECT_EQ(summary_.resets, 1);
  EXPECT_EQ(Events("firmware_reset"), 1);
  const std::vector<std::pair<int, int>> programs = {{0, 0}, {0, 3}, {1, 0}};
  EXPECT_EQ(link_.run_blocks(), programs);
  EXPECT_EQ(summary_.good_stops, 2 * kStops);
}

TEST_F(AcquisitionTest, AnAbortStopsTheSessionAndItsResumeShootsOnlyWhatIsMissing) {
  link_.OnStop(AskAt(link_, 3, [&] { control_->Abort(); }));
  EXPECT_THROW(Run(), SessionAborted);
  EXPECT_EQ(phases().back(), Phase::kAborted);
  EXPECT_TRUE(Saw(Phase::kStopping));
  EXPECT_EQ(Events("aborted"), 1);
  const SessionState stored = SessionStore::Load(store_->dir());
  const int before = static_cast<int>(stored.frames.size());
  EXPECT_EQ(before, 4);  // stops 0 .. 3: the one the abort reached is finished, its frame stored

  control_ = std::make_unique<SessionControl>();
  link_.OnStop(nullptr);
  store_.emplace(SessionStore::OpenForAppend(store_->dir()));
  const size_t shutters_before = camera_.shutters().size();
  const AcquisitionSummary s = Run(&stored);
  EXPECT_EQ(camera_.shutters().size() - shutters_before, static_cast<size_t>(2 * kStops - before));
  EXPECT_EQ(Frames(), 2 * kStops);
  ASSERT_FALSE(s.solutions.empty());
  EXPECT_EQ(s.solutions.back().blocks, "I+II");
}

TEST_F(AcquisitionTest, AnUnpluggedCameraHoldsTheBlockWhichGoesOnAtItsFirstMissingStopWhenItIsBack) {
  bool once = true;
  link_.OnStop([&](int block, int stop) {
    if (block == 0 && stop == 3 && once) {
      once = false;
      camera_.Unplug();  // before stop 3's shutter edge (and before the host told it of stop 2's, perhaps)
    }
    return true;
  });
  Start();
  ASSERT_TRUE(WaitFor([&] { return phases().back() == Phase::kCamera; }));
  ASSERT_TRUE(WaitFor([&] { return link_.count("program_control") == 1; }));  // the program aborted
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const int held = Frames();
  EXPECT_GE(held, 1);
  EXPECT_LE(held, 3);
  camera_.Plug();
  Join();
  EXPECT_EQ(error_, "");
  EXPECT_EQ(summary_.good_stops, 2 * kStops);
  EXPECT_EQ(Events("camera_unplugged"), 1);
  EXPECT_EQ(Events("camera_back"), 1);
  const auto programs = link_.run_blocks();
  ASSERT_EQ(programs.size(), 3u);
  EXPECT_EQ(programs[1], std::make_pair(0, held));  // from the first stop without a frame
}

TEST_F(AcquisitionTest, ACameraFaultEndsTheSessionWithItsText) {
  link_.OnStop([&](int block, int stop) {
    if (block == 0 && stop == 2) camera_.Fault("busy or silent: gp_camera_trigger_capture has not returned in 10 s");
    return true;
  });
  try {
    Run();
    FAIL() << "the session went on after a camera fault";
  } catch (const AcquisitionError& e) {
    EXPECT_NE(std::string(e.what()).find("camera: busy or silent"), std::string::npos) << e.what();
  }
  EXPECT_EQ(phases().back(), Phase::kFault);
  EXPECT_EQ(Events("camera_fault"), 1);
}

TEST_F(AcquisitionTest, AFirmwareFaultEndsTheSessionWithItsText) {
  link_.OnStop([&](int block, int stop) {
    if (block == 1 && stop == 2) link_.Fault(CIB_FAULT_LOST_STEPS, 17);
    return true;
  });
  try {
    Run();
    FAIL() << "the session went on after a fault";
  } catch (const AcquisitionError& e) {
    EXPECT_EQ(e.code(), CIB_FAULT_LOST_STEPS);
    EXPECT_NE(std::string(e.what()).find("FAULT_LOST_STEPS"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("detail 17"), std::string::npos) << e.what();
  }
  EXPECT_EQ(phases().back(), Phase::kFault);
  EXPECT_NE(last_.fault.find("FAULT_LOST_STEPS"), std::string::npos);
  EXPECT_EQ(Events("fault"), 1);
  EXPECT_EQ(SessionStore::Load(store_->dir()).state, "fault");
}

TEST_F(AcquisitionTest, AHomingFailureNamesItsCode) {
  link_.SetHomingStatus(CIB_FAULT_HOME_NOT_FOUND);
  try {
    Run();
    FAIL() << "homing failed and the session went on";
  } catch (const AcquisitionError& e) {
    EXPECT_EQ(e.code(), CIB_FAULT_HOME_NOT_FOUND);
    EXPECT_NE(std::string(e.what()).find("homing failed: FAULT_HOME_NOT_FOUND"), std::string::npos) << e.what();
  }
  EXPECT_EQ(link_.count("run_block"), 0);
}

TEST_F(AcquisitionTest, AnEmergencyStopEndsTheSessionWithItsFault) {
  control_->SetEmergencyStopper([&] { link_.Fault(CIB_FAULT_ESTOP_COMMAND); });
  link_.OnStop([&](int block, int stop) {
    if (block == 0 && stop == 2) control_->EmergencyStop();
    return true;
  });
  try {
    Run();
    FAIL() << "the session went on after an emergency stop";
  } catch (const AcquisitionError& e) {
    EXPECT_EQ(e.code(), CIB_FAULT_ESTOP_COMMAND);
  }
  EXPECT_EQ(Events("emergency_stop"), 1);
  EXPECT_EQ(phases().back(), Phase::kFault);
}

// Stop-and-wait: the host triggers the camera at each STOP_REACHED and answers the waiting program
// with exposure_done once the camera has exposed; a failed exposure is answered too (the program moves
// on) and its stop is shot again, host-triggered as well.
TEST_F(AcquisitionTest, AHostTriggeredCameraIsFiredAtEachSettledStopAndTheProgramToldWhenItHasExposed) {
  FakeCamera camera(scene_, config_.drive, PlanFromConfig(config_), 5000, capture::TriggerMode::kHost);
  camera.Drop(0, 3);  // its capture fails once
  const AcquisitionSummary s = Run(nullptr, &camera);
  EXPECT_EQ(s.good_stops, 2 * kStops);
  EXPECT_EQ(s.flagged, 0);
  EXPECT_EQ(s.orphans, 0);
  EXPECT_EQ(s.reshoots, 1);
  EXPECT_EQ(s.missed_exposures, 1);
  EXPECT_EQ(link_.triggers(), 0) << "the firmware fired no shutter line";
  EXPECT_EQ(link_.count("exposure_done"), 2 * kStops + 1) << Commands();
  EXPECT_EQ(static_cast<int>(s.stop_wait_ms.size()), 2 * kStops + 1);
  // Each stop once in order, then the failed one again.
  std::vector<std::pair<int, int>> expected;
  for (int b = 0; b < 2; ++b)
    for (int k = 0; k < kStops; ++k) {
      expected.push_back({b, k});
      if (b == 0 && k == kStops - 1) expected.push_back({0, 3});
    }
  EXPECT_EQ(camera.shutters(), expected);
  EXPECT_EQ(Events("missed_exposure"), 1);
  EXPECT_EQ(Events("stray_exposure"), 0);
  EXPECT_EQ(Events("stray_trigger"), 0);
}

}  // namespace
}  // namespace cib::station
