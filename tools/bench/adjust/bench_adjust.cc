// Speed and precision of one adjustment, for the comparison with pycolmap (docs/benchmarks.md).
//   bench_adjust PROJECT.json TRUTH.json [--repeat N] [--no-free] [--minimizer auto|ceres|schur]
// Prints one JSON object: timings of the circular adjustment (solve only; solve with the rank check and
// all statistics), the same observations as free blocks, and the RMS point error of each after a
// similarity transform to the truth (Umeyama).
#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "adjustment.h"
#include "report_plots.h"  // PlotLogLog

using namespace cib::adjust;
using nlohmann::json;

namespace {

double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double RmsAfterSimilarity(Adjustment& adj, const json& truth) {
  std::unordered_map<std::string, Eigen::Vector3d> t;
  for (const json& p : truth["points"])
    t[p["id"].get<std::string>()] = Eigen::Vector3d(p["X"].get<double>(), p["Y"].get<double>(), p["Z"].get<double>());
  const auto& pts = adj.project().points;
  Eigen::Matrix3Xd src(3, pts.size()), dst(3, pts.size());
  for (size_t k = 0; k < pts.size(); ++k) {
    const double* x = adj.point_params(static_cast<int>(k));
    src.col(k) = Eigen::Vector3d(x[0], x[1], x[2]);
    dst.col(k) = t.at(pts[k].id);
  }
  const Eigen::Matrix4d s = Eigen::umeyama(src, dst, true);
  const Eigen::Matrix3Xd moved = (s.topLeftCorner<3, 3>() * src).colwise() + s.topRightCorner<3, 1>();
  return std::sqrt((moved - dst).squaredNorm() / (3.0 * pts.size()));
}

AdjustOptions::Minimizer g_minimizer = AdjustOptions::Minimizer::kAuto;  // --minimizer

json Run(const Project& project, const json& truth, int repeat) {
  json out;
  double best_solve = 1e30, best_total = 1e30, best_minimizer = 1e30;
  SolveReport rep;
  double rms = 0.0, sigma0 = 0.0;
  for (int k = 0; k < repeat; ++k) {
    {  // Solve only: no rank check, no statistics.
      AdjustOptions o;
      o.statistics = false;
      o.numeric_rank_check = false;
      o.minimizer = g_minimizer;
      const double t0 = Now();
      Adjustment adj(project, o);
      rep = adj.Solve();
      best_solve = std::min(best_solve, Now() - t0);
      best_minimizer = std::min(best_minimizer, rep.seconds);
    }
    {  // Everything: datum/rank check, solve, covariances, redundancy numbers, w, reliability.
      AdjustOptions o;
      o.minimizer = g_minimizer;
      const double t0 = Now();
      Adjustment adj(project, o);
      rep = adj.Solve();
      best_total = std::min(best_total, Now() - t0);
      sigma0 = adj.statistics().sigma0;
      rms = RmsAfterSimilarity(adj, truth);
    }
  }
  out["converged"] = rep.converged;
  out["iterations"] = rep.iterations;
  out["solve_s"] = best_solve;
  out["minimizer_s"] = best_minimizer;  // of solve_s: the iterations alone (no problem building)
  out["solve_with_statistics_s"] = best_total;
  out["sigma0"] = sigma0;
  out["point_rms_after_similarity_m"] = rms;
  return out;
}

// The same observations with a full exterior orientation per image. The datum comes from three
// points given as control points with a 1 cm sigma (weak, so the precision compares after the
// similarity transform) plus the scale distance.
Project AsFreeBlocks(const Project& p) {
  Adjustment init(p, [] {
    AdjustOptions o;
    o.numeric_rank_check = false;
    return o;
  }());
  Project f = p;
  for (size_t b = 0; b < f.blocks.size(); ++b) {
    if (!f.blocks[b].circular) continue;
    f.blocks[b].circular = false;
    for (size_t i = 0; i < f.blocks[b].images.size(); ++i) {
      const Pose<double> pose = init.ImagePose(static_cast<int>(b), static_cast<int>(i));
      double omega, phi, kappa;
      OpkFromRotation(pose.cam_from_object, &omega, &phi, &kappa);
      ImageSpec& im = f.blocks[b].images[i];
      im.omega_deg = RadToDeg(omega);
      im.phi_deg = RadToDeg(phi);
      im.kappa_deg = RadToDeg(kappa);
      im.x0_m = pose.center[0];
      im.y0_m = pose.center[1];
      im.z0_m = pose.center[2];
    }
  }
  int added = 0;
  for (size_t k = 0; k < f.points.size() && added < 3; k += f.points.size() / 3) {
    f.points[k].control = true;
    for (double& s : f.points[k].sigma_m) s = 0.01;
    ++added;
  }
  return f;
}

}  // namespace

