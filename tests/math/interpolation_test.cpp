#include "kinema/math/interpolation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kinema_test/matchers.hpp"

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/quaternion.hpp"

namespace kinema::math {
namespace {

// Reference slerp in long double through the axis–angle of q0⁻¹ q1.
Quat reference_slerp(const Quat& q0, const Quat& q1_in, double t) {
  Quat q1 = q1_in;
  if (dot(q0, q1) < 0.0) q1.coeffs() = -q1.coeffs();
  using L = long double;
  const L d = static_cast<L>(q0.w()) * q1.w() + static_cast<L>(q0.x()) * q1.x() +
              static_cast<L>(q0.y()) * q1.y() + static_cast<L>(q0.z()) * q1.z();
  L perp[4] = {q1.w() - d * q0.w(), q1.x() - d * q0.x(), q1.y() - d * q0.y(), q1.z() - d * q0.z()};
  const L s =
      std::sqrt(perp[0] * perp[0] + perp[1] * perp[1] + perp[2] * perp[2] + perp[3] * perp[3]);
  if (s == 0) return q0;
  const L theta = std::atan2(s, d);
  const L c = std::cos(t * theta), k = std::sin(t * theta) / s;
  return Quat(
      static_cast<double>(c * q0.w() + k * perp[0]), static_cast<double>(c * q0.x() + k * perp[1]),
      static_cast<double>(c * q0.y() + k * perp[2]), static_cast<double>(c * q0.z() + k * perp[3]));
}

TEST(Slerp, EndpointsAndAccuracy) {
  SplitMix64 rng(41);
  double worst = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const Quat a = random_rotation(rng);
    const Quat b = random_rotation(rng);
    EXPECT_ROTATION_NEAR(slerp(a, b, 0.0), a, 1e-15);
    EXPECT_ROTATION_NEAR(slerp(a, b, 1.0), b, 2e-15);
    const double t = rng.uniform();
    worst =
        std::max(worst, max_abs_difference_up_to_sign(slerp(a, b, t), reference_slerp(a, b, t)));
  }
  EXPECT_LE(worst, 1e-15);
}

TEST(Slerp, ConstantAngularSpeedOnTheGreatCircle) {
  const Quat a = quat_from_axis_angle({Vec3(1, 2, 3), 0.4});
  const Quat b = quat_from_axis_angle({Vec3(-1, 0, 2), 2.0});
  const double total = angular_distance(a, b);
  for (int i = 0; i <= 10; ++i) {
    const double t = i / 10.0;
    const Quat q = slerp(a, b, t);
    EXPECT_NEAR(angular_distance(a, q), t * total, 1e-14);
    EXPECT_NEAR(angular_distance(q, b), (1 - t) * total, 1e-14);
    EXPECT_NEAR(norm(q), 1.0, 1e-15);
  }
}

TEST(Slerp, NearlyEqualAndNearlyOppositeKeys) {
  const Quat a = quat_from_axis_angle({Vec3(0, 1, 0), 0.3});
  for (double eps : {0.0, 1e-300, 1e-15, 1e-10, 1e-7}) {
    const Quat b = quat_from_axis_angle({Vec3(0, 1, 0), 0.3 + eps});
    const Quat q = slerp(a, b, 0.5);
    EXPECT_NEAR(norm(q), 1.0, 1e-15);
    EXPECT_ROTATION_NEAR(q, quat_from_axis_angle({Vec3(0, 1, 0), 0.3 + eps / 2}), 5e-16) << eps;
  }
  // −b is the same rotation: slerp takes the short way (≤ π).
  const Quat b = quat_from_axis_angle({Vec3(0, 1, 0), 0.9});
  EXPECT_ROTATION_NEAR(slerp(a, Quat(-b.coeffs()), 0.5), quat_from_axis_angle({Vec3(0, 1, 0), 0.6}),
                       1e-15);
  // Nearly opposite rotations (angle ≈ π): still unit and accurate.
  const Quat c = multiply(a, quat_from_axis_angle({Vec3(1, 0, 0), kPi - 1e-9}));
  const Quat m = slerp(a, c, 0.5);
  EXPECT_NEAR(angular_distance(a, m), (kPi - 1e-9) / 2, 1e-14);
  // Extrapolation keeps the same great circle.
  EXPECT_NEAR(angular_distance(a, slerp(a, b, 1.5)), 0.9, 1e-14);
}

// The batched kernel is a different algorithm (polynomials, four lanes): it must agree with the
// long-double reference as closely as the scalar one does, on every lane and every tail length.
Vec3 random_unit_vector(SplitMix64& rng) { return random_rotation(rng) * Vec3::UnitZ(); }

TEST(SlerpBatch, AgreesWithTheReferenceOnRandomNearlyEqualAndNearlyOppositeKeys) {
  SplitMix64 rng(43);
  std::vector<Quat> a, b;
  std::vector<double> t;
  for (int i = 0; i < 30000; ++i) {
    const Quat q = random_rotation(rng);
    a.push_back(q);
    switch (i % 6) {
      case 0:
        b.push_back(random_rotation(rng));
        break;
      case 1:
        b.push_back(multiply(
            q, quat_from_rotvec(std::pow(10.0, -rng.uniform(1, 14)) * random_unit_vector(rng))));
        break;
      case 5:
        b.push_back(multiply(q, quat_from_rotvec(1e-7 * random_unit_vector(rng))));
        break;
      case 2:
        b.push_back(multiply(q, quat_from_rotvec((kPi - 1e-9) * random_unit_vector(rng))));
        break;
      case 3:
        b.push_back(Quat(-multiply(q, quat_from_rotvec(0.5 * random_unit_vector(rng))).coeffs()));
        break;
      default:
        b.push_back(q);
        break;  // equal keys
    }
    t.push_back(i % 7 == 0 ? 0.0 : i % 7 == 1 ? 1.0 : rng.uniform());
  }
  std::vector<Quat> out(a.size());
  slerp(a, b, t, out);
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    worst =
        std::max(worst, max_abs_difference_up_to_sign(out[i], reference_slerp(a[i], b[i], t[i])));
    ASSERT_NEAR(norm(out[i]), 1.0, 2e-15) << i;
    // Same hemisphere as the scalar result (sign included), not merely the same rotation.
    ASSERT_LE((out[i].coeffs() - slerp(a[i], b[i], t[i]).coeffs()).cwiseAbs().maxCoeff(), 2e-15)
        << i;
  }
  EXPECT_LE(worst, 1e-15);
}

