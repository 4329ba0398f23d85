// What real cameras do to a frame (host/render/imaging_effects.h): each option of the scene's
// "imaging" object checked with its field named, and each effect doing what it says on a frame.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "render/default_scene.h"
#include "render/frame_renderer.h"
#include "render/imaging_effects.h"
#include "render/scene_io.h"

namespace cib::render {
namespace {

// The message of the SceneError the scene with imaging.key = value raises ("" if none).
std::string ErrorOf(const char* key, const nlohmann::json& value) {
  nlohmann::json doc = SceneToJson(DefaultScene());
  doc["imaging"][key] = value;
  try {
    SceneFromJson(doc);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(ImagingEffects, EachOptionIsCheckedWithItsFieldNamed) {
  const std::pair<const char*, nlohmann::json> bad[] = {
      {"exposure", 0.0},        {"exposure", -1},         {"vignetting", 0.99},   {"vignetting", -0.1},
      {"shot_noise", -2},       {"motion_blur_deg", 30},  {"jpeg_quality", 101},  {"jpeg_quality", 50.5},
      {"jpeg_quality", "high"}, {"exposure", 1e300}};
  for (const auto& [key, value] : bad) {
    const std::string e = ErrorOf(key, value);
    EXPECT_NE(e.find(std::string("imaging.") + key), std::string::npos) << key << " = " << value.dump() << ": " << e;
  }
  for (const auto& [key, value] : std::vector<std::pair<const char*, nlohmann::json>>{
           {"exposure", 1.8}, {"vignetting", 0.4}, {"shot_noise", 0.5}, {"motion_blur_deg", 1.5}, {"jpeg_quality", 0}, {"jpeg_quality", 85}})
    EXPECT_EQ(ErrorOf(key, value), "") << key;
  // They survive the round trip through the scene file.
  nlohmann::json doc = SceneToJson(DefaultScene());
  doc["imaging"]["jpeg_quality"] = 70;
  doc["imaging"]["vignetting"] = 0.3;
  const Scene s = SceneFromJson(SceneToJson(SceneFromJson(doc)));
  EXPECT_EQ(s.imaging.effects.jpeg_quality, 70);
  EXPECT_DOUBLE_EQ(s.imaging.effects.vignetting, 0.3);
}

cv::Mat Uniform(float grey) { return cv::Mat(300, 400, CV_32F, cv::Scalar(grey)); }

TEST(ImagingEffects, VignettingDarkensTheCornersByItsAmount) {
  cv::Mat img = Uniform(200);
  ApplyVignetting(0.4, img);
  EXPECT_NEAR(img.at<float>(0, 0) / 200.0, 0.6, 0.01);
  EXPECT_NEAR(img.at<float>(150, 200) / 200.0, 1.0, 0.001);
  EXPECT_LT(img.at<float>(150, 399), img.at<float>(150, 300));  // falls off monotonically
}

double StdDev(const cv::Mat& m) {
  cv::Scalar mean, sd;
  cv::meanStdDev(m, mean, sd);
  return sd[0];
}

TEST(ImagingEffects, PhotonNoiseGrowsWithBrightness) {
  const double read = 1.0, k = 0.5;
  cv::Mat dark = Uniform(20), bright = Uniform(200);
  AddSensorNoise(read, k, 1, dark);
  AddSensorNoise(read, k, 2, bright);
  EXPECT_NEAR(StdDev(dark), std::sqrt(read * read + k * 20), 0.1);
  EXPECT_NEAR(StdDev(bright), std::sqrt(read * read + k * 200), 0.3);
  cv::Mat flat = Uniform(200);
  AddSensorNoise(read, 0.0, 3, flat);
  EXPECT_NEAR(StdDev(flat), read, 0.05);
}

TEST(ImagingEffects, JpegLosesMoreAtLowerQuality) {
  cv::Mat img(240, 320, CV_8U);
  cv::randu(img, 0, 255);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.5);
  auto loss = [&](int q) { return cv::norm(JpegRoundTrip(img, q), img, cv::NORM_L2) / std::sqrt(img.total()); };
  EXPECT_EQ(loss(0), 0.0);  // quality 0: no compression
  EXPECT_GT(loss(30), 1.5 * loss(95));
  EXPECT_GT(loss(95), 0.0);
}

TEST(ImagingEffects, OverExposureClipsTheWhitesAfterTheBlur) {
  cv::Mat refl(100, 100, CV_32F, cv::Scalar(0.06f));
  refl.colRange(50, 100).setTo(0.9f);  // a black-white edge
  FrameConditions c;
  c.noise_grey = 0, c.blur_px = 1.0;
  c.effects.exposure = 2.0;
  const cv::Mat out = FinishFrame(refl, 235.0, c);
  EXPECT_EQ(out.at<uchar>(50, 90), 255);
  // The ramp of the edge is clipped on its bright side: the mid grey moves into the white half.
  EXPECT_EQ(out.at<uchar>(50, 52), 255);
  EXPECT_LT(out.at<uchar>(50, 47), 100);
}

TEST(ImagingEffects, MotionBlurFollowsTheBarsTurn) {
  Scene s = DefaultScene();
  s.imaging.effects.motion_blur_deg = 0.5;
  const BlockPlan& block = s.blocks[0];
  const FrameConditions c = BlockFrameConditions(s, block, 30.0);
  // The bar turns about the vertical: the image moves along the rows by about c * 0.5 deg.
  const double expected = s.camera.c * 0.5 * M_PI / 180;
  EXPECT_GT(c.motion_blur_px, 0.7 * expected);
  EXPECT_LT(c.motion_blur_px, 1.3 * expected);
  EXPECT_LT(std::abs(std::sin(c.motion_blur_angle_deg * M_PI / 180)), 0.2) << c.motion_blur_angle_deg;
  // A box of that length along that direction: a vertical edge smears, a horizontal one does not.
  cv::Mat v_edge(60, 60, CV_32F, cv::Scalar(0)), h_edge(60, 60, CV_32F, cv::Scalar(0));
  v_edge.colRange(30, 60).setTo(200), h_edge.rowRange(30, 60).setTo(200);
  ApplyMotionBlur(8.0, c.motion_blur_angle_deg, v_edge);
  ApplyMotionBlur(8.0, c.motion_blur_angle_deg, h_edge);
  EXPECT_GT(v_edge.at<float>(30, 27), 10);  // 3 px before the edge, inside the 8 px ramp
  EXPECT_LT(v_edge.at<float>(30, 27), 100);
  EXPECT_LT(h_edge.at<float>(27, 30), 10);
  Scene still = DefaultScene();
  EXPECT_EQ(BlockFrameConditions(still, still.blocks[0], 30.0).motion_blur_px, 0.0);
}

}  // namespace
}  // namespace cib::render
