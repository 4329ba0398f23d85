// Measurement speed on one core: frames of the default scene rendered at 1280x1024 and, with the
// same field of view, at 12 MP (4000x3000); each frame measured as `cib measure` does (exposure
// checks, coded-target detection, circle fits). Prints the median and the maximum per frame.
//
//   cib_measure_speed [frames]
#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "measure/session_measurer.h"
#include "render/default_scene.h"
#include "render/session_writer.h"

namespace {

void Run(const cib::render::Scene& scene, int frames, const char* label) {
  cib::render::Scene s = scene;
  s.blocks.resize(1);
  s.blocks[0].stops = frames;
  std::vector<std::pair<std::string, cv::Mat>> imgs;
  nlohmann::json meta;
  cib::render::RenderSession(
      s, {}, [&](const cib::render::SessionFrame& f) { imgs.emplace_back(f.image_id, f.frame.image); }, &meta);
  // The per-frame work only: the stop check at the end of a block is excluded by leaving one frame out.
  cib::measure::SessionMeasurer m(cib::measure::SessionMetaFromJson(meta));
  std::vector<double> ms;
  int found = 0;
  for (size_t i = 0; i + 1 < imgs.size(); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto q = m.AddFrame(imgs[i].first, imgs[i].second);
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    found += q.targets_found;
  }
  std::sort(ms.begin(), ms.end());
  std::printf("%-10s %4dx%-4d frames %zu  targets %d  median %.1f ms  max %.1f ms\n", label, s.camera.width,
              s.camera.height, ms.size(), found, ms[ms.size() / 2], ms.back());
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 9;
  cv::setNumThreads(1);  // one core
  const cib::render::Scene base = cib::render::DefaultScene();
  Run(base, frames, "1.3MP");
  cib::render::Scene big = base;
  const double f = 4000.0 / 1280.0;
  big.camera.width = 4000, big.camera.height = 3000;
  big.camera.c *= f, big.camera.cx = (base.camera.cx + 0.5) * f - 0.5, big.camera.cy = (base.camera.cy + 0.5) * f - 0.5;
  big.camera.k1 /= f * f, big.camera.k2 /= f * f * f * f, big.camera.p1 /= f, big.camera.p2 /= f;
  Run(big, frames, "12MP");
  return 0;
}
