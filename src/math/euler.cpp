#include "kinema/math/euler.hpp"

#include <fmt/format.h>

#include <cmath>

#include "kinema/core/assert.hpp"
#include "kinema/math/detail/fast_math.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/math/rotation_matrix.hpp"

namespace kinema::math {
namespace {

int index_of(Axis a) noexcept { return static_cast<int>(a); }

Quat elementary(Axis axis, double angle) noexcept {
  const detail::SinCos h = detail::sincos(0.5 * angle);
  // Selects rather than an indexed store: a scalar store into a vector that is then loaded whole
  // stalls store forwarding.
  return {h.cos, axis == Axis::kX ? h.sin : 0.0, axis == Axis::kY ? h.sin : 0.0,
          axis == Axis::kZ ? h.sin : 0.0};
}

// Nearest value to `target` among angle + 2πk.
double unwrap_near(double angle, double target) noexcept {
  return angle + kTwoPi * std::round((target - angle) / kTwoPi);
}

bool middle_is_singular(double middle, bool proper, double tolerance) noexcept {
  // Distance of the middle angle from its singular set: {0, π} + 2πk (proper), ±π/2 + 2πk (TB).
  const double offset = proper ? 0.0 : kHalfPi;
  const double r = std::remainder(middle - offset, kPi);
  return std::abs(r) <= tolerance;
}

}  // namespace

core::Result<EulerConvention> parse_euler_convention(std::string_view name) {
  if (name.size() != 3) {
    return core::parse_error(
        fmt::format("Euler sequence '{}' must have exactly three letters from xyz "
                    "(fixed axes) or XYZ (moving axes)",
                    name));
  }
  EulerConvention c;
  int upper = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const char ch = name[i];
    switch (ch) {
      case 'x':
      case 'X':
        c.axes[i] = Axis::kX;
        break;
      case 'y':
      case 'Y':
        c.axes[i] = Axis::kY;
        break;
      case 'z':
      case 'Z':
        c.axes[i] = Axis::kZ;
        break;
      default:
        return core::parse_error(
            fmt::format("Euler sequence '{}' has '{}', which is not an axis "
                        "(x, y, z)",
                        name, ch));
    }
    upper += (ch >= 'A' && ch <= 'Z') ? 1 : 0;
  }
  if (upper != 0 && upper != 3) {
    return core::parse_error(
        fmt::format("Euler sequence '{}' mixes lower case (fixed axes) and upper "
                    "case (moving axes)",
                    name));
  }
  c.frame = upper == 3 ? EulerFrame::kIntrinsic : EulerFrame::kExtrinsic;
  if (!c.valid()) {
    return core::parse_error(
        fmt::format("Euler sequence '{}' repeats an axis in consecutive "
                    "rotations, which loses a degree of freedom",
                    name));
  }
  return c;
}

std::string to_string(const EulerConvention& convention) {
  const char* letters = convention.frame == EulerFrame::kExtrinsic ? "xyz" : "XYZ";
  return {letters[index_of(convention.axes[0])], letters[index_of(convention.axes[1])],
          letters[index_of(convention.axes[2])]};
}

std::array<EulerConvention, 24> EulerConvention::all() {
  std::array<EulerConvention, 24> out{};
  std::size_t n = 0;
  for (EulerFrame frame : {EulerFrame::kExtrinsic, EulerFrame::kIntrinsic}) {
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        for (int c = 0; c < 3; ++c) {
          if (a == b || b == c) continue;
          out[n++] = EulerConvention{{Axis(a), Axis(b), Axis(c)}, frame};
        }
      }
    }
  }
  return out;
}

Quat quat_from_euler(const Vec3& angles, const EulerConvention& convention) {
  KINEMA_ASSERT(convention.valid(), "invalid Euler convention");
  const Quat q1 = elementary(convention.axes[0], angles[0]);
  const Quat q2 = elementary(convention.axes[1], angles[1]);
  const Quat q3 = elementary(convention.axes[2], angles[2]);
  // Fixed axes: the first rotation is applied first, so it stands rightmost.
  if (convention.frame == EulerFrame::kExtrinsic) return q3 * (q2 * q1);
  return q1 * (q2 * q3);
}

Mat3 matrix_from_euler(const Vec3& angles, const EulerConvention& convention) {
  return matrix_from_quat(quat_from_euler(angles, convention));
}

