#pragma once
/// @file
/// The Eigen types kinema uses at every boundary, and a few constants. Everything is double.
/// Conventions (docs/conventions.md): right-handed frames, column vectors, Hamilton quaternions
/// stored as Eigen::Quaterniond (its constructor takes w, x, y, z; `coeffs()` is x, y, z, w).

#include <numbers>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace kinema::math {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
/// Hamilton quaternion w + xi + yj + zk. A unit quaternion represents an active rotation.
using Quat = Eigen::Quaterniond;

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
inline constexpr double kHalfPi = 0.5 * std::numbers::pi;

/// Degrees → radians.
[[nodiscard]] constexpr double radians(double degrees) noexcept { return degrees * (kPi / 180.0); }
/// Radians → degrees.
[[nodiscard]] constexpr double degrees(double radians) noexcept { return radians * (180.0 / kPi); }

/// Wraps an angle (radians) into [-π, π]. Exact for inputs already in range.
[[nodiscard]] double wrap_angle(double angle) noexcept;

}  // namespace kinema::math