TEST(SlerpBatch, TailsSharedWeightAliasingAndExtrapolation) {
  SplitMix64 rng(44);
  for (std::size_t n = 0; n <= 9; ++n) {
    std::vector<Quat> a, b, out(n);
    for (std::size_t i = 0; i < n; ++i) {
      a.push_back(random_rotation(rng));
      b.push_back(random_rotation(rng));
    }
    slerp(a, b, 0.3, out);
    for (std::size_t i = 0; i < n; ++i)
      EXPECT_ROTATION_NEAR(out[i], reference_slerp(a[i], b[i], 0.3), 1e-15);
    std::vector<Quat> in_place = a;
    slerp(in_place, b, 0.3, in_place);  // out is q0 itself
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(in_place[i].coeffs(), out[i].coeffs());
  }
  // Times outside [0, 1] in a block take the scalar extrapolation; their neighbours stay batched.
  const Quat a = quat_from_axis_angle({Vec3(0, 0, 1), 0.2});
  const Quat b = quat_from_axis_angle({Vec3(0, 0, 1), 0.8});
  const std::vector<Quat> qa(5, a), qb(5, b);
  const std::vector<double> times = {-0.5, 0.25, 1.5, 0.5, 2.0};
  std::vector<Quat> out(5);
  slerp(qa, qb, times, out);
  for (std::size_t i = 0; i < 5; ++i)
    EXPECT_ROTATION_NEAR(out[i], quat_from_axis_angle({Vec3(0, 0, 1), 0.2 + 0.6 * times[i]}), 1e-15)
        << i;
}

TEST(Nlerp, SamePathDifferentSpeed) {
  const Quat a = Quat::Identity();
  const Quat b = quat_from_axis_angle({Vec3::UnitZ(), 2.0});
  for (int i = 0; i <= 10; ++i) {
    const Quat q = nlerp(a, b, i / 10.0);
    EXPECT_NEAR(norm(q), 1.0, 1e-15);
    EXPECT_NEAR(q.x(), 0.0, 1e-15);
    EXPECT_NEAR(q.y(), 0.0, 1e-15);
  }
  EXPECT_GT(std::abs(angular_distance(a, nlerp(a, b, 0.25)) - 0.5), 1e-3);  // not constant speed
}

TEST(Squad, InterpolatesKeysAndIsC1) {
  std::vector<Quat> keys{Quat::Identity(), quat_from_axis_angle({Vec3(1, 0, 0), 0.8}),
                         quat_from_axis_angle({Vec3(1, 1, 0), 1.5}),
                         quat_from_axis_angle({Vec3(0, 0, 1), 2.0}),
                         quat_from_axis_angle({Vec3(0, 1, 1), 0.5})};
  make_continuous(keys);
  std::vector<Quat> s(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    s[i] = squad_control(keys[i == 0 ? 0 : i - 1], keys[i], keys[i + 1 < keys.size() ? i + 1 : i]);
  }
  auto eval = [&](double u) {
    const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(u), keys.size() - 2);
    return squad(keys[i], s[i], s[i + 1], keys[i + 1], u - static_cast<double>(i));
  };
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    EXPECT_ROTATION_NEAR(eval(static_cast<double>(i)), keys[i], 1e-14);
  }
  // Angular velocity is continuous at the interior keys (one-sided finite differences agree).
  const double h = 1e-6;
  for (int i = 1; i <= 3; ++i) {
    const Vec3 left = angular_velocity_world(eval(i - h), eval(i), h);
    const Vec3 right = angular_velocity_world(eval(i), eval(i + h), h);
    EXPECT_VECTOR_NEAR(left, right, 1e-4) << "key " << i;
  }
}

TEST(AngularVelocity, WorldBodyAndIntegration) {
  const Quat q0 = quat_from_axis_angle({Vec3(0, 1, 0), 0.7});
  const Vec3 omega(0.3, -0.2, 0.5);
  const double dt = 0.1;
  const Quat q1 = integrate_angular_velocity_world(q0, omega, dt);
  EXPECT_VECTOR_NEAR(angular_velocity_world(q0, q1, dt), omega, 1e-14);
  EXPECT_VECTOR_NEAR(angular_velocity_body(q0, q1, dt), rotate(conjugate(q0), omega), 1e-14);
  // Sign of q1 does not matter.
  EXPECT_VECTOR_NEAR(angular_velocity_world(q0, Quat(-q1.coeffs()), dt), omega, 1e-14);
}

}  // namespace
}  // namespace kinema::math
