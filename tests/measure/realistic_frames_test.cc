// Acceptance of the measurement on frames like real photographs (issue 12): the default scene
// rendered with JPEG compression, vignetting, over-exposure, photon noise and motion blur along the
// bar's turn together (host/render/imaging_effects.h) is measured with every visible target found,
// no wrong identity, and a centre error within the limit; frames smeared by the bar's motion beyond
// what can be measured are flagged and give no observation. The same conditions, one at a time,
// are in docs/benchmarks.md (tools/bench/measure/realism.sh).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "measure/session_measurer.h"
#include "render/default_scene.h"
#include "render/session_writer.h"

namespace cib::measure {
namespace {

struct Measured {
  int visible = 0, found = 0, wrong = 0, unusable = 0;
  double rms_px = 0, error_over_sigma = 0;
  size_t observations = 0;
};

Measured RenderAndMeasure(const render::ImagingEffects& effects) {
  render::Scene scene = render::DefaultScene();
  scene.imaging.effects = effects;
  render::SessionOptions opt;
  opt.seed = 11;
  nlohmann::json meta;
  std::vector<std::pair<std::string, cv::Mat>> frames;
  const nlohmann::json truth = render::RenderSession(
      scene, opt, [&](const render::SessionFrame& f) { frames.emplace_back(f.image_id, f.frame.image); }, &meta);
  SessionMeasurer m(SessionMetaFromJson(meta));
  for (const auto& [id, img] : frames) m.AddFrame(id, img);
  std::map<std::pair<std::string, std::string>, cv::Point2d> exact;
  for (const auto& o : truth["observations"]) exact[{o["image"], o["point"]}] = {o["u"].get<double>(), o["v"].get<double>()};
  Measured r;
  r.visible = static_cast<int>(exact.size());
  for (const auto& q : m.Qualities()) r.unusable += q.usable() ? 0 : 1;
  double ss = 0, ss_ratio = 0;
  const std::vector<Observation> obs = m.Observations();
  r.observations = obs.size();
  for (const Observation& o : obs) {
    const auto it = exact.find({o.image, o.point});
    if (it == exact.end()) continue;  // marginal in the truth (seen although partly hidden)
    const double du = o.u - it->second.x, dv = o.v - it->second.y;
    if (std::hypot(du, dv) > 5.0) {
      ++r.wrong;
      continue;
    }
    ++r.found;
    ss += du * du + dv * dv;
    ss_ratio += (du * du + dv * dv) / (o.sigma_px * o.sigma_px);
  }
  r.rms_px = r.found ? std::sqrt(ss / (2 * r.found)) : 0.0;
  r.error_over_sigma = r.found ? std::sqrt(ss_ratio / (2 * r.found)) : 0.0;
  return r;
}

TEST(RealisticFrames, MeasuredWithinTheAcceptanceLimits) {
  render::ImagingEffects e;
  e.jpeg_quality = 85, e.vignetting = 0.35, e.exposure = 1.3, e.shot_noise = 0.3, e.motion_blur_deg = 0.1;
  const Measured r = RenderAndMeasure(e);
  std::printf("found %d of %d, wrong %d, rms %.4f px, error/sigma %.2f, %d frames unusable\n", r.found, r.visible, r.wrong,
              r.rms_px, r.error_over_sigma, r.unusable);
  EXPECT_EQ(r.unusable, 0);
  EXPECT_GE(r.found, static_cast<int>(0.98 * r.visible));
  EXPECT_EQ(r.wrong, 0);
  EXPECT_LT(r.rms_px, 0.03);
  EXPECT_LT(r.error_over_sigma, 1.6);
}

TEST(RealisticFrames, FramesSmearedByTheBarsMotionAreFlaggedNotMeasured) {
  render::ImagingEffects e;
  e.motion_blur_deg = 0.4;  // ~10 px along the rows (c = 1400 px)
  const Measured r = RenderAndMeasure(e);
  EXPECT_EQ(r.unusable, 60);
  EXPECT_EQ(r.observations, 0u);
}

}  // namespace
}  // namespace cib::measure
