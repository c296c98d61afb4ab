#pragma once
/// @file
/// Text forms of rotations used by `kinema rot`: one rotation per line as whitespace-separated
/// numbers. Formats: `quat` (w x y z), `matrix` (9 numbers, row-major), `axis-angle` (x y z angle),
/// `rotvec` (x y z), `euler:SEQ` (SEQ as in scipy: lower case fixed axes, upper case moving axes).
/// With `degrees`, angles (Euler angles, the axis-angle angle, the rotation-vector length) are in
/// degrees; otherwise radians.

#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "kinema/core/result.hpp"
#include "kinema/math/euler.hpp"
#include "kinema/math/types.hpp"

namespace kinema::cli {

enum class RotationKind { kQuat, kMatrix, kAxisAngle, kRotvec, kEuler };

/// A parsed format name.
struct RotationFormat {
  RotationKind kind = RotationKind::kQuat;
  math::EulerConvention euler{};  ///< Used when kind == kEuler.

  /// How many numbers one line holds (4, 9, 4, 3, 3).
  [[nodiscard]] std::size_t count() const noexcept;
};

/// Parses "quat", "matrix", "axis-angle", "rotvec" or "euler:SEQ". Fails with kParse naming the
/// accepted forms.
[[nodiscard]] core::Result<RotationFormat> parse_rotation_format(std::string_view name);

/// Parses one line into a unit quaternion. Fails (kParse, kInvalidArgument) with a sentence naming
/// the offending field: wrong count, not a number, not finite, a zero quaternion or axis, a matrix
/// that is not a rotation (‖RᵀR − I‖ > 1e-6 or det < 0). No location is attached; the caller adds
/// the line number.
[[nodiscard]] core::Result<math::Quat> parse_rotation(std::string_view line,
                                                      const RotationFormat& format, bool degrees);

/// Formats a rotation in `format`, numbers separated by one space, 17 significant digits.
/// Quaternions are printed with w ≥ 0.
[[nodiscard]] std::string format_rotation(const math::Quat& q, const RotationFormat& format,
                                          bool degrees);

/// Formats numbers with 17 significant digits, separated by single spaces.
[[nodiscard]] std::string format_numbers(std::span<const double> values);

}  // namespace kinema::cli
