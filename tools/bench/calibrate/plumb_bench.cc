// Benchmark of the plumb-line calibration (issue 8; docs/benchmarks.md, "Camera calibration
// (issue 8)", "Plumb lines"). Renders 1280 x 1024 sessions (three images with 90 deg rolls, 12 lines
// each, as in the thesis) with known distortion, measures and adjusts them from zero distortion, and
// prints markdown tables:
//  * per case and parameter: truth, mean estimate, mean formal sigma, spread over the seeds, the
//    largest |error| / sigma (acceptance: < 3), sigma0;
//  * the centroids against the truth: RMS error across the line against the predicted sigma;
//  * the messages for bad data; the time per session.
// Usage: plumb_bench [SEEDS]   (default 8)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "calibrate/plumb/plumb_adjust.h"
#include "calibrate/plumb/plumb_command.h"
#include "calibrate/plumb/plumb_measure.h"
#include "calibrate/plumb/plumb_render.h"

using namespace cib::calibrate::plumb;
using cib::adjust::CameraIntrinsics;

namespace {

struct Case {
  std::string name;
  CameraIntrinsics camera;
  PlumbRenderOptions render;
  std::vector<std::string> estimate = {"k1", "k2", "p1", "p2"};
};

double Param(const CameraIntrinsics& c, const std::string& n) {
  if (n == "k1") return c.k1;
  if (n == "k2") return c.k2;
  if (n == "k3") return c.k3;
  if (n == "p1") return c.p1;
  return c.p2;
}

struct Session {
  std::vector<MeasuredLine> lines;
  double centroid_rms = 0, centroid_sigma = 0;  // px
  double render_s = 0, measure_s = 0;
};

double Seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

Session Make(const CameraIntrinsics& cam, const PlumbRenderOptions& o, const PlumbMeasureOptions& m = {}) {
  Session s;
  double dist[7];
  cib::adjust::DistortionArray(cam, dist);
  double e2 = 0, s2 = 0;
  int n = 0;
  for (size_t i = 0; i < o.rolls_deg.size(); ++i) {
    const auto truth = PlumbLinesForRoll(cam, o, o.single_direction ? o.rolls_deg[0] : o.rolls_deg[i]);
    auto t0 = std::chrono::steady_clock::now();
    const cv::Mat img = RenderPlumbImage(cam, truth, o, o.seed * 1000 + i);
    s.render_s += Seconds(t0);
    t0 = std::chrono::steady_clock::now();
    const ImageLines im = MeasurePlumbImage(img, "plumb-0" + std::to_string(i) + ".png", static_cast<int>(i), m);
    s.measure_s += Seconds(t0);
    for (const auto& l : im.lines) {
      s.lines.push_back(l);
      for (const auto& p : l.points) {
        double xc, yc;
        cib::adjust::CorrectObservation(dist, p.u_px - cam.cx, cam.cy - p.v_px, &xc, &yc);
        double best = 1e9;
        for (const auto& t : truth) {
          const double d = xc * std::cos(t.alpha_rad) + yc * std::sin(t.alpha_rad) - t.d_px - t.sag_px;
          if (std::abs(d) < std::abs(best)) best = d;
        }
        if (std::abs(best) > 5) continue;  // not near a straight true line (bent line cases)
        e2 += best * best;
        s2 += p.sigma_px * p.sigma_px;
        ++n;
      }
    }
  }
  s.centroid_rms = std::sqrt(e2 / std::max(1, n));
  s.centroid_sigma = std::sqrt(s2 / std::max(1, n));
  return s;
}

CameraIntrinsics Zero(CameraIntrinsics c) {
  c.k1 = c.k2 = c.k3 = c.p1 = c.p2 = 0;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 8;
  std::vector<Case> cases;
  {
    Case c{"barrel + decentring (default camera)", DefaultPlumbCamera(), PlumbRenderOptions()};
    cases.push_back(c);
    Case p{"pincushion + decentring, bright lines", DefaultPlumbCamera(), PlumbRenderOptions()};
    p.camera.k1 = 1.5e-8;
    p.camera.k2 = -2.5e-15;
    p.camera.p1 = -1.2e-6;
    p.camera.p2 = 0.9e-6;
    p.render.dark_lines = false;
    cases.push_back(p);
    Case d{"strong decentring, noise 4 grey, blur 1.2 px", DefaultPlumbCamera(), PlumbRenderOptions()};
    d.camera.k1 = -1.0e-8;
    d.camera.k2 = 1.0e-15;
    d.camera.p1 = 2.5e-6;
    d.camera.p2 = -2.0e-6;
    d.render.noise_grey = 4.0;
    d.render.blur_px = 1.2;
    cases.push_back(d);
    Case a{"barrel + decentring with affinity a = 1.003 and skew b = -0.002 (held at the truth)",
           DefaultPlumbCamera(), PlumbRenderOptions()};
    a.camera.a = 1.003;
    a.camera.b = -0.002;
    cases.push_back(a);
  }
  std::printf("Seeds per case: %d. Each session: %zu images x %d lines, 1280 x 1024 px; start from zero distortion;\n"
              "c, cx, cy, a, b held at the truth.\n\n",
              seeds, cases[0].render.rolls_deg.size(), cases[0].render.lines_per_image);
  double render_s = 0, measure_s = 0, adjust_s = 0;
  int sessions = 0;
  for (const auto& c : cases) {
    std::map<std::string, std::vector<double>> est, sig;
    std::vector<double> s0, crms, csig;
    for (int seed = 1; seed <= seeds; ++seed) {
      PlumbRenderOptions o = c.render;
      o.seed = seed;
      const Session s = Make(c.camera, o);
      PlumbAdjustOptions opt;
      opt.estimate = c.estimate;
      const auto t0 = std::chrono::steady_clock::now();
      const PlumbSolution sol = AdjustPlumbLines(Zero(c.camera), s.lines, opt);
      adjust_s += Seconds(t0);
      render_s += s.render_s;
      measure_s += s.measure_s;
      ++sessions;
      for (const auto& n : sol.estimated) {
        est[n].push_back(Param(sol.camera, n));
        sig[n].push_back(sol.sigma.at(n));
      }
      s0.push_back(sol.sigma0);
      crms.push_back(s.centroid_rms);
      csig.push_back(s.centroid_sigma);
    }
    auto mean = [](const std::vector<double>& v) {
      double m = 0;
      for (double x : v) m += x;
      return m / v.size();
    };
    std::printf("#### %s\n\n", c.name.c_str());
    std::printf("| parameter | truth | mean estimate | mean sigma | spread (std over seeds) | max abs(error)/sigma |\n");
    std::printf("|---|---|---|---|---|---|\n");
    for (const auto& n : c.estimate) {
      const double t = Param(c.camera, n);
      double sd = 0, worst = 0;
      const double m = mean(est[n]);
      for (size_t i = 0; i < est[n].size(); ++i) {
        sd += (est[n][i] - m) * (est[n][i] - m);
        worst = std::max(worst, std::abs(est[n][i] - t) / sig[n][i]);
      }
      sd = std::sqrt(sd / std::max<size_t>(1, est[n].size() - 1));
      std::printf("| %s | %.4e | %.4e | %.2e | %.2e | %.2f |\n", n.c_str(), t, m, mean(sig[n]), sd, worst);
    }
    double s0min = 1e9, s0max = 0;
    for (double x : s0) {
      s0min = std::min(s0min, x);
      s0max = std::max(s0max, x);
    }
    std::printf("\nsigma0 mean %.3f (min %.3f, max %.3f); centroids: RMS error across the line %.4f px, predicted "
                "sigma (RMS) %.4f px, ratio %.2f\n\n",
                mean(s0), s0min, s0max, mean(crms), mean(csig), mean(crms) / mean(csig));
  }
  std::printf("Time per session (3 images, mean over %d): render %.2f s, measure %.2f s, adjust %.2f s\n\n", sessions,
              render_s / sessions, measure_s / sessions, adjust_s / sessions);

  // k3 added: the correlation warning.
  {
    PlumbRenderOptions o;
    const Session s = Make(DefaultPlumbCamera(), o);
    PlumbAdjustOptions opt;
    opt.estimate = {"k1", "k2", "k3", "p1", "p2"};
    const PlumbSolution sol = AdjustPlumbLines(Zero(DefaultPlumbCamera()), s.lines, opt);
    std::printf("With k3 estimated (default camera, seed 1): sigma(k2) %.2e (%.2e without k3); warnings:\n",
                sol.sigma.at("k2"), AdjustPlumbLines(Zero(DefaultPlumbCamera()), s.lines, {}).sigma.at("k2"));
    for (const auto& w : sol.warnings) std::printf("  %s\n", w.c_str());
    std::printf("\n");
  }
  // Bad data.
  std::printf("Bad data (default camera, seed 1):\n\n");
  struct Bad {
    std::string what;
    PlumbRenderOptions o;
    PlumbMeasureOptions m;
  };
  std::vector<Bad> bad(4);
  bad[0].what = "3 lines in one image";
  bad[0].o.lines_per_image = 3;
  bad[0].o.rolls_deg = {0};
  bad[1].what = "no roll (3 images, all lines vertical)";
  bad[1].o.single_direction = true;
  bad[2].what = "lines in the centre only";
  bad[2].o.extent = 0.35;
  bad[2].o.length = 0.4;
  bad[2].m.min_length = 0.15;
  bad[3].what = "one bent line (2 px bow) in the first of three images";
  bad[3].o.bent_line = 4;
  bad[3].o.bent_sag_px = 2.0;
  for (auto& b : bad) {
    Session s = Make(DefaultPlumbCamera(), b.o, b.m);
    if (b.o.bent_line >= 0) {  // the other images straight again
      PlumbRenderOptions straight = b.o;
      straight.bent_line = -1;
      const Session t = Make(DefaultPlumbCamera(), straight, b.m);
      std::vector<MeasuredLine> lines;
      for (const auto& l : s.lines)
        if (l.image_index == 0) lines.push_back(l);
      for (const auto& l : t.lines)
        if (l.image_index > 0) lines.push_back(l);
      s.lines = lines;
    }
    std::printf("* %s: ", b.what.c_str());
    try {
      const PlumbSolution sol = AdjustPlumbLines(Zero(DefaultPlumbCamera()), s.lines, {});
      std::printf("solved; k1 error %.2f sigma, p1 error %.2f sigma\n", (sol.camera.k1 - DefaultPlumbCamera().k1) /
                  sol.sigma.at("k1"), (sol.camera.p1 - DefaultPlumbCamera().p1) / sol.sigma.at("p1"));
      for (const auto& w : sol.warnings)
        if (w.find("straight") != std::string::npos) std::printf("  `%s`\n", w.c_str());
    } catch (const PlumbDataError& e) {
      std::printf("\n  `%s`\n", e.what());
    }
  }
  return 0;
}
