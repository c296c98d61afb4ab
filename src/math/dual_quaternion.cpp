#include "kinema/math/dual_quaternion.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/math/quaternion.hpp"

namespace kinema::math {

DualQuat DualQuat::from_transform(const RigidTransform& transform) noexcept {
  const Quat r = transform.rotation.normalized();
  return {r, scale(multiply(pure(transform.translation), r), 0.5)};
}

RigidTransform DualQuat::to_transform() const noexcept {
  const DualQuat u = normalized();
  const Quat t = scale(multiply(u.dual, math::conjugate(u.real)), 2.0);
  return {u.real, t.vec()};
}

DualQuat DualQuat::operator*(const DualQuat& other) const noexcept {
  return {multiply(real, other.real), add(multiply(real, other.dual), multiply(dual, other.real))};
}

DualQuat DualQuat::conjugate() const noexcept {
  return {math::conjugate(real), math::conjugate(dual)};
}

DualQuat DualQuat::normalized() const noexcept {
  const double n = real.coeffs().norm();
  if (!(n > 0.0)) return {};
  const Quat r = scale(real, 1.0 / n);
  Quat d = scale(dual, 1.0 / n);
  d = subtract(d, scale(r, dot(r, d)));  // enforce r · d = 0
  return {r, d};
}

RigidTransform blend_dual_quaternions(std::span<const RigidTransform> transforms,
                                      std::span<const double> weights) {
  KINEMA_ASSERT(transforms.size() == weights.size() && !transforms.empty(),
                "blend_dual_quaternions needs one weight per transform");
  const DualQuat first = DualQuat::from_transform(transforms[0]);
  DualQuat sum{Quat(0, 0, 0, 0), Quat(0, 0, 0, 0)};
  for (std::size_t i = 0; i < transforms.size(); ++i) {
    const DualQuat d = DualQuat::from_transform(transforms[i]);
    const double w = dot(d.real, first.real) < 0.0 ? -weights[i] : weights[i];
    sum.real = add(sum.real, scale(d.real, w));
    sum.dual = add(sum.dual, scale(d.dual, w));
  }
  KINEMA_ASSERT(sum.real.coeffs().norm() > 0.0, "blend weights sum to zero");
  return sum.to_transform();
}

}  // namespace kinema::math
