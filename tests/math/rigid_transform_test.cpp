#include "kinema/math/rigid_transform.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>

#include "kinema_test/matchers.hpp"

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/dual_quaternion.hpp"
#include "kinema/math/quaternion.hpp"

namespace kinema::math {
namespace {

RigidTransform random_transform(SplitMix64& rng) {
  return {random_rotation(rng), Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2))};
}

TEST(RigidTransform, ComposeInverseApplyMatchMatrices) {
  SplitMix64 rng(61);
  for (int i = 0; i < 1000; ++i) {
    const RigidTransform b_from_a = random_transform(rng);
    const RigidTransform c_from_b = random_transform(rng);
    const Vec3 p_in_a(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const RigidTransform c_from_a = c_from_b * b_from_a;
    EXPECT_VECTOR_NEAR(c_from_a.apply(p_in_a), c_from_b.apply(b_from_a.apply(p_in_a)), 1e-14);
    EXPECT_VECTOR_NEAR(c_from_a.matrix(), c_from_b.matrix() * b_from_a.matrix(), 1e-14);
    EXPECT_VECTOR_NEAR(b_from_a.inverse().apply(b_from_a.apply(p_in_a)), p_in_a, 1e-14);
    EXPECT_VECTOR_NEAR(b_from_a.inverse().matrix(), b_from_a.matrix().inverse(), 1e-13);
    const RigidTransform round = RigidTransform::from_matrix(b_from_a.matrix());
    EXPECT_ROTATION_NEAR(round.rotation, b_from_a.rotation, 1e-15);
    EXPECT_VECTOR_NEAR(b_from_a.isometry() * p_in_a, b_from_a.apply(p_in_a), 1e-14);
    EXPECT_VECTOR_NEAR(b_from_a.apply_vector(p_in_a), rotate(b_from_a.rotation, p_in_a), 1e-15);
  }
}

TEST(RigidTransform, InterpolationEndpoints) {
  SplitMix64 rng(62);
  for (int i = 0; i < 200; ++i) {
    const RigidTransform a = random_transform(rng);
    const RigidTransform b = random_transform(rng);
    for (auto f : {&interpolate, &interpolate_screw}) {
      EXPECT_LT(rotation_distance(f(a, b, 0.0), a), 1e-12);
      EXPECT_LT(translation_distance(f(a, b, 0.0), a), 1e-12);
      EXPECT_LT(rotation_distance(f(a, b, 1.0), b), 1e-12);
      EXPECT_LT(translation_distance(f(a, b, 1.0), b), 1e-12);
    }
  }
}

TEST(RigidTransform, ScrewInterpolationIsAUniformScrewMotion) {
  // a⁻¹ · screw(t) is the t-th power of a⁻¹ b: halves compose to the whole.
  SplitMix64 rng(63);
  for (int i = 0; i < 200; ++i) {
    const RigidTransform a = random_transform(rng);
    const RigidTransform b = random_transform(rng);
    const RigidTransform half = a.inverse() * interpolate_screw(a, b, 0.5);
    const RigidTransform whole = half * half;
    const RigidTransform expected = a.inverse() * b;
    EXPECT_LT(rotation_distance(whole, expected), 1e-12);
    EXPECT_LT(translation_distance(whole, expected), 1e-11);
  }
  // A pure rotation about an offset axis: the screw keeps points on circles, lerp does not.
  const RigidTransform a{};
  const Vec3 centre(1, 0, 0);
  const Quat r = quat_from_axis_angle({Vec3::UnitZ(), kPi / 2});
  const RigidTransform b{r, centre - rotate(r, centre)};
  const Vec3 p = interpolate_screw(a, b, 0.5).apply(Vec3::Zero());
  EXPECT_NEAR((p - centre).norm(), 1.0, 1e-14);
  EXPECT_LT((interpolate(a, b, 0.5).apply(Vec3::Zero()) - centre).norm(), 0.99);
}

TEST(DualQuaternion, RoundTripProductAndBlend) {
  SplitMix64 rng(64);
  for (int i = 0; i < 500; ++i) {
    const RigidTransform a = random_transform(rng);
    const RigidTransform b = random_transform(rng);
    const DualQuat da = DualQuat::from_transform(a);
    const RigidTransform back = da.to_transform();
    EXPECT_LT(rotation_distance(back, a), 1e-14);
    EXPECT_LT(translation_distance(back, a), 1e-14);
    const RigidTransform ab = (da * DualQuat::from_transform(b)).to_transform();
    EXPECT_LT(rotation_distance(ab, a * b), 1e-13);
    EXPECT_LT(translation_distance(ab, a * b), 1e-13);
    const RigidTransform identity = (da * da.conjugate()).to_transform();
    EXPECT_LT(translation_distance(identity, RigidTransform{}), 1e-13);
    // Blending one transform with itself (any weights) returns it.
    const std::vector<RigidTransform> same{a, a};
    const RigidTransform blended = blend_dual_quaternions(same, std::vector<double>{0.3, 0.7});
    EXPECT_LT(translation_distance(blended, a), 1e-13);
  }
}

// Horn 1987's closed form, as an independent oracle for the SVD fit: the rotation is the unit
// quaternion maximising qᵀ N q, the eigenvector of the largest eigenvalue of the symmetric 4 × 4
// matrix N built from the cross-covariance S = Σ (a − c_a)(b − c_b)ᵀ. Always a proper rotation.
RigidTransform horn_fit(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  Vec3 ca = Vec3::Zero();
  Vec3 cb = Vec3::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    ca += a[i] / static_cast<double>(a.size());
    cb += b[i] / static_cast<double>(b.size());
  }
  Mat3 s = Mat3::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - ca) * (b[i] - cb).transpose();
  Eigen::Matrix4d n;
  n << s(0, 0) + s(1, 1) + s(2, 2), s(1, 2) - s(2, 1), s(2, 0) - s(0, 2), s(0, 1) - s(1, 0),
      s(1, 2) - s(2, 1), s(0, 0) - s(1, 1) - s(2, 2), s(0, 1) + s(1, 0), s(2, 0) + s(0, 2),
      s(2, 0) - s(0, 2), s(0, 1) + s(1, 0), -s(0, 0) + s(1, 1) - s(2, 2), s(1, 2) + s(2, 1),
      s(0, 1) - s(1, 0), s(2, 0) + s(0, 2), s(1, 2) + s(2, 1), -s(0, 0) - s(1, 1) + s(2, 2);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(n);
  const Eigen::Vector4d q = eigen.eigenvectors().col(3);  // eigenvalues ascending
  const Quat r = Quat(q(0), q(1), q(2), q(3)).normalized();
  return {r, cb - rotate(r, ca)};
}

