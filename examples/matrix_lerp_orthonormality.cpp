// The lecture: "linear interpolation of rotation matrices does not give rotation matrices".
// Interpolates element-wise between the identity and a rotation about z, and prints how far the
// in-between matrices are from orthonormal, next to slerp, which stays exact.
#include <cstdio>

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/math/rotation_matrix.hpp"

int main() {
  using namespace kinema::math;
  const Quat q0 = Quat::Identity();
  const Quat q1 = quat_from_axis_angle({Vec3::UnitZ(), radians(150)});
  const Mat3 r0 = matrix_from_quat(q0);
  const Mat3 r1 = matrix_from_quat(q1);
  std::printf("   t   det(lerp)  |RtR-I|(lerp)  det(slerp)\n");
  double worst = 0.0;
  for (int i = 0; i <= 10; ++i) {
    const double t = i / 10.0;
    const Mat3 lerp = (1 - t) * r0 + t * r1;
    const Mat3 s = matrix_from_quat(slerp(q0, q1, t));
    const double err = (lerp.transpose() * lerp - Mat3::Identity()).cwiseAbs().maxCoeff();
    worst = err > worst ? err : worst;
    std::printf("%4.1f  %9.4f  %13.4f  %10.6f\n", t, lerp.determinant(), err, s.determinant());
  }
  std::printf("worst departure from orthonormality: %.3f\n", worst);
  return worst > 0.5 ? 0 : 1;  // the claim: far from a rotation half-way
}
