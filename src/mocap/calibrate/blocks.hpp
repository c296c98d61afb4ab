#pragma once
// Parameter blocks shared by the calibrations (internal to mocap/calibrate): a camera as Ceres
// blocks (reprojection_cost.hpp's layout) and back, and the block entries the flags hold fixed.
#include <array>
#include <string>
#include <vector>

#include <Eigen/SVD>

#include "kinema/math/axis_angle.hpp"
#include "kinema/mocap/calibrate/calibrate.hpp"

namespace kinema::mocap::detail {

inline std::array<double, 6> pose_block(const math::RigidTransform& t) {
  const math::Vec3 r = math::rotvec_from_quat(t.rotation);
  return {r.x(), r.y(), r.z(), t.translation.x(), t.translation.y(), t.translation.z()};
}

inline math::RigidTransform pose_from_block(const std::array<double, 6>& b) {
  return {math::quat_from_rotvec(math::Vec3(b[0], b[1], b[2])), math::Vec3(b[3], b[4], b[5])};
}

/// The rotation nearest M (Frobenius norm).
inline math::Mat3 nearest_rotation(const math::Mat3& m) {
  Eigen::JacobiSVD<math::Mat3> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  math::Mat3 u = svd.matrixU();
  if ((u * svd.matrixV().transpose()).determinant() < 0.0) u.col(2) *= -1.0;
  return u * svd.matrixV().transpose();
}

/// Intrinsic entries [fx fy cx cy skew] held fixed: fy when the aspect is held, the principal
/// point, and skew unless estimated.
inline std::vector<int> fixed_intrinsics(const IntrinsicFlags& f, bool aspect_held) {
  std::vector<int> out;
  if (aspect_held) out.push_back(1);
  if (f.fix_principal_point) {
    out.push_back(2);
    out.push_back(3);
  }
  if (!f.estimate_skew) out.push_back(4);
  return out;
}

/// Distortion entries [k1 k2 p1 p2 k3] held fixed.
inline std::vector<int> fixed_distortion(const IntrinsicFlags& f) {
  std::vector<int> out;
  if (f.fix_k1) out.push_back(0);
  if (f.fix_k2) out.push_back(1);
  if (f.zero_tangential) {
    out.push_back(2);
    out.push_back(3);
  }
  if (f.fix_k3) out.push_back(4);
  return out;
}

}  // namespace kinema::mocap::detail
