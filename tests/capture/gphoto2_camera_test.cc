// The gphoto2 source against the real libgphoto2 and its ptp2 driver, talking to libgphoto2's own
// virtual camera (tests/support/virtual_camera.h): detection, the source strings, the files of each
// exposure byte for byte in cable and in USB mode, the camera unplugged and back, a busy camera
// turned into a fault by the watchdog, a camera held by another program named with its holder. The
// parts that need no camera (the source strings, who holds a device node) are tested on their own.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "capture/gphoto2_camera.h"
#include "capture/gphoto2_spec.h"
#include "support/virtual_camera.h"

namespace cib::capture {
namespace {
namespace fs = std::filesystem;
using testing::VirtualCamera;

TEST(Gphoto2Spec, NamesTheFirstCameraAModelOrAPort) {
  Gphoto2Spec s;
  EXPECT_EQ(ParseGphoto2Spec("gphoto2:", &s), "");
  EXPECT_EQ(s.model, "");
  EXPECT_EQ(s.port, "");
  EXPECT_EQ(ParseGphoto2Spec("gphoto2:Nikon DSC D750", &s), "");
  EXPECT_EQ(s.model, "Nikon DSC D750");
  EXPECT_EQ(ParseGphoto2Spec("gphoto2:usb:001,007", &s), "");
  EXPECT_EQ(s.port, "usb:001,007");
  EXPECT_NE(ParseGphoto2Spec("gphoto2:usb:1,7", &s).find("usb:BUS,DEV"), std::string::npos);
  EXPECT_NE(ParseGphoto2Spec("v4l2:/dev/video0", &s), "");
}

// A /proc of one process holding a device node.
class Holders : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("cib_holders_" + std::to_string(::getpid()));
    fs::create_directories(root_ / "proc/4242/fd");
    fs::create_directories(root_ / "proc/77/fd");
    fs::create_directories(root_ / "proc/self");  // not a pid: skipped
    std::ofstream(root_ / "proc/4242/comm") << "gvfsd-gphoto2\n";
    std::ofstream(root_ / "proc/77/comm") << "bash\n";
    fs::create_symlink("/dev/bus/usb/001/007", root_ / "proc/4242/fd/9");
    fs::create_symlink("/dev/pts/1", root_ / "proc/77/fd/0");
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path root_;
};

TEST_F(Holders, TheDesktopHoldingTheCameraIsNamedWithHowToFreeIt) {
  const std::vector<std::string> who = ProcessesHolding("/dev/bus/usb/001/007", (root_ / "proc").string());
  ASSERT_EQ(who.size(), 1u);
  EXPECT_EQ(who[0], "gvfsd-gphoto2 (pid 4242)");
  const std::string advice = ClaimAdvice("usb:001,007", "/dev/bus/usb", (root_ / "proc").string());
  EXPECT_NE(advice.find("gvfsd-gphoto2 (pid 4242)"), std::string::npos) << advice;
  EXPECT_NE(advice.find("gio mount -s gphoto2"), std::string::npos) << advice;
  EXPECT_NE(advice.find("gvfs-gphoto2-volume-monitor"), std::string::npos) << advice;
  const std::string nobody = ClaimAdvice("usb:001,008", "/dev/bus/usb", (root_ / "proc").string());
  EXPECT_NE(nobody.find("no process of this user has /dev/bus/usb/001/008 open"), std::string::npos) << nobody;
}

class VirtualCameraTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!VirtualCamera::Use(&why)) GTEST_SKIP() << why;
    VirtualCamera::Unplug(false);
    VirtualCamera::Busy(false);
    VirtualCamera::Claimed(false);
  }
  void TearDown() override {
    VirtualCamera::Unplug(false);
    VirtualCamera::Busy(false);
    VirtualCamera::Claimed(false);
  }
  static CameraOptions Options(TriggerMode mode) {
    CameraOptions o;
    o.trigger = mode;
    o.busy_timeout_s = 1.0;
    return o;
  }
  // A picture that says which it is: a white disc whose place moves with k.
  static cv::Mat Picture(int k) {
    cv::Mat m(480, 640, CV_8UC1, cv::Scalar(40));
    cv::circle(m, cv::Point(60 + 50 * k, 240), 30, cv::Scalar(230), -1);
    return m;
  }
  template <typename F>
  static std::optional<CameraNotice> WaitNotice(Gphoto2Camera& camera, F wanted, int seconds = 10) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    while (std::chrono::steady_clock::now() < until) {
      if (auto n = camera.NextNotice()) {
        if (wanted(*n)) return n;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    return std::nullopt;
  }
  static void ExpectShows(const CapturedImage& c, int k) {
    ASSERT_FALSE(c.image.empty());
    cv::Mat grey = c.image;
    if (grey.channels() == 3) cv::cvtColor(grey, grey, cv::COLOR_BGR2GRAY);
    cv::Mat diff;
    cv::absdiff(grey, Picture(k), diff);
    EXPECT_LT(cv::mean(diff)[0], 3.0) << "the frame does not show picture " << k;
  }
};

