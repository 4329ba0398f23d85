// Shared data of the plumb-line tests: a small camera and rendered, measured sessions in memory.
#ifndef CIB_TESTS_CALIBRATE_PLUMB_TEST_DATA_H
#define CIB_TESTS_CALIBRATE_PLUMB_TEST_DATA_H

#include <string>
#include <vector>

#include "adjust/camera_model.h"
#include "calibrate/plumb/plumb_adjust.h"
#include "calibrate/plumb/plumb_measure.h"
#include "calibrate/plumb/plumb_render.h"

namespace cib::calibrate::plumb::testing {

// 640 x 512 px, c = 700 px. Barrel: -6.3 px radial and 0.5 px decentring at the half-diagonal (409 px).
inline adjust::CameraIntrinsics SmallCamera(double k1, double k2, double p1, double p2) {
  adjust::CameraIntrinsics c;
  c.width = 640;
  c.height = 512;
  c.c = 700;
  c.cx = 321.7;
  c.cy = 254.2;
  c.k1 = k1;
  c.k2 = k2;
  c.p1 = p1;
  c.p2 = p2;
  return c;
}
inline adjust::CameraIntrinsics Barrel() { return SmallCamera(-8.8e-8, 1.5e-13, 2.5e-6, -1.8e-6); }
inline adjust::CameraIntrinsics Pincushion() { return SmallCamera(6.0e-8, -8.0e-14, -2.0e-6, 2.4e-6); }

struct Session {
  std::vector<std::vector<PlumbLineTruth>> truth;  // per image
  std::vector<ImageLines> images;
};

// Renders one image per roll and measures it (no files).
inline Session RenderAndMeasure(const adjust::CameraIntrinsics& cam, const PlumbRenderOptions& o,
                                const PlumbMeasureOptions& m = PlumbMeasureOptions()) {
  Session s;
  for (size_t i = 0; i < o.rolls_deg.size(); ++i) {
    const double roll = o.single_direction ? o.rolls_deg[0] : o.rolls_deg[i];
    s.truth.push_back(PlumbLinesForRoll(cam, o, roll));
    const cv::Mat img = RenderPlumbImage(cam, s.truth.back(), o, o.seed * 1000 + i);
    s.images.push_back(MeasurePlumbImage(img, "plumb-0" + std::to_string(i) + ".png", static_cast<int>(i), m));
  }
  return s;
}

}  // namespace cib::calibrate::plumb::testing

#endif
