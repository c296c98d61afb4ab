// The lecture: at gimbal lock two of the three Euler axes line up and a degree of freedom is lost.
// Shows that at b = 90° (fixed xyz) changing a and c together does nothing, that extraction flags
// the case and picks c = 0, and that continuity-preserving extraction keeps a track smooth.
#include <cmath>
#include <cstdio>

#include "kinema/math/euler.hpp"
#include "kinema/math/quaternion.hpp"

int main() {
  using namespace kinema::math;
  const EulerConvention xyz = parse_euler_convention("xyz").value();
  int failures = 0;
  std::printf("(a, 90°, c) as rotations, all equal when a - c is fixed:\n");
  const Quat reference = quat_from_euler(Vec3(radians(40), kHalfPi, radians(10)), xyz);
  for (double shift : {0.0, 15.0, 45.0, 90.0}) {
    const Vec3 a(radians(40 + shift), kHalfPi, radians(10 + shift));
    const double d = angular_distance(quat_from_euler(a, xyz), reference);
    std::printf("  a = %5.1f°, c = %5.1f°: distance to (40°, 90°, 10°) = %.1e rad\n", 40 + shift,
                10 + shift, d);
    failures += d > 1e-12 ? 1 : 0;
  }
  const EulerAngles e = euler_from_quat(reference, xyz);
  std::printf("extraction: (%.3f°, %.3f°, %.3f°), gimbal_lock = %s\n", degrees(e.angles[0]),
              degrees(e.angles[1]), degrees(e.angles[2]), e.gimbal_lock ? "true" : "false");
  failures += (e.gimbal_lock && e.angles[2] == 0.0) ? 0 : 1;
  // A pitch sweep through 90°: plain extraction jumps, continuous extraction does not.
  Vec3 previous = euler_from_quat(quat_from_euler(Vec3(0.3, 1.3, -0.2), xyz), xyz).angles;
  double worst_plain = 0.0, worst_continuous = 0.0;
  Vec3 previous_plain = previous;
  for (int i = 1; i <= 100; ++i) {
    const double pitch = 1.3 + 0.6 * i / 100.0;  // 74° → 109°
    const Quat q = quat_from_euler(Vec3(0.3, pitch, -0.2), xyz);
    const Vec3 plain = euler_from_quat(q, xyz).angles;
    const Vec3 smooth = euler_from_quat_continuous(q, xyz, previous).angles;
    worst_plain = std::fmax(worst_plain, (plain - previous_plain).cwiseAbs().maxCoeff());
    worst_continuous = std::fmax(worst_continuous, (smooth - previous).cwiseAbs().maxCoeff());
    previous = smooth;
    previous_plain = plain;
  }
  std::printf(
      "largest frame-to-frame angle jump through the lock: plain %.2f rad, continuous %.2f rad\n",
      worst_plain, worst_continuous);
  failures += worst_plain > 1.0 && worst_continuous < 0.2 ? 0 : 1;
  return failures == 0 ? 0 : 1;
}