TEST_F(VirtualCameraTest, LibgphotoDetectsIt) {
  const std::vector<DetectedCamera> found = DetectGphoto2Cameras();
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].model, "Nikon DSC D750");
  EXPECT_EQ(found[0].port, "usb:001,001");
}

TEST_F(VirtualCameraTest, TheSourceNamesWhatItDidNotFind) {
  EXPECT_NE(Gphoto2Camera("gphoto2:usb:001,001", Options(TriggerMode::kLine)).Describe().find("Nikon DSC D750 at usb:001,001"),
            std::string::npos);
  try {
    Gphoto2Camera("gphoto2:Canon EOS 5D", Options(TriggerMode::kLine));
    FAIL() << "a model that is not there was opened";
  } catch (const CameraError& e) {
    EXPECT_NE(std::string(e.what()).find("no \"Canon EOS 5D\" among the cameras found (Nikon DSC D750 at usb:001,001)"),
              std::string::npos)
        << e.what();
  }
  VirtualCamera::Unplug(true);
  try {
    Gphoto2Camera("gphoto2:", Options(TriggerMode::kLine));
    FAIL() << "an unplugged camera was opened";
  } catch (const CameraError& e) {
    EXPECT_NE(std::string(e.what()).find("no camera found"), std::string::npos) << e.what();
  }
}

TEST_F(VirtualCameraTest, CableModeDeliversEachExposureByteForByte) {
  Gphoto2Camera camera("gphoto2:", Options(TriggerMode::kLine));
  int64_t last_t = 0;
  for (int k = 0; k < 4; ++k) {
    const std::vector<uint8_t> served = VirtualCamera::SetPicture(Picture(k));
    camera.Post([](Gphoto2Session& s) { VirtualCamera::Inject(s); });
    std::optional<CapturedImage> c = camera.Next(5000);
    ASSERT_TRUE(c) << "no frame for exposure " << k;
    ASSERT_EQ(c->originals.size(), 1u);
    EXPECT_EQ(c->originals[0].bytes, served) << "not the camera's file byte for byte";
    EXPECT_NE(c->originals[0].name.find(".JPG"), std::string::npos) << c->originals[0].name;
    EXPECT_EQ(c->decoded_from, 0);
    EXPECT_EQ(c->frame.camera_seq, static_cast<uint64_t>(k));
    EXPECT_GT(c->frame.t_us, last_t);
    last_t = c->frame.t_us;
    ExpectShows(*c, k);
    EXPECT_EQ(c->metadata.value("camera", ""), "Nikon DSC D750");
  }
}

