// Rays from image measurements and their least-squares intersection (the "first triangulation"
// of thesis 5.2.1: approximate object points from the block's initial geometry).
#ifndef CIB_MEASURE_TRIANGULATE_H
#define CIB_MEASURE_TRIANGULATE_H

#include <vector>

#include "adjust/camera_model.h"

namespace cib::measure {

struct Ray {
  double origin[3];     // projection centre (m, object frame)
  double direction[3];  // unit direction in the object frame
};

// Ray through pixel (u, v): observation corrected (eq. 17, 20), then R^T (x, y, -c).
Ray PixelRay(const adjust::CameraIntrinsics& cam, const adjust::Pose<double>& pose, double u, double v);

// Point nearest to all rays (sum of squared perpendicular distances). False if fewer than two rays
// or if they are nearly parallel (intersection angle below min_angle_deg).
bool Triangulate(const std::vector<Ray>& rays, double point[3], double min_angle_deg = 0.2);

}  // namespace cib::measure

#endif
