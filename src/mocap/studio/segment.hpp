#pragma once
// The segment distances occlusion by body capsules needs.
#include <algorithm>

#include "kinema/math/types.hpp"

namespace kinema::mocap::detail {

// Smallest distance between the segments p0–p1 and q0–q1 (Ericson, Real-Time Collision
// Detection, 5.1.9), robust to degenerate segments.
inline double segment_distance(const math::Vec3& p0, const math::Vec3& p1, const math::Vec3& q0,
                               const math::Vec3& q1) {
  const math::Vec3 d1 = p1 - p0;
  const math::Vec3 d2 = q1 - q0;
  const math::Vec3 r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  double s = 0.0;
  double t = 0.0;
  if (a <= 1e-18 && e <= 1e-18) return r.norm();
  if (a <= 1e-18) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-18) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

}  // namespace kinema::mocap::detail
