// Speed of the ray models on one core: time per observation of the forward refraction point with its
// IFT derivatives (flat, wave, flat port), and of a whole residual evaluation with AutoDiff Jets
// against the same residual without refraction. Results go to docs/benchmarks.md.
//
//   taskset -c 0 build/<dir>/tools/bench/refraction/bench_refraction [--quick]
//
// Each figure is the best of 7 repetitions over a fixed set of observations (minimum: the least
// disturbed by the other jobs on a shared machine).
#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>
#include <vector>

#include "flat_port.h"
#include "flat_refraction.h"
#include "refraction_jet.h"
#include "snell.h"
#include "wave_refraction.h"

using namespace cib::adjust;
using namespace cib::adjust::refraction;

namespace {

volatile double g_sink = 0.0;  // keeps the optimiser from dropping the work

// Best time per call (ns) of fn(i) over i in [0, count), 7 repetitions.
double BestNsPerCall(int count, const std::function<double(int)>& fn) {
  double best = 1e300;
  for (int rep = 0; rep < 7; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    double acc = 0.0;
    for (int i = 0; i < count; ++i) acc += fn(i);
    const auto t1 = std::chrono::steady_clock::now();
    g_sink = g_sink + acc;
    best = std::min(best, std::chrono::duration<double, std::nano>(t1 - t0).count() / count);
  }
  return best;
}

WaveSurface OkamotoWave() {
  WaveSurface w;
  w.direction = Eigen::Vector3d(std::cos(0.3), 0.0, std::sin(0.3));
  w.count = 2;
  const double g = 9.80665;
  w.waves[0] = {2.0 * M_PI / (g * 225.0 / (2.0 * M_PI)), 0.0751, 0.6};
  w.waves[1] = {2.0 * M_PI / (g * 16.0 / (2.0 * M_PI)), 0.0019, 0.07};
  ValidateWave(&w);
  return w;
}

// Free-pose residuals: plain collinearity, and through each surface, for AutoDiff.
struct PlainResidual {
  double c;
  template <typename T>
  bool operator()(const T* pose6, const T* point, T* r) const {
    const Pose<T> pose = FreePose(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5]);
    T pc[3];
    PointInCamera(pose, point, pc);
    return ProjectCollinear(T(c), pc, &r[0], &r[1]);
  }
};
struct FlatResidual {
  double c;
  Eigen::Vector3d normal;
  template <typename T>
  bool operator()(const T* pose6, const T* point, T* r) const {
    const Pose<T> pose = FreePose(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5]);
    RefractionStatus st;
    return ProjectThroughPlane(pose, point, T(0.0), T(1.333), normal, T(c), &r[0], &r[1], &st);
  }
};
struct WaveResidual {
  double c;
  WaveSurface geometry;
  template <typename T>
  bool operator()(const T* pose6, const T* point, const T* ab, T* r) const {
    const Pose<T> pose = FreePose(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5]);
    const T a[2] = {ab[0], ab[1]}, b[2] = {ab[2], ab[3]};
    RefractionStatus st;
    return ProjectThroughWave(pose, point, T(0.0), T(1.333), a, b, geometry, T(c), &r[0], &r[1], &st);
  }
};

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int count = quick ? 2000 : 20000;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(-1.0, 1.0);

  // Observations: an aerial stereopair frame at 500 m (Okamoto) and a close-range tank (2 m above).
  const Pose<double> aerial = FreePose(DegToRad(-88.0), DegToRad(3.0), DegToRad(-7.0), 30.0, 500.0, -20.0);
  const Pose<double> tank = FreePose(DegToRad(-80.0), DegToRad(2.0), DegToRad(10.0), 0.3, 2.0, -0.2);
  const PlaneSurface plane{Eigen::Vector3d::UnitY(), 0.0, 1.333};
  const WaveSurface wave = OkamotoWave();
  const FlatPort port{};
  struct Obs {
    Eigen::Vector3d C, P_flat, P_wave, X_port;
  };
  std::vector<Obs> obs(count);
  for (int i = 0; i < count; ++i) {
    const Pose<double>& pose = (i % 2) ? aerial : tank;
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = pose.cam_from_object.m[r][c];
    const Eigen::Vector3d C(pose.center[0], pose.center[1], pose.center[2]);
    const Eigen::Vector3d dir = R.transpose() * Eigen::Vector3d(600.0 * U(rng), 500.0 * U(rng), -1400.0);
    const double depth = (i % 2) ? 5.0 + 7.5 * (U(rng) + 1.0) : 0.2 + 0.5 * (U(rng) + 1.0);
    obs[i].C = C;
    TraceThroughPlane(C, dir, plane, depth, &obs[i].P_flat);
    TraceThroughWave(C, dir, wave, depth, &obs[i].P_wave);
    TraceThroughFlatPort(Eigen::Vector3d(600.0 * U(rng), 500.0 * U(rng), -1400.0), port, 0.5 + 4.0 * (U(rng) + 1.0),
                         &obs[i].X_port);
  }

  const double t_flat = BestNsPerCall(count, [&](int i) {
    FlatRefraction r;
    RefractFlat(obs[i].C, obs[i].P_flat, plane, &r, true);
    return r.point[0] + r.d_center(0, 0);
  });
  const double t_flat_nod = BestNsPerCall(count, [&](int i) {
    FlatRefraction r;
    RefractFlat(obs[i].C, obs[i].P_flat, plane, &r, false);
    return r.point[0];
  });
  int scanned = 0, rejected = 0;
  const double t_wave = BestNsPerCall(count, [&](int i) {
    WaveRefraction r;
    if (RefractWave(obs[i].C, obs[i].P_wave, wave, &r) != RefractionStatus::kOk) ++rejected;
    scanned += r.scanned;
    return r.point[0] + r.d_a(0, 0);
  });
  const double t_port = BestNsPerCall(count, [&](int i) {
    FlatPortRefraction r;
    RefractFlatPort(obs[i].X_port, port, &r, true);
    return r.inner_point[0] + r.d_point(0, 0);
  });

  // Whole residual with Jacobians through AutoDiff (what the engine evaluates per observation).
  std::vector<std::array<double, 6>> poses(count);
  for (int i = 0; i < count; ++i) {
    const bool a = i % 2;
    poses[i] = a ? std::array<double, 6>{DegToRad(-88.0), DegToRad(3.0), DegToRad(-7.0), 30.0, 500.0, -20.0}
                 : std::array<double, 6>{DegToRad(-80.0), DegToRad(2.0), DegToRad(10.0), 0.3, 2.0, -0.2};
  }
  ceres::AutoDiffCostFunction<PlainResidual, 2, 6, 3> plain(new PlainResidual{1400.0});
  ceres::AutoDiffCostFunction<FlatResidual, 2, 6, 3> flat(new FlatResidual{1400.0, plane.normal});
  ceres::AutoDiffCostFunction<WaveResidual, 2, 6, 3, 4> wavef(new WaveResidual{1400.0, wave});
  double ab[4] = {wave.waves[0].a_m, wave.waves[1].a_m, wave.waves[0].b_m, wave.waves[1].b_m};
  auto eval = [&](const ceres::CostFunction& f, int i, const Eigen::Vector3d& P, bool with_ab) {
    double res[2], j0[12], j1[6], j2[8];
    double* jac[3] = {j0, j1, j2};
    const double* params[3] = {poses[i].data(), P.data(), ab};
    (void)with_ab;
    f.Evaluate(params, res, jac);
    return res[0] + j0[0];
  };
  const double t_res_plain = BestNsPerCall(count, [&](int i) { return eval(plain, i, obs[i].P_flat, false); });
  const double t_res_flat = BestNsPerCall(count, [&](int i) { return eval(flat, i, obs[i].P_flat, false); });
  const double t_res_wave = BestNsPerCall(count, [&](int i) { return eval(wavef, i, obs[i].P_wave, true); });

  std::printf("observations: %d (half aerial at 500 m over 5-20 m of water, half close-range tank)\n", count);
  std::printf("%-58s %10s\n", "model", "ns/obs");
  std::printf("%-58s %10.0f\n", "flat surface: refraction point + IFT derivatives", t_flat);
  std::printf("%-58s %10.0f\n", "flat surface: refraction point only", t_flat_nod);
  std::printf("%-58s %10.0f\n", "wave (Okamoto superposed): point + IFT derivatives", t_wave);
  std::printf("%-58s %10.0f\n", "flat port (air-glass-water): point + IFT derivatives", t_port);
  std::printf("%-58s %10.0f\n", "residual+Jacobian (AutoDiff), collinearity, no refraction", t_res_plain);
  std::printf("%-58s %10.0f  (x%.1f)\n", "residual+Jacobian (AutoDiff), through the flat surface", t_res_flat,
              t_res_flat / t_res_plain);
  std::printf("%-58s %10.0f  (x%.1f)\n", "residual+Jacobian (AutoDiff), through the wave, a_j b_j", t_res_wave,
              t_res_wave / t_res_plain);
  std::printf("wave observations scanned for further roots: %d of %d, rejected: %d\n", scanned / 7, count,
              rejected / 7);
  return 0;
}
