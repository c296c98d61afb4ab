#pragma once
/// @file
/// The 24 three-angle conventions: 12 axis sequences (6 Tait–Bryan such as xyz, 6 proper Euler
/// such as zxz) × fixed axes (the lecture's "fixed angles"; extrinsic) or moving axes (the
/// lecture's "Euler angles"; intrinsic).
///
/// Naming follows scipy.spatial.transform.Rotation: lower case = extrinsic/fixed ("xyz": rotate
/// about world x by a1, then world y by a2, then world z by a3, so R = Rz(a3) Ry(a2) Rx(a1)); upper
/// case = intrinsic/moving ("XYZ": rotate about x, then about the *new* y, then the new z, so
/// R = Rx(a1) Ry(a2) Rz(a3)). Angles are radians, a1 belongs to the first letter.
///
/// Extraction ranges: a1, a3 in [−π, π]; a2 in [−π/2, π/2] (Tait–Bryan) or [0, π] (proper).
/// Gimbal lock: when a2 is within `gimbal_tolerance` of its singular value (±π/2 Tait–Bryan; 0 or π
/// proper) only a1 ± a3 is defined; the *third* angle (a3, of the sequence as written) is then set
/// to 0 and `gimbal_lock` is true — the same choice as scipy. Extraction uses the quaternion method
/// of Bernardes & Viollet (2022, "Quaternion to Euler angles conversion: a direct, general and
/// computationally efficient method"), accurate at and near the singularity.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"

namespace kinema::math {

/// A coordinate axis.
enum class Axis : std::uint8_t { kX = 0, kY = 1, kZ = 2 };

/// Whether the three rotations are about the fixed world axes or the moving body axes.
enum class EulerFrame : std::uint8_t {
  kExtrinsic,  ///< Fixed axes ("fixed angles"); scipy lower case.
  kIntrinsic,  ///< Moving axes ("Euler angles"); scipy upper case.
};

/// One of the 24 conventions. Valid when consecutive axes differ.
struct EulerConvention {
  std::array<Axis, 3> axes{Axis::kX, Axis::kY, Axis::kZ};
  EulerFrame frame = EulerFrame::kExtrinsic;

  /// True for proper Euler sequences (first axis = third axis, e.g. zxz).
  [[nodiscard]] bool is_proper() const noexcept { return axes[0] == axes[2]; }
  /// True for the 24 valid conventions.
  [[nodiscard]] bool valid() const noexcept { return axes[0] != axes[1] && axes[1] != axes[2]; }
  /// All 24 conventions (12 extrinsic, then 12 intrinsic).
  [[nodiscard]] static std::array<EulerConvention, 24> all();

  friend bool operator==(const EulerConvention&, const EulerConvention&) = default;
};

/// Parses scipy-style names: three letters from xyz (extrinsic) or XYZ (intrinsic), not mixed,
/// consecutive letters different. Fails with kParse and a sentence saying why.
[[nodiscard]] core::Result<EulerConvention> parse_euler_convention(std::string_view name);
/// The scipy-style name, e.g. "zyx" or "ZXZ" (a std::string: the name is composed, not stored).
[[nodiscard]] std::string to_string(const EulerConvention& convention);

/// Angles extracted from a rotation.
struct EulerAngles {
  Vec3 angles = Vec3::Zero();  ///< (a1, a2, a3), radians, in the documented ranges.
  bool gimbal_lock = false;    ///< True when a2 was within the tolerance of its singular value.
};

/// Options for extraction.
struct EulerOptions {
  /// Distance (radians) of the middle angle from its singular value under which the rotation is
  /// treated as gimbal-locked. scipy uses 1e-7.
  double gimbal_tolerance = 1e-7;
};

/// The unit quaternion of angles (radians) in a convention. Precondition: convention.valid().
[[nodiscard]] Quat quat_from_euler(const Vec3& angles, const EulerConvention& convention);
/// The rotation matrix of angles (radians) in a convention. Precondition: convention.valid().
[[nodiscard]] Mat3 matrix_from_euler(const Vec3& angles, const EulerConvention& convention);

/// Angles of a unit quaternion (any sign). Precondition: convention.valid(), q ≠ 0 (q is
/// normalised first).
[[nodiscard]] EulerAngles euler_from_quat(const Quat& q, const EulerConvention& convention,
                                          const EulerOptions& options = {});
/// Angles of a rotation matrix (orthonormal, det +1; not checked — see is_rotation_matrix).
[[nodiscard]] EulerAngles euler_from_matrix(const Mat3& m, const EulerConvention& convention,
                                            const EulerOptions& options = {});

/// Of all angle triples equal to `angles` as a rotation — the two branches of the middle angle,
/// any multiple of 2π on each angle and, at gimbal lock, the whole one-parameter family — the one
/// closest (Euclidean) to `previous`. This is what baking a rotation track into continuous Euler
/// curves needs: no ±2π jumps and no branch flips between frames.
[[nodiscard]] Vec3 closest_euler(const Vec3& angles, const EulerConvention& convention,
                                 const Vec3& previous);

/// Extraction followed by closest_euler: angles of q nearest to the previous frame's angles.
/// The returned triple is outside the documented ranges whenever continuity requires it.
[[nodiscard]] EulerAngles euler_from_quat_continuous(const Quat& q,
                                                     const EulerConvention& convention,
                                                     const Vec3& previous,
                                                     const EulerOptions& options = {});

}  // namespace kinema::math
