// Wave surface: eq. 14/15 against the vector Snell law, the forward model against traced image rays,
// the flat limit, IFT derivatives against finite differences, several refraction points, occlusion.
#include "wave_refraction.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <random>

#include "flat_refraction.h"
#include "refraction_jet.h"
#include "snell.h"
#include "test_util.h"

namespace cib::adjust::refraction {
namespace {

using testing::CentralDiff;
using testing::Center;
using testing::Project;
using testing::RayDirection;

// Okamoto's ground frame is Z up; the object frame here is Y up. His eq. 9-10 surface
// Z - H = h(X cos k~ + Y sin k~) becomes normal = Y, direction = (cos k~, 0, sin k~).
WaveSurface OkamotoLikeWave(double kappa_rad) {
  WaveSurface w;
  w.normal = Eigen::Vector3d::UnitY();
  w.direction = Eigen::Vector3d(std::cos(kappa_rad), 0.0, std::sin(kappa_rad));
  w.offset_m = 0.0;
  w.n = 1.333;
  w.count = 2;
  const double g = 9.80665;
  const double L_long = g * 15.0 * 15.0 / (2.0 * M_PI), L_short = g * 4.0 * 4.0 / (2.0 * M_PI);
  w.waves[0] = {2.0 * M_PI / L_long, 0.0751, 1.2135 / 2.0};  // amplitude ~ Hw/2 = 0.665 m
  w.waves[1] = {2.0 * M_PI / L_short, 0.0019, 0.07};         // ~ 0.14 m / 2
  ValidateWave(&w);
  return w;
}

TEST(WaveRefraction, Eq15WithTravelOrientedNormalIsSnellsLaw) {
  // Eq. 14 normal in Okamoto's Z-up frame, eq. 15 written out literally, against RefractDirection and
  // against the sine law and coplanarity.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double N = 1.333, kappa = 0.4;
  for (int k = 0; k < 500; ++k) {
    const double h = 0.3 * U(rng);  // h = -dh/dq of eq. 14
    const double A = std::sqrt(h * h + 1.0);
    const Eigen::Vector3d up(h * std::cos(kappa) / A, h * std::sin(kappa) / A, 1.0 / A);  // eq. 14 (into the air)
    const Eigen::Vector3d d = Eigen::Vector3d(0.6 * U(rng), 0.6 * U(rng), -1.0).normalized();  // travelling down
    const Eigen::Vector3d m = -up;  // oriented along the travel
    const double cos_i = d.dot(m);
    ASSERT_GT(cos_i, 0.0);
    const double bracket = cos_i - std::sqrt(N * N - 1.0 + cos_i * cos_i);
    const Eigen::Vector3d t15 = (d - m * bracket) / N;  // eq. 15
    EXPECT_NEAR(t15.norm(), 1.0, 1e-14);
    Eigen::Vector3d t;
    ASSERT_TRUE(RefractDirection(d, up, 1.0, N, &t));  // the upward normal is flipped inside
    EXPECT_LT((t - t15).norm(), 1e-14);
    EXPECT_NEAR(d.cross(m).norm(), N * t.cross(m).norm(), 1e-14);  // sin i = N sin r
    EXPECT_NEAR(d.cross(m).dot(t), 0.0, 1e-14);                     // coplanar with d and the normal
    // With the normal of eq. 14 as printed (pointing up, against the travel) the formula is wrong:
    const double cos_up = d.dot(up);
    const Eigen::Vector3d t_wrong = (d - up * (cos_up - std::sqrt(N * N - 1.0 + cos_up * cos_up))) / N;
    EXPECT_GT((t_wrong - t).norm(), 0.1);
  }
  // WaveNormal is eq. 14 in the object frame.
  WaveSurface w = OkamotoLikeWave(kappa);
  const Eigen::Vector3d S(12.0, WaveHeight(w, w.direction.dot(Eigen::Vector3d(12.0, 0.0, 5.0))), 5.0);
  const double q = w.direction.dot(S);
  double hq = 0.0;
  for (int j = 0; j < w.count; ++j) {
    const double kj = w.waves[j].k_rad_per_m;
    hq += -kj * (w.waves[j].a_m * std::cos(kj * q) - w.waves[j].b_m * std::sin(kj * q));
  }
  const double A = std::sqrt(hq * hq + 1.0);
  const Eigen::Vector3d eq14_object(hq * w.direction.x() / A, 1.0 / A, hq * w.direction.z() / A);
  EXPECT_LT((WaveNormal(w, S) - eq14_object).norm(), 1e-15);
}

// A camera 500 m above the sea (Okamoto's H + h), looking down, camera constant 1400 px.
Pose<double> HighCamera() { return FreePose(DegToRad(-88.0), DegToRad(3.0), DegToRad(-7.0), 30.0, 500.0, -20.0); }

TEST(WaveRefraction, TracedImageRayProjectsBackToTheSamePixel) {
  const WaveSurface w = OkamotoLikeWave(0.3);
  const Pose<double> pose = HighCamera();
  const double c = 1400.0;
  double worst_px = 0.0;
  int scanned = 0;
  for (double x = -640.0; x <= 640.0; x += 160.0) {
    for (double y = -512.0; y <= 512.0; y += 128.0) {
      for (double path : {0.5, 5.0, 10.0, 20.0}) {
        Eigen::Vector3d P, S_true;
        ASSERT_TRUE(TraceThroughWave(Center(pose), RayDirection(pose, c, x, y), w, path, &P, &S_true));
        WaveRefraction r;
        ASSERT_EQ(RefractWave(Center(pose), P, w, &r), RefractionStatus::kOk);
        scanned += r.scanned;
        EXPECT_EQ(r.roots, 1);
        worst_px = std::max(worst_px, (Project(pose, c, r.point) - Eigen::Vector2d(x, y)).norm());
      }
    }
  }
  EXPECT_LT(worst_px, 1e-9);
  EXPECT_EQ(scanned, 0);  // Okamoto's waves are far from focusing within 20 m: no scan needed
}

TEST(WaveRefraction, NoWavesIsTheFlatModel) {
  WaveSurface w;
  w.normal = testing::Tilted(Eigen::Vector3d::UnitY(), 0.02, 0.01);
  w.direction = w.normal.unitOrthogonal();
  w.offset_m = -0.3;
  w.count = 0;
  ValidateWave(&w);
  const Eigen::Vector3d C(0.1, 2.0, 0.3), P(1.2, -1.1, -0.7);
  WaveRefraction r;
  FlatRefraction f;
  ASSERT_EQ(RefractWave(C, P, w, &r), RefractionStatus::kOk);
  ASSERT_EQ(RefractFlat(C, P, PlaneSurface{w.normal, w.offset_m, w.n}, &f), RefractionStatus::kOk);
  EXPECT_LT((r.point - f.point).norm(), 1e-12);
  EXPECT_LT((r.d_center - f.d_center).norm(), 1e-9);
  EXPECT_LT((r.d_point - f.d_point).norm(), 1e-9);
  EXPECT_LT((r.d_offset - f.d_offset).norm(), 1e-9);
  EXPECT_LT((r.d_index - f.d_index).norm(), 1e-9);
}

void ExpectWaveDerivativesMatch(const Eigen::Vector3d& C, const Eigen::Vector3d& P, const WaveSurface& w,
                                double tol, double h = 1e-5) {
  WaveRefraction r;
  ASSERT_EQ(RefractWave(C, P, w, &r), RefractionStatus::kOk);
  auto solve = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& p, const WaveSurface& ws) {
    WaveRefraction q;
    WaveSolveOptions o;
    o.with_derivatives = false;
    EXPECT_EQ(RefractWave(c, p, ws, &q, o), RefractionStatus::kOk);
    return q.point;
  };
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(j);
    EXPECT_LT((CentralDiff([&](double d) { return solve(C + d * e, P, w); }, h) - r.d_center.col(j)).norm(), tol);
    EXPECT_LT((CentralDiff([&](double d) { return solve(C, P + d * e, w); }, h) - r.d_point.col(j)).norm(), tol);
  }
  auto vary = [&](auto edit) {
    return CentralDiff([&](double d) {
      WaveSurface ws = w;
      edit(&ws, d);
      return solve(C, P, ws);
    }, h);
  };
  EXPECT_LT((vary([](WaveSurface* ws, double d) { ws->offset_m += d; }) - r.d_offset).norm(), tol);
  EXPECT_LT((vary([](WaveSurface* ws, double d) { ws->n += d; }) - r.d_index).norm(), tol * (1.0 + (P - C).norm()));
  for (int j = 0; j < w.count; ++j) {
    const Eigen::Vector3d fd_a = vary([j](WaveSurface* ws, double d) { ws->waves[j].a_m += d; });
    const Eigen::Vector3d fd_b = vary([j](WaveSurface* ws, double d) { ws->waves[j].b_m += d; });
    EXPECT_LT((fd_a - r.d_a.col(j)).norm(), tol) << j << ": " << fd_a.transpose() << " vs " << r.d_a.col(j).transpose();
    EXPECT_LT((fd_b - r.d_b.col(j)).norm(), tol) << j << ": " << fd_b.transpose() << " vs " << r.d_b.col(j).transpose();
  }
}

