// A tiny outside program built against the installed kinema (tests/package/run.cmake).
#include <cmath>
#include <cstdio>

#include "kinema/core/version.hpp"
#include "kinema/math/euler.hpp"
#include "kinema/math/quaternion.hpp"

int main() {
  const auto convention = kinema::math::parse_euler_convention("ZYX");
  if (!convention) return 1;
  const kinema::math::Quat q = kinema::math::quat_from_euler({0.1, 0.2, 0.3}, convention.value());
  const auto back = kinema::math::euler_from_quat(q, convention.value());
  const double error = (back.angles - kinema::math::Vec3(0.1, 0.2, 0.3)).norm();
  std::printf("kinema %s consumer: round-trip error %.3g\n", kinema::kVersionString, error);
  return error < 1e-12 ? 0 : 1;
}
