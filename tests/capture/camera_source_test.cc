// Camera sources: image sequences in order, clear errors for cameras that cannot be opened, a
// camera that delivers nothing seen as a timeout, and the synthetic camera exposing at shutter edges.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "camera_source.h"
#ifdef CIB_HAVE_RENDER
#include "render/default_scene.h"
#include "synthetic_camera.h"
#endif

namespace cib::capture {
namespace {
namespace fs = std::filesystem;

std::string ErrorOf(const std::string& spec) {
  try {
    OpenCameraSource(spec);
  } catch (const CameraError& e) {
    return e.what();
  }
  return "";
}

TEST(CameraSource, FilesAreReplayedInNameOrderThenTimeOut) {
  const fs::path dir = fs::temp_directory_path() / ("cib_files_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (int i : {2, 0, 1}) {
    cv::Mat m(8, 8, CV_8UC1, cv::Scalar(10 * i));
    cv::imwrite((dir / ("I-0" + std::to_string(i) + ".png")).string(), m);
  }
  std::ofstream(dir / "notes.txt") << "not an image";
  auto cam = OpenCameraSource("files:" + dir.string());
  for (int i = 0; i < 3; ++i) {
    auto f = cam->Next(10);
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->frame.camera_seq, static_cast<uint64_t>(i));
    EXPECT_EQ(f->image.at<uint8_t>(0, 0), 10 * i);
    EXPECT_NE(f->frame.id.find("I-0" + std::to_string(i)), std::string::npos);
  }
  EXPECT_FALSE(cam->Next(5).has_value());  // the sequence is over: no frame, no crash
  fs::remove_all(dir);
}

TEST(CameraSource, CamerasThatCannotBeOpenedSayWhich) {
  EXPECT_EQ(ErrorOf("webcam"),
            "unknown camera source \"webcam\" (gphoto2:, gphoto2:MODEL, gphoto2:usb:BUS,DEV, aravis:, aravis:DEVICE-ID, v4l2:/dev/videoN, gstreamer:PIPELINE, files:DIR, synthetic)");
  EXPECT_EQ(ErrorOf("files:/nonexistent"), "cannot open camera files:/nonexistent: /nonexistent is not a folder");
  EXPECT_EQ(ErrorOf("v4l2:/dev/video97"),
            "cannot open camera v4l2:/dev/video97 (device missing, busy, or OpenCV built without this backend)");
  const fs::path empty = fs::temp_directory_path() / ("cib_empty_" + std::to_string(::getpid()));
  fs::create_directories(empty);
  EXPECT_EQ(ErrorOf("files:" + empty.string()),
            "cannot open camera files:" + empty.string() + ": no images (png, jpg, tif, pgm, or a RAW: nef, cr2, dng, ...) in " + empty.string());
  fs::remove_all(empty);
}

#ifdef CIB_HAVE_RENDER
TEST(SyntheticCamera, ExposesAFrameAtEachShutterEdgeAndCanDropSome) {
  const render::Scene scene = render::DefaultScene();
  station::Drive drive{3200, 90};
  SyntheticCamera cam(scene, drive, {60000, 0.0, 7, {}});
  EXPECT_FALSE(cam.Next(1).has_value());
  Shot s;
  s.block = 0;
  s.stop = 3;
  s.position = drive.Microsteps(36.0);
  s.t_trigger_us = 1000000;
  s.t_exposure_us = 1040000;
  cam.OnShutter(s);
  auto f = cam.Next(1);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->frame.t_us, 1100000);
  EXPECT_EQ(f->image.cols, scene.camera.width);
  EXPECT_EQ(f->image.rows, scene.camera.height);
  // The frame shows targets: not a flat image.
  cv::Scalar mean, stddev;
  cv::meanStdDev(f->image, mean, stddev);
  EXPECT_GT(stddev[0], 5.0);

  SyntheticCamera lossy(scene, drive, {60000, 0.5, 3, {}});
  int got = 0;
  for (int k = 0; k < 40; ++k) {
    s.stop = k;
    s.position = drive.Microsteps(9.0 * k);
    lossy.OnShutter(s);
    while (lossy.Next(0)) ++got;
  }
  EXPECT_EQ(got + lossy.dropped(), 40);
  EXPECT_GT(lossy.dropped(), 5);
  EXPECT_LT(lossy.dropped(), 35);

  s.block = 7;
  EXPECT_THROW(cam.OnShutter(s), CameraError);
}
#endif

}  // namespace
}  // namespace cib::capture