TEST(WaveRefraction, DerivativesMatchFiniteDifferences) {
  // Okamoto's geometry and a close-range tank with a short, steep wave (still a unique root).
  const WaveSurface w = OkamotoLikeWave(0.3);
  ExpectWaveDerivativesMatch(Center(HighCamera()), Eigen::Vector3d(60.0, -10.0, 40.0), w, 1e-6);
  ExpectWaveDerivativesMatch(Center(HighCamera()), Eigen::Vector3d(-80.0, -18.0, 10.0), w, 1e-6);
  WaveSurface tank;
  tank.direction = Eigen::Vector3d(0.8, 0.0, 0.6);
  tank.offset_m = -0.5;
  tank.count = 2;
  tank.waves[0] = {2.0 * M_PI / 0.8, 0.004, 0.01};
  tank.waves[1] = {2.0 * M_PI / 0.3, -0.002, 0.001};
  ValidateWave(&tank);
  // The 0.3 m wave makes S strongly nonlinear in a_j, b_j: a shorter difference step.
  ExpectWaveDerivativesMatch({0.2, 1.5, -0.1}, {0.9, -0.9, 0.4}, tank, 1e-7, 1e-6);
  ExpectWaveDerivativesMatch({0.2, 1.5, -0.1}, {-0.4, -0.6, -0.7}, tank, 1e-7, 1e-6);
}