// A standard normal number (Box–Muller).
double gaussian(SplitMix64& rng) {
  const double u1 = std::max(rng.uniform(), 1e-300);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * rng.uniform());
}

std::vector<Vec3> random_points(SplitMix64& rng, int n) {
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i)
    out.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  return out;
}

TEST(RigidFit, RecoversAKnownTransformExactlyAndWithinTheNoise) {
  SplitMix64 rng(65);
  for (int trial = 0; trial < 200; ++trial) {
    const RigidTransform b_from_a = random_transform(rng);
    const std::vector<Vec3> a = random_points(rng, 3 + trial % 20);
    std::vector<Vec3> b;
    for (const Vec3& p : a) b.push_back(b_from_a.apply(p));
    const RigidFit exact = fit_rigid_transform(a, b);
    EXPECT_FALSE(exact.degenerate);
    EXPECT_LT(rotation_distance(exact.b_from_a, b_from_a), 1e-12);
    EXPECT_LT(translation_distance(exact.b_from_a, b_from_a), 1e-12);
    EXPECT_LT(exact.rms_m, 1e-12);
    // 1 mm noise on 50 points of a 2 m cube: the fit is as good as the noise allows, and its
    // residual is the noise's (3 axes, minus the 6 fitted parameters).
    const std::vector<Vec3> many = random_points(rng, 50);
    std::vector<Vec3> noisy;
    for (const Vec3& p : many)
      noisy.push_back(b_from_a.apply(p) + 1e-3 * Vec3(gaussian(rng), gaussian(rng), gaussian(rng)));
    const RigidFit fit = fit_rigid_transform(many, noisy);
    EXPECT_LT(translation_distance(fit.b_from_a, b_from_a), 1.5e-3);
    EXPECT_LT(rotation_distance(fit.b_from_a, b_from_a), 3e-3);
    EXPECT_NEAR(fit.rms_m, 1e-3 * std::sqrt(3.0 * (50 - 2) / 50), 0.4e-3);
    double sum = 0.0;
    for (std::size_t i = 0; i < many.size(); ++i)
      sum += (fit.b_from_a.apply(many[i]) - noisy[i]).squaredNorm();
    EXPECT_NEAR(fit.rms_m, std::sqrt(sum / 50.0), 1e-15);
  }
}

