// The session measurer on a rendered session of the default scene: every visible target found
// with the right identity and an accurate centre; frames measured as they arrive; bad frames
// (black, saturated, blurred, from the wrong stop) flagged and kept out of the observations.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "measure/session_measurer.h"
#include "render/default_scene.h"
#include "render/scene_io.h"
#include "render/session_writer.h"

namespace cib::measure {
namespace {

struct Session {
  nlohmann::json truth, meta;
  std::vector<std::pair<std::string, cv::Mat>> frames;  // shooting order
};

// Rendered once for all tests of this file (~5 s).
const Session& DefaultSession() {
  static const Session s = [] {
    Session out;
    render::SessionOptions opt;
    opt.seed = 7;
    out.truth = render::RenderSession(
        render::DefaultScene(), opt,
        [&](const render::SessionFrame& f) { out.frames.emplace_back(f.image_id, f.frame.image); }, &out.meta);
    return out;
  }();
  return s;
}

std::map<std::pair<std::string, std::string>, nlohmann::json> TruthByKey(const nlohmann::json& truth) {
  std::map<std::pair<std::string, std::string>, nlohmann::json> m;
  for (const auto& o : truth["observations"]) m[{o["image"], o["point"]}] = o;
  return m;
}

TEST(SessionMeasurer, FindsEveryVisibleTargetWithItsIdentity) {
  const Session& s = DefaultSession();
  SessionMeasurer m(SessionMetaFromJson(s.meta));
  for (const auto& [id, img] : s.frames) m.AddFrame(id, img);
  const auto truth = TruthByKey(s.truth);
  const auto obs = m.Observations();
  int matched = 0;
  double ss = 0;
  for (const auto& o : obs) {
    const auto it = truth.find({o.image, o.point});
    if (it == truth.end()) continue;  // seen although the truth calls it marginal: checked below
    const double du = o.u - it->second["u"].get<double>(), dv = o.v - it->second["v"].get<double>();
    EXPECT_LT(std::hypot(du, dv), 0.2) << o.image << " " << o.point;
    ss += du * du + dv * dv;
    ++matched;
  }
  EXPECT_GE(matched, static_cast<int>(0.99 * truth.size()));
  // Observations not in the truth must still be the right target (no wrong identities).
  for (const auto& o : obs) {
    if (truth.count({o.image, o.point})) continue;
    bool near_its_own = false;
    for (const auto& f : s.truth["frames"])
      if (f["image"] == o.image)
        for (const auto& h : f["not_visible"])
          if (h["point"] == o.point && std::hypot(h["u"].get<double>() - o.u, h["v"].get<double>() - o.v) < 0.5)
            near_its_own = true;
    EXPECT_TRUE(near_its_own) << o.image << " " << o.point;
  }
  EXPECT_LT(std::sqrt(ss / (2 * matched)), 0.05);
  for (const auto& q : m.Qualities()) EXPECT_TRUE(q.usable()) << q.image;
}

TEST(SessionMeasurer, BlockIsCompleteWithItsLastFrame) {
  const Session& s = DefaultSession();
  SessionMeasurer m(SessionMetaFromJson(s.meta));
  size_t i = 0;
  for (; i + 1 < s.frames.size() && s.frames[i + 1].first.rfind("I-", 0) == 0; ++i) {
    m.AddFrame(s.frames[i].first, s.frames[i].second);
    EXPECT_FALSE(m.BlockComplete("I"));
  }
  const size_t before = m.Observations().size();
  EXPECT_GT(before, 0u);  // observations are there frame by frame
  m.AddFrame(s.frames[i].first, s.frames[i].second);
  EXPECT_EQ(s.frames[i].first, "I-29");
  EXPECT_TRUE(m.BlockComplete("I"));
  EXPECT_FALSE(m.BlockComplete("II"));
  for (const auto& q : m.Qualities()) EXPECT_GE(q.stop_check_px, 0.0) << q.image;  // checked at completion
  EXPECT_THROW(m.AddFrame("III-00", s.frames[0].second), MeasureError);
}

TEST(SessionMeasurer, BadFramesAreReportedNotMeasured) {
  const Session& s = DefaultSession();
  SessionMeasurer m(SessionMetaFromJson(s.meta));
  std::map<std::string, cv::Mat> by_id(s.frames.begin(), s.frames.end());
  std::map<std::string, std::string> expect = {{"I-03", "black"},      {"I-07", "saturated"}, {"I-12", "blurred"},
                                               {"I-18", "wrong_stop"}, {"I-25", "wrong_stop"}};
  expect["II-10"] = "wrong_stop";  // block II is checked the same way
  for (const auto& [id, img] : s.frames) {
    cv::Mat f = img;
    if (id == "II-10") f = by_id.at("II-11");
    if (id == "I-03") f = cv::Mat::zeros(img.size(), CV_8UC1);
    if (id == "I-07") img.convertTo(f, CV_8U, 4.0);
    if (id == "I-12") cv::GaussianBlur(img, f, cv::Size(0, 0), 2.5);
    if (id == "I-18") f = by_id.at("I-19");  // the bar had already moved one stop on
    if (id == "I-25") f = by_id.at("I-27");
    m.AddFrame(id, f);
  }
  ASSERT_TRUE(m.BlockComplete("I"));
  ASSERT_TRUE(m.BlockComplete("II"));
  for (const auto& q : m.Qualities()) {
    const auto it = expect.find(q.image);
    if (it == expect.end()) {
      EXPECT_TRUE(q.usable()) << q.image << " flagged " << (q.flags.empty() ? "" : q.flags[0]);
      continue;
    }
    EXPECT_FALSE(q.usable()) << q.image;
    EXPECT_NE(std::find(q.flags.begin(), q.flags.end(), it->second), q.flags.end()) << q.image << " not " << it->second;
  }
  for (const auto& q : m.Qualities()) {
    if (q.image == "I-18") {
      EXPECT_NEAR(q.alpha_offset_deg, 12.0, 1.0);
    }
    if (q.image == "I-25") {
      EXPECT_NEAR(q.alpha_offset_deg, 24.0, 1.0);
    }
    if (q.image == "II-10") {
      EXPECT_NEAR(q.alpha_offset_deg, 12.0, 1.0);
    }
  }
  for (const auto& o : m.Observations()) EXPECT_EQ(expect.count(o.image), 0u) << o.image;
  // The project names the set-aside frames and leaves them out of the block.
  const nlohmann::json p = m.ProjectDocument();
  for (const auto& im : p["blocks"][0]["images"]) EXPECT_EQ(expect.count(im["id"]), 0u);
}

}  // namespace
}  // namespace cib::measure