// A short, high wave over deep water: the surface focuses light within the depth (caustics), so some
// underwater points are seen along several rays.
WaveSurface FocusingWave() {
  WaveSurface w;
  w.direction = Eigen::Vector3d::UnitX();
  w.offset_m = 0.0;
  w.count = 1;
  w.waves[0] = {2.0 * M_PI / 2.0, 0.0, 0.08};  // wavelength 2 m, amplitude 8 cm: focal length ~ 2 m
  ValidateWave(&w);
  return w;
}

TEST(WaveRefraction, SeveralRefractionPointsAreDetected) {
  const WaveSurface w = FocusingWave();
  const Eigen::Vector3d C(0.3, 20.0, 0.0);
  int multiple = 0, unique = 0;
  for (double dx = -0.2; dx <= 0.2; dx += 0.01) {
    Eigen::Vector3d P, S_true;
    ASSERT_TRUE(TraceThroughWave(C, Eigen::Vector3d(dx, -1.0, 0.02), w, 10.0, &P, &S_true));
    WaveRefraction r;
    const RefractionStatus st = RefractWave(C, P, w, &r);
    if (st == RefractionStatus::kMultipleRefractionPoints) {
      ++multiple;
      EXPECT_GT(r.roots, 1);
      // The other policy takes the least optical path, which is a true ray through P.
      WaveSolveOptions o;
      o.policy = MultipleRootPolicy::kLeastOpticalPath;
      ASSERT_EQ(RefractWave(C, P, w, &r, o), RefractionStatus::kOk);
      Eigen::Vector3d t;
      ASSERT_TRUE(RefractDirection(r.point - C, WaveNormal(w, r.point), 1.0, w.n, &t));
      const Eigen::Vector3d to_p = P - r.point;
      EXPECT_LT((to_p - t * t.dot(to_p)).norm(), 1e-9);
      EXPECT_LE(r.optical_path_m, (S_true - C).norm() + w.n * (P - S_true).norm() + 1e-12);
    } else {
      ASSERT_EQ(st, RefractionStatus::kOk);
      ++unique;
      EXPECT_LT((r.point - S_true).norm(), 1e-9);
    }
    // The cheap uniqueness test never hides a second root: scanning always gives the same answer.
    WaveSolveOptions scan;
    scan.always_scan = true;
    WaveRefraction rs;
    EXPECT_EQ(RefractWave(C, P, w, &rs, scan), st);
  }
  EXPECT_GT(multiple, 0);
  EXPECT_GT(unique, 0);
}

TEST(WaveRefraction, WrongSidesAndOcclusionAreReported) {
  WaveSurface w = FocusingWave();
  WaveRefraction r;
  EXPECT_EQ(RefractWave({0.0, 0.05, 0.0}, {1.0, -1.0, 0.0}, w, &r), RefractionStatus::kCameraNotInAir);  // in a crest
  EXPECT_EQ(RefractWave({0.0, 5.0, 0.0}, {1.0, -0.05, 0.0}, w, &r), RefractionStatus::kPointNotInWater);
  // A nearly horizontal ray across steep crests: the crests hide the point.
  WaveSurface steep;
  steep.count = 1;
  steep.waves[0] = {2.0 * M_PI / 10.0, 0.0, 0.5};
  ValidateWave(&steep);
  const RefractionStatus st = RefractWave({-50.0, 0.6, 0.0}, {5.0, -0.6, 0.0}, steep, &r);  // behind a crest
  EXPECT_EQ(st, RefractionStatus::kRayOccluded) << RefractionStatusName(st);
}

