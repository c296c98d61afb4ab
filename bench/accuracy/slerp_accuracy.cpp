// Accuracy of slerp implementations against a long-double reference, on random pairs and on nearly
// equal pairs (where acos-based slerps lose digits). Usage: bench_slerp_accuracy [PAIRS]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <span>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/math/random_rotation.hpp"

using kinema::math::Quat;

namespace {
Quat reference(const Quat& q0, const Quat& q1, double t) {
  using L = long double;
  const L a[4] = {q0.w(), q0.x(), q0.y(), q0.z()};
  L b[4] = {q1.w(), q1.x(), q1.y(), q1.z()};
  L d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  if (d < 0) {
    for (L& x : b) x = -x;
    d = -d;
  }
  L p[4], s = 0;
  for (int k = 0; k < 4; ++k) {
    p[k] = b[k] - d * a[k];
    s += p[k] * p[k];
  }
  s = std::sqrt(s);
  if (s == 0) return q0;
  const L th = std::atan2(s, d), c = std::cos(t * th), k = std::sin(t * th) / s;
  return Quat(double(c * a[0] + k * p[0]), double(c * a[1] + k * p[1]), double(c * a[2] + k * p[2]),
              double(c * a[3] + k * p[3]));
}
}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 1000000;
  kinema::math::SplitMix64 rng(99);
  double worst[2][4] = {};
  for (int i = 0; i < n; ++i) {
    for (int near = 0; near < 2; ++near) {
      const Quat a = kinema::math::random_rotation(rng);
      Quat b = near ? kinema::math::multiply(
                          a, kinema::math::quat_from_rotvec(
                                 1e-6 * kinema::math::Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1),
                                                           rng.uniform(-1, 1))))
                    : kinema::math::random_rotation(rng);
      if (a.coeffs().dot(b.coeffs()) < 0) b.coeffs() *= -1.0;
      const double t = rng.uniform();
      const Quat r = reference(a, b, t);
      const glm::dquat g = glm::slerp(glm::dquat(a.w(), a.x(), a.y(), a.z()),
                                      glm::dquat(b.w(), b.x(), b.y(), b.z()), t);
      Quat batched;
      kinema::math::slerp(std::span(&a, 1), std::span(&b, 1), std::span(&t, 1),
                          std::span(&batched, 1));
      const Quat results[4] = {kinema::math::slerp(a, b, t), batched, a.slerp(t, b),
                               Quat(g.w, g.x, g.y, g.z)};
      for (int k = 0; k < 4; ++k) {
        worst[near][k] =
            std::fmax(worst[near][k], kinema::math::max_abs_difference_up_to_sign(results[k], r));
      }
    }
  }
  const char* names[4] = {"kinema slerp", "kinema batch slerp", "Eigen slerp", "GLM slerp"};
  std::printf("%-18s %14s %14s\n", "max |error|", "random pairs", "pairs 1e-6 apart");
  for (int k = 0; k < 4; ++k)
    std::printf("%-18s %14.3g %14.3g\n", names[k], worst[0][k], worst[1][k]);
  const bool ok =
      worst[0][0] <= 1e-15 && worst[1][0] <= 1e-15 && worst[0][1] <= 1e-15 && worst[1][1] <= 1e-15;
  return ok ? 0 : 1;
}