namespace cib::measure {
namespace {

// The mixed scene: a third of the pole targets uncoded (Fig. 10a), some retro (Fig. 10b). Their
// points are named by the measurement ("N001"...): each must sit on one truth target in every
// image, no two on the same target, and every visible one must be found.
TEST(SessionMeasurer, GuidedProcedureFindsUncodedTargets) {
  const render::Scene scene = render::ReadSceneFile(std::string(CIB_SOURCE_DIR) + "/tools/scenes/experiment1-mixed.json");
  nlohmann::json meta;
  std::vector<std::pair<std::string, cv::Mat>> frames;
  render::SessionOptions opt;
  opt.seed = 3;
  const nlohmann::json truth = render::RenderSession(
      scene, opt, [&](const render::SessionFrame& f) { frames.emplace_back(f.image_id, f.frame.image); }, &meta);
  SessionMeasurer m(SessionMetaFromJson(meta));
  for (const auto& [id, img] : frames) m.AddFrame(id, img);
  std::set<std::string> uncoded;
  for (const auto& t : scene.field.targets)
    if (t.kind != render::TargetKind::kCoded) uncoded.insert(t.id);
  // Truth positions of every target in every image.
  std::map<std::string, std::vector<std::tuple<std::string, double, double>>> where;
  for (const auto& o : truth["observations"]) where[o["image"]].emplace_back(o["point"], o["u"], o["v"]);
  std::map<std::string, std::string> identity;  // measured id -> truth id
  std::set<std::pair<std::string, std::string>> found;
  double ss = 0;
  int n = 0;
  for (const Observation& o : m.Observations()) {
    if (o.point[0] != 'N') continue;
    std::string best;
    double bd = 1e9, bu = 0, bv = 0;
    for (const auto& [p, u, v] : where[o.image])
      if (std::hypot(u - o.u, v - o.v) < bd) bd = std::hypot(u - o.u, v - o.v), best = p, bu = u, bv = v;
    if (bd > 3.0) continue;  // a target the truth calls marginal (partly outside or hidden)
    ASSERT_TRUE(uncoded.count(best)) << o.point << " on coded target " << best;
    auto [it, fresh] = identity.insert({o.point, best});
    EXPECT_EQ(it->second, best) << o.point << " in " << o.image;  // one point, one target
    found.insert({o.image, best});
    ss += (o.u - bu) * (o.u - bu) + (o.v - bv) * (o.v - bv), ++n;
  }
  std::set<std::string> targets;
  for (const auto& [mid, tid] : identity) EXPECT_TRUE(targets.insert(tid).second) << tid << " measured twice";
  int visible = 0;
  for (const auto& o : truth["observations"])
    if (uncoded.count(o["point"])) {
      ++visible;
      EXPECT_TRUE(found.count({o["image"], o["point"]})) << o["image"] << " " << o["point"];
    }
  EXPECT_GT(visible, 100);
  EXPECT_LT(std::sqrt(ss / (2 * n)), 0.05);
}

}  // namespace
}  // namespace cib::measure
