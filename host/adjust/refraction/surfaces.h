// Parameters of the water surfaces of the spec's `interface` object (../shared/spec/project-format.md,
// "Refraction (two media)") and of a flat-port housing. Plain values; Validate*() throws
// std::invalid_argument naming the field, so the project reader turns it into the one-line message.
//
// Frames: everything here is in the object frame except FlatPort, which is fixed in the camera frame.
#ifndef CIB_ADJUST_REFRACTION_SURFACES_H
#define CIB_ADJUST_REFRACTION_SURFACES_H

#include <Eigen/Core>

namespace cib::adjust::refraction {

// A flat water surface normal.X = H (spec type "plane"; Shmutter & Bonfiglioli, seed 002).
struct PlaneSurface {
  Eigen::Vector3d normal{0.0, 1.0, 0.0};  // unit normal, pointing into the air (object frame)
  double offset_m = 0.0;                  // H: signed distance of the surface from the origin (m)
  double n = 1.333;                       // refractive index of the water relative to the air
};

// Most harmonic components a wave surface may have (fixed so the solvers never allocate).
constexpr int kMaxWaves = 8;

// One harmonic of a wave surface: a sin(k q) + b cos(k q) (Okamoto eq. 5: a = -A cos(k Xw),
// b = A sin(k Xw), amplitude A = sqrt(a^2 + b^2) = wave height / 2).
struct WaveComponent {
  double k_rad_per_m = 0.0;  // wavenumber 2 pi / wavelength (rad/m), known (Okamoto: must be given)
  double a_m = 0.0;          // sine coefficient (m)
  double b_m = 0.0;          // cosine coefficient (m)
};

// A wave surface (spec type "wave"; Okamoto eq. 9-10 generalised to any reference plane):
//   normal.X - H = sum_j a_j sin(k_j q) + b_j cos(k_j q),   q = direction.X.
// The waves propagate along `direction`, a unit vector in the reference plane (Okamoto's kappa~).
struct WaveSurface {
  Eigen::Vector3d normal{0.0, 1.0, 0.0};     // unit normal of the reference plane, into the air
  Eigen::Vector3d direction{1.0, 0.0, 0.0};  // unit direction of propagation, perpendicular to normal
  double offset_m = 0.0;                     // H: offset of the reference plane (m)
  double n = 1.333;                          // refractive index of the water
  int count = 0;                             // number of components used (0..kMaxWaves)
  WaveComponent waves[kMaxWaves];
};

// Flat-port housing (beyond the seeds): the camera looks through a plane-parallel glass window,
// fixed in the camera frame, into water. Air inside the housing (n = 1).
struct FlatPort {
  Eigen::Vector3d normal_cam{0.0, 0.0, -1.0};  // unit normal of the port, camera frame, towards the scene
  double distance_m = 0.01;                    // projection centre to the inner glass surface (m)
  double glass_thickness_m = 0.005;            // thickness of the window (m), >= 0
  double n_glass = 1.49;                       // refractive index of the glass (acrylic 1.49)
  double n_water = 1.333;                      // refractive index of the water
};

// Normalises the normal; throws std::invalid_argument("interface.normal: ...") etc. on bad values.
void ValidatePlane(PlaneSurface* plane);
// Normalises normal and direction (direction must be perpendicular to normal within 1e-6 rad, and is
// then made exactly perpendicular); checks n > 0, count in 0..kMaxWaves, k > 0.
void ValidateWave(WaveSurface* wave);
// Checks the port: unit normal, distance > 0, thickness >= 0, indices >= 1.
void ValidateFlatPort(FlatPort* port);

// Height of the wave above its reference plane at q (m): Okamoto eq. 9-10.
double WaveHeight(const WaveSurface& wave, double q_m);
// Largest slope |dh/dq| and largest curvature |d2h/dq2| (1/m) the surface can have: sum k A, k^2 A.
double WaveMaxSlope(const WaveSurface& wave);
double WaveMaxCurvature(const WaveSurface& wave);

}  // namespace cib::adjust::refraction

#endif
