#pragma once
// The reprojection residual of mocap::project (Brown–Conrady), templated for Ceres' automatic
// differentiation (internal to mocap/calibrate). It must stay the same function as
// src/mocap/camera/camera.cpp's projection; the calibration tests check the two agree.
//
// Parameter blocks: intrinsics [fx, fy, cx, cy, skew], distortion [k1, k2, p1, p2, k3],
// pose [rotation vector (3), translation (3)] of cam_from_world.
#include <ceres/rotation.h>

#include "kinema/math/types.hpp"

namespace kinema::mocap::detail {

// The pixel of a world point: Brown–Conrady projection with the blocks above. fy = fx / aspect
// when aspect > 0 (held aspect ratio). False when the point is not in front of the camera.
template <class T>
bool project_brown(const T* intrinsics, const T* distortion, const T* pose, const T* world,
                   double aspect, T* pixel) {
  T cam[3];
  ceres::AngleAxisRotatePoint(pose, world, cam);
  cam[0] += pose[3];
  cam[1] += pose[4];
  cam[2] += pose[5];
  if (!(cam[2] > T(1e-12))) return false;
  const T x = cam[0] / cam[2];
  const T y = cam[1] / cam[2];
  const T r2 = x * x + y * y;
  const T& k1 = distortion[0];
  const T& k2 = distortion[1];
  const T& p1 = distortion[2];
  const T& p2 = distortion[3];
  const T& k3 = distortion[4];
  const T radial = T(1.0) + r2 * (k1 + r2 * (k2 + r2 * k3));
  const T xd = x * radial + T(2.0) * p1 * x * y + p2 * (r2 + T(2.0) * x * x);
  const T yd = y * radial + p1 * (r2 + T(2.0) * y * y) + T(2.0) * p2 * x * y;
  const T fx = intrinsics[0];
  const T fy = aspect > 0.0 ? intrinsics[0] / T(aspect) : intrinsics[1];
  pixel[0] = fx * xd + intrinsics[4] * yd + intrinsics[2];
  pixel[1] = fy * yd + intrinsics[3];
  return true;
}

// A known point (calibration from points, planar boards).
struct ReprojectionCost {
  ReprojectionCost(const math::Vec3& point, const math::Vec2& pixel, double aspect)
      : point_(point), pixel_(pixel), aspect_(aspect) {}

  template <class T>
  bool operator()(const T* intrinsics, const T* distortion, const T* pose, T* residual) const {
    const T world[3] = {T(point_.x()), T(point_.y()), T(point_.z())};
    T pixel[2];
    if (!project_brown(intrinsics, distortion, pose, world, aspect_, pixel))
      return false;  // reject the step
    residual[0] = pixel[0] - T(pixel_.x());
    residual[1] = pixel[1] - T(pixel_.y());
    return true;
  }

 private:
  math::Vec3 point_;
  math::Vec2 pixel_;
  double aspect_;  // fx / fy when held fixed; 0 when fy is free
};

// A wand marker at `offset` metres along the wand from its end A: world = A + offset · d.
struct WandMarkerCost {
  WandMarkerCost(double offset, const math::Vec2& pixel, double aspect)
      : offset_(offset), pixel_(pixel), aspect_(aspect) {}

  template <class T>
  bool operator()(const T* intrinsics, const T* distortion, const T* pose, const T* end_a,
                  const T* direction, T* residual) const {
    const T world[3] = {end_a[0] + T(offset_) * direction[0], end_a[1] + T(offset_) * direction[1],
                        end_a[2] + T(offset_) * direction[2]};
    T pixel[2];
    if (!project_brown(intrinsics, distortion, pose, world, aspect_, pixel)) return false;
    residual[0] = pixel[0] - T(pixel_.x());
    residual[1] = pixel[1] - T(pixel_.y());
    return true;
  }

 private:
  double offset_;
  math::Vec2 pixel_;
  double aspect_;
};

}  // namespace kinema::mocap::detail
