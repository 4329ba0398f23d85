// session.json is validated before any frame is looked at (docs/errors.md): a refusal names the
// field and the value; frames that cannot be read are named with their reason.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

#include "measure/session_folder.h"
#include "measure/session_meta.h"

namespace cib::measure {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json Meta() {
  return json::parse(R"({"format": "cib-session/1",
    "camera": {"width": 1280, "height": 1024, "c": 1400},
    "blocks": [{"id": "I", "radius": 0.48, "images": [{"id": "I-00", "alpha": 0}, {"id": "I-01", "alpha": 12}]},
               {"id": "II", "phi": 180, "radius": 0.49, "images": [{"id": "II-00", "alpha": 0}]}],
    "targets": [{"point": "P01", "kind": "coded", "code": 16}, {"point": "P02", "kind": "coded", "code": 45}],
    "distances": [{"from": "P01", "to": "P02", "d": 1.5}]})");
}

std::string Refusal(const json& doc) {
  try {
    SessionMetaFromJson(doc);
  } catch (const MeasureError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(SessionMeta, WhatHasNoMeaningIsRefusedNamingFieldAndValue) {
  EXPECT_EQ(Refusal(Meta()), "(accepted)");
  json d = Meta();
  d["camera"]["width"] = 0;
  EXPECT_EQ(Refusal(d), "camera.width: must be a whole number in 1 .. 100000 (got 0)");
  d = Meta();
  d["camera"]["c"] = -1;
  EXPECT_EQ(Refusal(d), "camera.c: must be > 0 (got -1)");
  d = Meta();
  d["blocks"][0]["radius"] = 0;
  EXPECT_EQ(Refusal(d), "blocks[0].radius: must be > 0 (got 0)");
  d = Meta();
  d["targets"][1]["code"] = 3;  // a marker whose centre is black: never one of our targets
  EXPECT_NE(Refusal(d).find("targets[1].code: ArUco id 3 is not one of the usable codes"), std::string::npos);
  d = Meta();
  d["blocks"][1]["images"][0]["id"] = "I-01";  // two frames, one id: one was silently dropped
  EXPECT_EQ(Refusal(d), "blocks[1].images[0].id: \"I-01\" is also blocks[0].images[1]: every frame needs its own id");
  d = Meta();
  d["blocks"][0]["images"][0]["file"] = "../../etc/passwd";
  EXPECT_NE(Refusal(d).find("blocks[0].images[0].file: must be a path inside the session folder"), std::string::npos);
  d = Meta();
  d["distances"][0]["d"] = -2;
  EXPECT_EQ(Refusal(d), "distances[0].d: must be > 0 (got -2)");
  d = Meta();
  d["distances"][0]["to"] = "P09";
  EXPECT_EQ(Refusal(d), "distances[0].to: \"P09\" is not one of the targets");
}

TEST(SessionMeta, SuspiciousValuesAndUnknownFieldsAreWarnings) {
  json d = Meta();
  d["camera"]["a"] = 1.5;
  d["blocks"][0]["colour"] = "red";
  const SessionMeta m = SessionMetaFromJson(d);
  ASSERT_EQ(m.warnings.size(), 2u);
  EXPECT_NE(m.warnings[0].find("camera.a: affinity 1.5 is far from 1"), std::string::npos) << m.warnings[0];
  EXPECT_NE(m.warnings[1].find("blocks[0].colour: unknown field ignored"), std::string::npos) << m.warnings[1];
}

TEST(SessionMeta, OptionsOutsideTheirMeaningAreRefused) {
  MeasureOptions o;
  o.max_blur_sigma_px = -5;
  EXPECT_THROW(o.Check(), MeasureError);
  o.max_blur_sigma_px = std::nan("");
  EXPECT_THROW(o.Check(), MeasureError);
  o = MeasureOptions();
  EXPECT_NO_THROW(o.Check());
}

TEST(SessionFolder, FramesThatCannotBeReadAreNamedWithTheReason) {
  const fs::path dir = fs::temp_directory_path() / ("cib_frames_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "folder.png");
  std::string why;
  EXPECT_TRUE(ReadFrameFile((dir / "missing.png").string(), &why).empty());
  EXPECT_EQ(why, "no such file");
  EXPECT_TRUE(ReadFrameFile((dir / "folder.png").string(), &why).empty());
  EXPECT_EQ(why, "is a directory");
  // A PNG cut short: libpng's complaint is in the reason, not on stderr.
  std::vector<uchar> png;
  cv::imencode(".png", cv::Mat(64, 64, CV_8UC1, cv::Scalar(128)), png);
  std::ofstream(dir / "cut.png", std::ios::binary).write(reinterpret_cast<const char*>(png.data()), 40);
  testing::internal::CaptureStderr();
  EXPECT_TRUE(ReadFrameFile((dir / "cut.png").string(), &why).empty());
  const std::string leaked = testing::internal::GetCapturedStderr();
  EXPECT_EQ(leaked, "");
  EXPECT_NE(why.find("not an image OpenCV can decode (40 bytes)"), std::string::npos) << why;
  std::ofstream(dir / "good.png", std::ios::binary).write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  EXPECT_EQ(ReadFrameFile((dir / "good.png").string(), &why).cols, 64);
  fs::remove_all(dir);
}

TEST(SessionFolder, UnreadableFramesAreFlaggedNotMeasuredAsBlack) {
  const fs::path dir = fs::temp_directory_path() / ("cib_folder_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "session.json") << Meta().dump();
  const SessionMeasurer m = MeasureFolder(dir.string());
  ASSERT_EQ(m.Qualities().size(), 3u);
  for (const FrameQuality& q : m.Qualities()) {
    EXPECT_EQ(q.flags, std::vector<std::string>{"unreadable"}) << q.image;
    ASSERT_EQ(q.notes.size(), 1u);
    EXPECT_EQ(q.notes[0], q.image + ".png (no such file)");
  }
  EXPECT_TRUE(m.Project()["observations"].empty());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cib::measure
