// Whole 2 x 30-stop sessions against the firmware emulator with a tethered camera through the real
// libgphoto2 and its ptp2 driver, on libgphoto2's virtual camera (tests/support/virtual_camera.h):
// every stop paired with its own picture, the camera's files kept byte for byte, and the camera
// unplugged mid-block and plugged back. Skipped, saying why, when the virtual camera is not built.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

#include "render/default_scene.h"
#include "support/session_checks.h"
#include "station/session_plan.h"
#include "station/session_runner.h"
#include "station/session_store.h"
#include "support/virtual_camera.h"
#include "support/virtual_station_camera.h"

namespace cib::station {
namespace {
namespace fs = std::filesystem;
using testing::ServedPictures;
using testing::VirtualCamera;

std::vector<uint8_t> Bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

class Gphoto2Session : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!VirtualCamera::Use(&why)) GTEST_SKIP() << why;
    VirtualCamera::Unplug(false);
    root_ = fs::temp_directory_path() /
            ("cib_gp2_" + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override {
    VirtualCamera::Unplug(false);
    if (!HasFailure()) fs::remove_all(root_);
  }

  // A session on the emulator (at 4 times real time: the virtual camera renders each stop's picture)
  // with the camera of `camera_toml` ([camera] and [trigger] lines).
  RunOptions Options(const std::string& camera_toml) {
    std::ofstream(root_ / "station.toml") << camera_toml;
    RunOptions o;
    o.config_path = (root_ / "station.toml").string();
    o.emulator = true;
    o.emulator_program = CIB_EMULATOR_PATH;
    o.emulator_args = {"--speed=4"};
    o.output = (root_ / "sessions").string();
    o.session_id = "s";
    o.wait_for_operator = false;
    o.bus = false;
    o.progress = false;
    o.wrap_camera = [served = served_](std::unique_ptr<capture::CameraSource> camera) -> std::unique_ptr<capture::CameraSource> {
      return std::make_unique<testing::VirtualStationCamera>(std::move(camera), render::DefaultScene(), Drive(),
                                                             PlanFromConfig(StationConfig()), served);
    };
    return o;
  }

  // Every stop's frame is the camera's own file of a picture served for that stop, byte for byte,
  // and is the file measured.
  void CheckOriginals(const std::string& dir) {
    const SessionState st = SessionStore::Load(dir);
    int checked = 0;
    for (const FrameRecord& f : st.frames) {
      ASSERT_EQ(f.originals.size(), 1u) << f.image_id;
      EXPECT_EQ(f.file, f.originals[0]) << f.image_id << ": the camera's JPEG is the frame measured";
      EXPECT_EQ(fs::path(f.file).extension(), ".jpg") << f.file;
      const std::vector<std::vector<uint8_t>> served = served_->Of(f.block, f.stop);
      EXPECT_NE(std::find(served.begin(), served.end(), Bytes(fs::path(dir) / f.file)), served.end())
          << f.file << " is not, byte for byte, a picture taken at its stop";
      EXPECT_EQ(f.metadata.value("camera", ""), "Nikon DSC D750") << f.image_id;
      ++checked;
    }
    EXPECT_GE(checked, 60);
  }

  // A whole session: 60 good stops, none lost or mis-paired, both blocks adjusted, the originals kept.
  void CheckComplete(const RunResult& r) {
    ASSERT_EQ(r.exit_code, 0) << r.message;
    EXPECT_EQ(r.summary.good_stops, 60);
    EXPECT_EQ(r.summary.flagged, 0);
    EXPECT_EQ(r.summary.orphans, 0);
    ASSERT_EQ(r.summary.solutions.size(), 2u);
    EXPECT_TRUE(r.summary.solutions[1].converged);
    testing::CheckFrames(r.session_dir);
    testing::CheckImagesShowTheirStops(r.session_dir);
    CheckOriginals(r.session_dir);
  }

  std::string Events(const std::string& dir) {
    std::ifstream f(dir + "/events.jsonl");
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }

  fs::path root_;
  std::shared_ptr<ServedPictures> served_ = std::make_shared<ServedPictures>();
};

TEST_F(Gphoto2Session, ACableSessionPairsEveryPictureWithItsStopAndKeepsItByteForByte) {
  const RunResult r = RunSession(Options("[camera]\nsource = \"gphoto2:\"\n\n[trigger]\nmode = \"cable\"\n"));
  CheckComplete(r);
  if (HasFatalFailure()) return;
  std::cout << "cable session: " << r.summary.reshoots << " re-shots, lag " << r.summary.pairing_lag_ms << " ms\n";
}

// Stop-and-wait: the host triggers the camera over USB at each settled stop and the firmware's program
// waits there until the host reports the exposure done (no shutter line, no trigger events).
TEST_F(Gphoto2Session, AUsbSessionWaitsAtEachStopForTheCameraAndPairsEveryPicture) {
  const RunResult r = RunSession(Options("[camera]\nsource = \"gphoto2:\"\n\n[trigger]\nmode = \"usb\"\n"));
  CheckComplete(r);
  if (HasFatalFailure()) return;
  EXPECT_EQ(r.summary.missed_exposures, 0);
  // Every exposure was answered to a waiting program: one wait per shot, each longer than the
  // camera's own part of it (the wait begins when the bar settled, before the host's trigger).
  const int shots = 60 + r.summary.reshoots;
  ASSERT_EQ(static_cast<int>(r.summary.stop_wait_ms.size()), shots);
  ASSERT_EQ(r.summary.exposure_ms.size(), r.summary.stop_wait_ms.size());
  for (size_t i = 0; i < r.summary.stop_wait_ms.size(); ++i) {
    EXPECT_GT(r.summary.exposure_ms[i], 0.0) << i;
    EXPECT_GE(r.summary.stop_wait_ms[i], r.summary.exposure_ms[i]) << i;
  }
  // The firmware fired no shutter line: a trigger event would have been a shot of its own.
  EXPECT_EQ(Events(r.session_dir).find("stray_trigger"), std::string::npos);
  std::ifstream report(r.report_path);
  const std::string report_text((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_NE(report_text.find("settled stop to next move: median "), std::string::npos) << report_text;
  std::vector<double> wait = r.summary.stop_wait_ms, exposure = r.summary.exposure_ms, lag = r.summary.trigger_lag_ms;
  std::sort(wait.begin(), wait.end());
  std::sort(exposure.begin(), exposure.end());
  std::sort(lag.begin(), lag.end());
  std::cout << "usb session: " << r.summary.reshoots << " re-shots; settled stop -> exposure_done (ms): median "
            << wait[wait.size() / 2] << ", max " << wait.back() << "; of it the camera, trigger -> exposure done: median "
            << exposure[exposure.size() / 2] << ", max " << exposure.back() << "; settled -> the host's trigger: median "
            << lag[lag.size() / 2] << ", max " << lag.back() << "\n";
}

TEST_F(Gphoto2Session, TheCameraUnpluggedMidBlockHoldsTheSessionUntilItIsBack) {
  RunOptions o = Options("[camera]\nsource = \"gphoto2:\"\n");
  RunResult r;
  std::thread session([&] { r = RunSession(o); });
  const std::string dir = (root_ / "sessions" / "s").string();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  while (testing::CountLines(dir + "/frames.jsonl") < 10 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_GE(testing::CountLines(dir + "/frames.jsonl"), 10);
  VirtualCamera::Unplug(true);  // the cable pulled in the middle of block I
  bool held = false;
  for (int i = 0; i < 300 && !held; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    held = SessionStore::Load(dir).state == "camera";
  }
  EXPECT_TRUE(held) << "the session did not hold for the camera";
  const int frames_when_held = testing::CountLines(dir + "/frames.jsonl");
  std::this_thread::sleep_for(std::chrono::seconds(2));
  EXPECT_EQ(testing::CountLines(dir + "/frames.jsonl"), frames_when_held) << "frames stored without a camera";
  VirtualCamera::Unplug(false);  // and plugged back
  session.join();
  ASSERT_EQ(r.exit_code, 0) << r.message;
  EXPECT_EQ(r.summary.good_stops, 60);
  EXPECT_EQ(r.summary.flagged, 0);
  testing::CheckFrames(r.session_dir);
  testing::CheckImagesShowTheirStops(r.session_dir);
  CheckOriginals(r.session_dir);
  const std::string events = Events(r.session_dir);
  EXPECT_NE(events.find("\"camera_unplugged\""), std::string::npos) << events;
  EXPECT_NE(events.find("\"camera_back\""), std::string::npos) << events;
}

}  // namespace
}  // namespace cib::station
