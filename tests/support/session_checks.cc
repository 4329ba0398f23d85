#include "session_checks.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render/default_scene.h"
#include "render/frame_renderer.h"
#include "station/session_store.h"

namespace cib::testing {
using station::FrameRecord;
using station::SessionState;
using station::SessionStore;

void CheckFrames(const std::string& dir, int expected_stops, const station::Drive& drive) {
  const SessionState st = SessionStore::Load(dir);
  std::set<std::pair<int, int>> stops;
  std::set<std::string> files;
  for (const FrameRecord& f : st.frames) {
    ASSERT_GE(f.block, 0);
    ASSERT_LT(f.block, static_cast<int>(st.plan.stops.size()));
    const int32_t commanded = st.plan.stops[static_cast<size_t>(f.block)][static_cast<size_t>(f.stop)];
    EXPECT_LE(std::abs(f.position - commanded), 1) << f.image_id;
    EXPECT_NEAR(f.alpha_deg, drive.Degrees(commanded), drive.ResolutionDeg()) << f.image_id;
    EXPECT_TRUE(files.insert(f.file).second) << "two records for " << f.file;
    stops.insert({f.block, f.stop});
  }
  EXPECT_EQ(static_cast<int>(stops.size()), expected_stops);
}

void CheckImagesShowTheirStops(const std::string& dir, const station::Drive& drive) {
  const SessionState st = SessionStore::Load(dir);
  const render::Scene scene = render::DefaultScene();
  const render::FrameRenderer renderer(scene);
  int checked = 0;
  for (int b = 0; b < 2; ++b)
    for (int k = 2; k < 30; k += 9) {
      const FrameRecord* f = st.FrameOf(b, k);
      ASSERT_NE(f, nullptr);
      cv::Mat stored = cv::imread(dir + "/" + f->file, cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(stored.empty());
      auto score = [&](int stop) {
        const double alpha = drive.Degrees(st.plan.stops[static_cast<size_t>(b)][static_cast<size_t>(stop)]);
        render::FrameConditions c;
        c.noise_grey = 0;
        cv::Mat r = renderer.Render(render::BlockPose(scene.blocks[static_cast<size_t>(b)], alpha), c).image;
        cv::Mat result;
        cv::matchTemplate(stored, r, result, cv::TM_CCOEFF_NORMED);
        return result.at<float>(0, 0);
      };
      const float own = score(k), before = score(k - 1), after = score(k + 1);
      EXPECT_GT(own, before) << f->image_id;
      EXPECT_GT(own, after) << f->image_id;
      EXPECT_GT(own, 0.8f) << f->image_id;
      ++checked;
    }
  EXPECT_EQ(checked, 8);
}

int CountLines(const std::string& path) {
  std::ifstream f(path);
  int n = 0;
  std::string line;
  while (std::getline(f, line)) n += !line.empty();
  return n;
}

}  // namespace cib::testing