// The engine's residual for a wave surface: free pose, point in water, a_j, b_j estimated.
struct WaveResidual {
  double x_obs, y_obs, c;
  WaveSurface geometry;
  template <typename T>
  bool operator()(const T* pose6, const T* point, const T* ab, T* residual) const {
    const Pose<T> pose = FreePose(pose6[0], pose6[1], pose6[2], pose6[3], pose6[4], pose6[5]);
    const T a[2] = {ab[0], ab[1]}, b[2] = {ab[2], ab[3]};
    T x, y;
    RefractionStatus st;
    if (!ProjectThroughWave(pose, point, T(geometry.offset_m), T(geometry.n), a, b, geometry, T(c), &x, &y, &st))
      return false;
    residual[0] = x - x_obs;
    residual[1] = y - y_obs;
    return true;
  }
};

TEST(WaveRefraction, JetWrapperGivesTheJacobianOfTheProjection) {
  const WaveSurface w = OkamotoLikeWave(0.3);
  WaveResidual f{1.0, 2.0, 1400.0, w};
  double pose6[6] = {DegToRad(-88.0), DegToRad(3.0), DegToRad(-7.0), 30.0, 500.0, -20.0};
  double point[3] = {60.0, -10.0, 40.0};
  double ab[4] = {w.waves[0].a_m, w.waves[1].a_m, w.waves[0].b_m, w.waves[1].b_m};
  const double* params[3] = {pose6, point, ab};
  ceres::AutoDiffCostFunction<WaveResidual, 2, 6, 3, 4> autodiff(new WaveResidual(f));
  ceres::NumericDiffCostFunction<WaveResidual, ceres::RIDDERS, 2, 6, 3, 4> numeric(new WaveResidual(f));
  double r_ad[2], r_nd[2], j_ad[3][24], j_nd[3][24];
  double* jac_ad[3] = {j_ad[0], j_ad[1], j_ad[2]};
  double* jac_nd[3] = {j_nd[0], j_nd[1], j_nd[2]};
  ASSERT_TRUE(autodiff.Evaluate(params, r_ad, jac_ad));
  ASSERT_TRUE(numeric.Evaluate(params, r_nd, jac_nd));
  const int sizes[3] = {6, 3, 4};
  for (int b = 0; b < 3; ++b)
    for (int k = 0; k < 2 * sizes[b]; ++k)
      EXPECT_NEAR(j_ad[b][k], j_nd[b][k], 1e-5 * (1.0 + std::abs(j_nd[b][k]))) << "block " << b << " entry " << k;
}

}  // namespace
}  // namespace cib::adjust::refraction

namespace cib::adjust::refraction {
namespace {

TEST(WaveRefraction, RandomSuperposedWavesAgreeWithTheFullScan) {
  // Random superposed waves from gentle to focusing, random rays: the fast path (Newton plus the
  // uniqueness test) must give the status and point the exhaustive scan gives, and every accepted
  // point must be a true ray (vector Snell at S leads through P).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int rejected = 0, scanned = 0;
  for (int k = 0; k < 300; ++k) {
    WaveSurface w;
    w.direction = Eigen::Vector3d(std::cos(6.0 * U(rng)), 0.0, std::sin(6.0 * U(rng)));
    w.direction = (w.direction - w.direction.dot(w.normal) * w.normal).normalized();
    w.count = 2;
    const double L1 = 2.0 + 30.0 * U(rng), L2 = 0.5 + 4.0 * U(rng);
    w.waves[0] = {2.0 * M_PI / L1, 0.02 * L1 * (U(rng) - 0.5), 0.02 * L1 * (U(rng) - 0.5)};
    w.waves[1] = {2.0 * M_PI / L2, 0.02 * L2 * (U(rng) - 0.5), 0.02 * L2 * (U(rng) - 0.5)};
    ValidateWave(&w);
    const Eigen::Vector3d C(10.0 * (U(rng) - 0.5), 5.0 + 30.0 * U(rng), 10.0 * (U(rng) - 0.5));
    const Eigen::Vector3d dir(U(rng) - 0.5, -1.0, U(rng) - 0.5);
    Eigen::Vector3d P, S_true;
    ASSERT_TRUE(TraceThroughWave(C, dir, w, 0.5 + 15.0 * U(rng), &P, &S_true));
    WaveRefraction fast, full;
    WaveSolveOptions scan;
    scan.always_scan = true;
    const RefractionStatus st = RefractWave(C, P, w, &fast);
    ASSERT_EQ(st, RefractWave(C, P, w, &full, scan)) << "case " << k;
    scanned += fast.scanned;
    if (st == RefractionStatus::kOk) {
      EXPECT_LT((fast.point - full.point).norm(), 1e-9) << "case " << k;
      EXPECT_LT((fast.point - S_true).norm(), 1e-8) << "case " << k;  // the only ray is the traced one
    } else {
      EXPECT_EQ(st, RefractionStatus::kMultipleRefractionPoints) << RefractionStatusName(st);
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_GT(scanned, rejected);
}

}  // namespace
}  // namespace cib::adjust::refraction