TEST(RigidFit, AgreesWithHornsQuaternionClosedForm) {
  SplitMix64 rng(66);
  for (int trial = 0; trial < 200; ++trial) {
    const RigidTransform b_from_a = random_transform(rng);
    const std::vector<Vec3> a = random_points(rng, 4 + trial % 30);
    std::vector<Vec3> b;
    for (const Vec3& p : a)
      b.push_back(b_from_a.apply(p) + 0.05 * Vec3(gaussian(rng), gaussian(rng), gaussian(rng)));
    const RigidFit fit = fit_rigid_transform(a, b);
    const RigidTransform horn = horn_fit(a, b);
    EXPECT_LT(rotation_distance(fit.b_from_a, horn), 1e-10);
    EXPECT_LT(translation_distance(fit.b_from_a, horn), 1e-10);
  }
}

TEST(RigidFit, AMirroredSetGetsAProperRotationNeverAReflection) {
  SplitMix64 rng(67);
  for (int trial = 0; trial < 100; ++trial) {
    // b is a mirror image of a (x ↦ −x, then a rigid motion): the best reflection would fit it
    // exactly; the fit must stay proper, and be the best proper one (Horn's).
    const RigidTransform motion = random_transform(rng);
    const std::vector<Vec3> a = random_points(rng, 5 + trial % 10);
    std::vector<Vec3> b;
    for (const Vec3& p : a) b.push_back(motion.apply(Vec3(-p.x(), p.y(), p.z())));
    const RigidFit fit = fit_rigid_transform(a, b);
    EXPECT_NEAR(fit.b_from_a.rotation.norm(), 1.0, 1e-12);
    EXPECT_NEAR(fit.b_from_a.rotation.toRotationMatrix().determinant(), 1.0, 1e-12);
    EXPECT_GT(fit.rms_m, 1e-3);  // no proper motion maps a set onto its mirror image
    const RigidTransform horn = horn_fit(a, b);
    double horn_sum = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) horn_sum += (horn.apply(a[i]) - b[i]).squaredNorm();
    EXPECT_NEAR(fit.rms_m, std::sqrt(horn_sum / static_cast<double>(a.size())), 1e-9);
  }
  // Planar points mirrored through their own plane are fitted exactly by a rotation (turning the
  // plane over); the reflection correction must find it.
  const std::vector<Vec3> planar = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 2, 0), Vec3(1, 3, 0)};
  std::vector<Vec3> flipped;
  for (const Vec3& p : planar) flipped.push_back(Vec3(p.x(), p.y(), -p.z()));
  const RigidFit plane = fit_rigid_transform(planar, flipped);
  EXPECT_LT(plane.rms_m, 1e-12);
  EXPECT_FALSE(plane.degenerate);
}

TEST(RigidFit, DegenerateInputsAreFlaggedNotNan) {
  const RigidFit none = fit_rigid_transform({}, {});
  EXPECT_TRUE(none.degenerate);
  EXPECT_LT(translation_distance(none.b_from_a, RigidTransform{}), 1e-15);
  EXPECT_EQ(none.rms_m, 0.0);
  const std::vector<Vec3> two = {Vec3(0, 0, 0), Vec3(1, 0, 0)};
  const std::vector<Vec3> moved = {Vec3(1, 1, 1), Vec3(2, 1, 1)};
  const RigidFit pair = fit_rigid_transform(two, moved);
  EXPECT_TRUE(pair.degenerate);
  EXPECT_LT(pair.rms_m, 1e-12);
  EXPECT_TRUE(pair.b_from_a.translation.allFinite());
  const std::vector<Vec3> line = {Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(2, 2, 2), Vec3(3, 3, 3)};
  EXPECT_TRUE(fit_rigid_transform(line, line).degenerate);
  const std::vector<Vec3> same(5, Vec3(1, 2, 3));
  const RigidFit point = fit_rigid_transform(same, same);
  EXPECT_TRUE(point.degenerate);
  EXPECT_TRUE(point.b_from_a.rotation.coeffs().allFinite());
}

}  // namespace
}  // namespace kinema::math