TEST_F(VirtualCameraTest, UsbModeAnswersEachTriggerThenDeliversItsFile) {
  Gphoto2Camera camera("gphoto2:", Options(TriggerMode::kHost));
  EXPECT_EQ(camera.trigger_mode(), TriggerMode::kHost);
  for (int k = 0; k < 3; ++k) {
    const std::vector<uint8_t> served = VirtualCamera::SetPicture(Picture(k));
    const int64_t asked = HostTimeUs();
    camera.Trigger({0, k, 1000 * k});
    const auto exposed = WaitNotice(camera, [](const CameraNotice& n) { return n.kind == CameraNotice::Kind::kExposed; });
    ASSERT_TRUE(exposed) << "no answer to trigger " << k;
    EXPECT_TRUE(exposed->ok) << exposed->message;
    EXPECT_EQ(exposed->block, 0);
    EXPECT_EQ(exposed->stop, k);
    EXPECT_GE(exposed->t_us, asked);
    std::optional<CapturedImage> c = camera.Next(5000);
    ASSERT_TRUE(c);
    ASSERT_EQ(c->originals.size(), 1u);
    EXPECT_EQ(c->originals[0].bytes, served);
    ExpectShows(*c, k);
  }
}

TEST_F(VirtualCameraTest, AnUnpluggedCameraIsNoticedFoundAgainAndGoesOn) {
  Gphoto2Camera camera("gphoto2:", Options(TriggerMode::kLine));
  VirtualCamera::Unplug(true);
  const auto gone = WaitNotice(camera, [](const CameraNotice& n) { return n.kind == CameraNotice::Kind::kUnplugged; });
  ASSERT_TRUE(gone) << "the unplug was not noticed";
  EXPECT_NE(gone->message.find("unplugged"), std::string::npos) << gone->message;
  EXPECT_NE(camera.Describe().find("unplugged"), std::string::npos);
  VirtualCamera::Unplug(false);
  const auto back = WaitNotice(camera, [](const CameraNotice& n) { return n.kind == CameraNotice::Kind::kBack; });
  ASSERT_TRUE(back) << "the camera was not found again";
  EXPECT_NE(back->message.find("Nikon DSC D750 back at usb:001,001"), std::string::npos) << back->message;
  const std::vector<uint8_t> served = VirtualCamera::SetPicture(Picture(5));
  camera.Post([](Gphoto2Session& s) { VirtualCamera::Inject(s); });
  std::optional<CapturedImage> c = camera.Next(5000);
  ASSERT_TRUE(c) << "no frame after the camera came back";
  EXPECT_EQ(c->originals.at(0).bytes, served);
}

TEST_F(VirtualCameraTest, ABusyCameraBecomesAFaultWithItsText) {
  Gphoto2Camera camera("gphoto2:", Options(TriggerMode::kHost));
  VirtualCamera::Busy(true);
  camera.Trigger({0, 0, 0});
  const auto fault = WaitNotice(camera, [](const CameraNotice& n) { return n.kind == CameraNotice::Kind::kFault; });
  ASSERT_TRUE(fault) << "the watchdog did not fire";
  EXPECT_NE(fault->message.find("busy or silent: gp_camera_trigger_capture has not returned in 1 s"), std::string::npos)
      << fault->message;
  VirtualCamera::Busy(false);  // so that its thread can end with the source
}

TEST_F(VirtualCameraTest, ACameraHeldByAnotherProgramNamesIt) {
  // Another program with the camera's device node open, as gvfs would have /dev/bus/usb/001/001.
  const fs::path usb = fs::path(VirtualCamera::dir()).parent_path() / "usb";
  fs::create_directories(usb / "001");
  std::ofstream(usb / "001" / "001") << "";
  const pid_t holder = ::fork();
  ASSERT_GE(holder, 0);
  if (holder == 0) {
    const int fd = ::open((usb / "001" / "001").c_str(), O_RDONLY);
    (void)fd;
    ::execlp("sleep", "sleep", "30", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // until it has exec'd, holding it
  VirtualCamera::Claimed(true);
  Gphoto2Session::Options where;
  where.usb_device_root = usb.string();
  try {
    Gphoto2Camera("gphoto2:", Options(TriggerMode::kLine), where);
    ADD_FAILURE() << "a camera held by another program was opened";
  } catch (const CameraError& e) {
    EXPECT_NE(std::string(e.what()).find("could not claim the USB device"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sleep (pid " + std::to_string(holder) + ")"), std::string::npos) << e.what();
  }
  ::kill(holder, SIGKILL);
  ::waitpid(holder, nullptr, 0);
}

}  // namespace
}  // namespace cib::capture