// bench_adjust --plot SPEED.txt OUT.png: time against image observations from run_speed.sh's lines
// "IMAGES_PER_BLOCK POINTS {ours} {pycolmap}".
int Plot(const std::string& in_path, const std::string& out_path) {
  std::ifstream in(in_path);
  std::string line;
  PlotSeries ours{"cib (circular, solve)", {}, {}}, ours_stats{"cib (circular, solve + all statistics)", {}, {}},
      colmap{"pycolmap bundle_adjustment (solve only)", {}, {}};
  while (std::getline(in, line)) {
    const size_t a = line.find('{');
    const size_t b = line.find("} {\"pycolmap");
    if (a == std::string::npos || b == std::string::npos) continue;
    const json o = json::parse(line.substr(a, b - a + 1));
    const json c = json::parse(line.substr(b + 2));
    const double n = o["image_points"].get<double>();
    ours.x.push_back(n);
    ours.y.push_back(o["circular"]["solve_s"].get<double>());
    ours_stats.x.push_back(n);
    ours_stats.y.push_back(o["circular"]["solve_with_statistics_s"].get<double>());
    colmap.x.push_back(n);
    colmap.y.push_back(c["ba_s"].get<double>());
  }
  try {
    for (const std::string& f : PlotLogLog({ours, ours_stats, colmap}, "adjustment time against image observations (one thread)",
                                           "image observations", "seconds", out_path))
      std::cout << "wrote " << f << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "bench_adjust --plot: " << e.what() << "\n";
    return 1;
  }
}

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--plot") return Plot(argv[2], argv[3]);
  if (argc < 3) {
    std::cerr << "usage: bench_adjust PROJECT.json TRUTH.json [--repeat N] [--no-free] [--minimizer auto|ceres|schur]\n";
    return 2;
  }
  int repeat = 3;
  bool free_blocks = true;
  for (int i = 3; i < argc; ++i) {
    if (std::string(argv[i]) == "--repeat" && i + 1 < argc) repeat = std::stoi(argv[++i]);
    if (std::string(argv[i]) == "--no-free") free_blocks = false;
    if (std::string(argv[i]) == "--minimizer" && i + 1 < argc) {
      const std::string m = argv[++i];
      if (m == "ceres") g_minimizer = AdjustOptions::Minimizer::kCeres;
      else if (m == "schur") g_minimizer = AdjustOptions::Minimizer::kSchurLm;
      else if (m != "auto") {
        std::cerr << "bench_adjust: --minimizer: must be auto, ceres or schur\n";
        return 2;
      }
    }
  }
  try {
    const Project project = LoadProject(argv[1]);
    std::ifstream in(argv[2]);
    const json truth = json::parse(in);
    json out;
    out["image_points"] = project.observations.size();
    out["images"] = 0;
    for (const BlockSpec& b : project.blocks) out["images"] = out["images"].get<int>() + static_cast<int>(b.images.size());
    out["points"] = project.points.size();
    out["circular"] = Run(project, truth, repeat);
    if (free_blocks) {
      // A ring of free images with a small baseline is nearly singular without the circular model:
      // report what fails rather than stopping the benchmark.
      try {
        out["free"] = Run(AsFreeBlocks(project), truth, repeat);
      } catch (const std::exception& e) {
        out["free"] = {{"error", e.what()}};
      }
    }
    std::cout << out.dump() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "bench_adjust: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
