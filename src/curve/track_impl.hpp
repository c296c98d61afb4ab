#pragma once
// Private to the curve module: what a built Track holds (Track::Impl) and the spherical and colour
// arithmetic that both building (track_build.cpp) and evaluation (track.cpp) use.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "hermite.hpp"

#include "kinema/curve/easing.hpp"
#include "kinema/curve/fcurve.hpp"
#include "kinema/curve/track.hpp"
#include "kinema/math/detail/fast_math.hpp"
#include "kinema/math/rotation_spline.hpp"
#include "kinema/math/types.hpp"

namespace kinema::curve::detail {

[[nodiscard]] inline bool is_easing(Interpolation i) noexcept {
  return static_cast<int>(i) >= static_cast<int>(Interpolation::kSine) &&
         static_cast<int>(i) <= static_cast<int>(Interpolation::kElastic);
}

/// The fraction of the way from key a to key b at time t for slerp-based segments (linear or an
/// easing family; easings may leave [0, 1] — back and elastic overshoot).
[[nodiscard]] inline double slerp_fraction(const TrackKey& a, double dt, double t) {
  if (is_easing(a.interpolation)) {
    const auto function = static_cast<EasingFunction>(static_cast<int>(a.interpolation) -
                                                      static_cast<int>(Interpolation::kSine));
    return ease(function, a.easing, t - a.time, 0.0, 1.0, dt, a.easing_parameters);
  }
  return (t - a.time) / dt;
}

// ---- Normals: curves on the unit sphere ----------------------------------------------------

[[nodiscard]] inline math::Vec3 sphere_log(const math::Vec3& p, const math::Vec3& q) {
  const math::Vec3 w = q - p.dot(q) * p;
  const double s = w.norm();
  if (s == 0.0) return math::Vec3::Zero();
  return std::atan2(s, p.dot(q)) * (w / s);
}

[[nodiscard]] inline math::Vec3 sphere_exp(const math::Vec3& p, const math::Vec3& v) {
  const double angle = v.norm();
  if (angle == 0.0) return p;
  return (std::cos(angle) * p + std::sin(angle) * (v / angle)).normalized();
}

[[nodiscard]] inline math::Vec3 sphere_slerp(const math::Vec3& a, const math::Vec3& b, double u) {
  const double s = a.cross(b).norm();
  const double angle = std::atan2(s, a.dot(b));
  if (angle < 1e-9) return (a + u * (b - a)).normalized();
  return ((std::sin((1.0 - u) * angle) / s) * a + (std::sin(u * angle) / s) * b).normalized();
}

struct NormalCurve {
  std::vector<math::Vec3> keys;
  std::vector<math::Vec3> control;  // two inner Bézier points per segment (cubic segments)
  math::Vec3 rate_front = math::Vec3::Zero();  // tangent at the ends (rad/s)
  math::Vec3 rate_back = math::Vec3::Zero();
};

[[nodiscard]] inline bool is_spherical_cubic(Interpolation i) noexcept {
  return i == Interpolation::kBezier || is_hermite_family(i);
}

// ---- Quaternions -------------------------------------------------------------------------

// A slerp segment prepared for sampling: q(u) = cos(uθ) q0 + sin(uθ) q⊥, with q⊥ the unit
// quaternion orthogonal to q0 in the plane of q0 and q1 (q1 sign-aligned to q0, so θ ≤ π/2).
// One sincos of an argument in [0, π/2] and eight multiply-adds per sample.
struct SlerpSegment {
  math::Vec4 q0;
  math::Vec4 perpendicular;
  double angle = 0.0;
  double start = 0.0;
  double inverse_duration = 0.0;
  bool linear = false;  // the segment's key interpolates by plain slerp

  [[nodiscard]] math::Vec4 at(double t) const noexcept {
    const double u = std::clamp((t - start) * inverse_duration, 0.0, 1.0);
    const math::detail::SinCos sc = math::detail::sincos_quarter_turn(u * angle);
    return sc.cos * q0 + sc.sin * perpendicular;
  }
};

struct RotationCurve {
  std::vector<math::Quat> keys;
  std::vector<SlerpSegment> slerp;      // per segment
  std::vector<math::Quat> squad_inner;  // per key (squad segments)
  std::optional<math::RotationSpline> c1;
  std::optional<math::RotationSpline> c2;
  math::Vec3 rate_front = math::Vec3::Zero();  // world angular velocity at the ends
  math::Vec3 rate_back = math::Vec3::Zero();
};

// ---- Colour ------------------------------------------------------------------------------

[[nodiscard]] inline double srgb_decode(double v) noexcept {
  const double a = std::abs(v);
  const double l = a <= 0.04045 ? a / 12.92 : std::pow((a + 0.055) / 1.055, 2.4);
  return std::copysign(l, v);
}
[[nodiscard]] inline double srgb_encode(double v) noexcept {
  const double a = std::abs(v);
  // 1.055 (p − 1) + 1 is 1.055 p − 0.055 written so that 1 maps to exactly 1.
  const double e = a <= 0.0031308 ? a * 12.92 : 1.055 * (std::pow(a, 1.0 / 2.4) - 1.0) + 1.0;
  return std::copysign(e, v);
}

}  // namespace kinema::curve::detail

namespace kinema::curve {

/// What a built track holds; shared between copies of the Track.
struct Track::Impl {
  TrackDesc desc;
  std::vector<double> times;
  std::vector<FCurve> components;  // vector types; the translation of a transform
  std::optional<detail::NormalCurve> normal;
  std::optional<detail::RotationCurve> rotation;
  // Colour: interpolation space → output conversion, and the gamut clamp.
  bool decode_output = false, encode_output = false;
  std::vector<double> clamp_low, clamp_high;

  // The spherical types: t strictly inside the key range, segment i.
  void evaluate_normal(std::size_t i, double t, std::span<double> out) const;
  void evaluate_rotation(std::size_t i, double t, std::span<double> out) const;
  void evaluate_spherical(double t, std::span<double> out, SegmentCursor* cursor) const;
};

}  // namespace kinema::curve