EulerAngles euler_from_quat(const Quat& q_in, const EulerConvention& convention,
                            const EulerOptions& options) {
  KINEMA_ASSERT(convention.valid(), "invalid Euler convention");
  const Quat q = scale(q_in, 1.0 / norm(q_in));
  const bool extrinsic = convention.frame == EulerFrame::kExtrinsic;
  // The method is written for fixed axes; moving axes are the reversed fixed sequence.
  int i = index_of(extrinsic ? convention.axes[0] : convention.axes[2]);
  const int j = index_of(convention.axes[1]);
  int k = index_of(extrinsic ? convention.axes[2] : convention.axes[0]);
  const bool proper = i == k;
  if (proper) k = 3 - i - j;
  const int sign = (i - j) * (j - k) * (k - i) / 2;  // parity of (i, j, k): ±1
  const double w = q.w();
  const double qi = q.vec()[i], qj = q.vec()[j], qk = q.vec()[k] * sign;
  double a, b, c, d;
  if (proper) {
    a = w;
    b = qi;
    c = qj;
    d = qk;
  } else {
    a = w - qj;
    b = qi + qk;
    c = qj + w;
    d = qk - qi;
  }
  // Components of a unit quaternion: no overflow, so plain square roots instead of hypot.
  double t2 = 2.0 * detail::atan2(std::sqrt(c * c + d * d), std::sqrt(a * a + b * b));  // [0, π]
  const double half_sum = detail::atan2(b, a);
  const double half_diff = detail::atan2(d, c);
  const bool lock_zero = std::abs(t2) <= options.gimbal_tolerance;
  const bool lock_pi = std::abs(t2 - kPi) <= options.gimbal_tolerance;
  double t1, t3;
  EulerAngles out;
  if (!lock_zero && !lock_pi) {
    t1 = half_sum - half_diff;
    t3 = half_sum + half_diff;
  } else {
    // Only t1 + t3 (lock at 0) or t3 − t1 (lock at π) is defined. The written third angle is 0.
    out.gimbal_lock = true;
    if (extrinsic) {
      t3 = 0.0;
      t1 = lock_zero ? 2.0 * half_sum : -2.0 * half_diff;
    } else {
      t1 = 0.0;
      t3 = lock_zero ? 2.0 * half_sum : 2.0 * half_diff;
    }
  }
  if (!proper) {
    t3 *= sign;
    t2 -= kHalfPi;
  }
  t1 = wrap_angle(t1);
  t3 = wrap_angle(t3);
  if (t3 == 0.0) t3 = 0.0;  // no negative zero
  out.angles = extrinsic ? Vec3(t1, t2, t3) : Vec3(t3, t2, t1);
  return out;
}

EulerAngles euler_from_matrix(const Mat3& m, const EulerConvention& convention,
                              const EulerOptions& options) {
  return euler_from_quat(quat_from_matrix(m), convention, options);
}

Vec3 closest_euler(const Vec3& angles, const EulerConvention& convention, const Vec3& previous) {
  KINEMA_ASSERT(convention.valid(), "invalid Euler convention");
  const bool proper = convention.is_proper();
  if (middle_is_singular(angles[1], proper, 1e-7)) {
    // A one-parameter family (a1 + s, a2, a3 + σ s) gives the same rotation; find σ, then the s
    // nearest to the previous angles, shared equally between a1 and a3.
    const Quat q0 = quat_from_euler(angles, convention);
    const Quat qp = quat_from_euler(angles + Vec3(0.25, 0.0, 0.25), convention);
    const double sigma = angular_distance(q0, qp) < 1e-6 ? 1.0 : -1.0;
    const double middle = unwrap_near(angles[1], previous[1]);
    const double s = 0.5 * ((previous[0] - angles[0]) + sigma * (previous[2] - angles[2]));
    return {unwrap_near(angles[0] + s, previous[0]), middle,
            unwrap_near(angles[2] + sigma * s, previous[2])};
  }
  const Vec3 alternate(angles[0] + kPi, proper ? -angles[1] : kPi - angles[1], angles[2] + kPi);
  Vec3 best = Vec3::Zero();
  double best_distance = INFINITY;
  for (const Vec3& candidate : {angles, alternate}) {
    const Vec3 c(unwrap_near(candidate[0], previous[0]), unwrap_near(candidate[1], previous[1]),
                 unwrap_near(candidate[2], previous[2]));
    const double distance = (c - previous).squaredNorm();
    if (distance < best_distance) {
      best_distance = distance;
      best = c;
    }
  }
  return best;
}

EulerAngles euler_from_quat_continuous(const Quat& q, const EulerConvention& convention,
                                       const Vec3& previous, const EulerOptions& options) {
  EulerAngles e = euler_from_quat(q, convention, options);
  e.angles = closest_euler(e.angles, convention, previous);
  return e;
}

}  // namespace kinema::math
