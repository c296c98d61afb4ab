// Analytic IK: the planar two-link arm (lecture formulas, both solutions, reachability classes),
// the 3-D two-bone limb solve and the aim constraint, each checked by forward kinematics.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kinema/ik/two_bone.hpp"
#include "kinema/ik/two_link.hpp"
#include "kinema/math/random_rotation.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::ik {
namespace {

using math::Quat;
using math::Vec2;
using math::Vec3;

TEST(TwoLink, BothSolutionsReachTheTargetAndMirrorAboutTheLineToIt) {
  math::SplitMix64 rng(7);
  int reachable = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const double l1 = rng.uniform(0.1, 2.0);
    const double l2 = rng.uniform(0.1, 2.0);
    const double r = rng.uniform(0.0, 1.2 * (l1 + l2));
    const double phi = rng.uniform(-math::kPi, math::kPi);
    const Vec2 target(r * std::cos(phi), r * std::sin(phi));
    const TwoLinkResult result = solve_two_link(l1, l2, target);
    const bool inside = r < l1 + l2 && r > std::abs(l1 - l2);
    if (!inside) {
      EXPECT_NE(result.classification, TwoLinkClass::kReachable) << r;
      continue;
    }
    ASSERT_EQ(result.classification, TwoLinkClass::kReachable) << l1 << " " << l2 << " " << r;
    ASSERT_EQ(result.count, 2U);
    ++reachable;
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_LT((two_link_end(l1, l2, result.solutions[k]) - target).norm(),
                1e-12 * (1.0 + l1 + l2))
          << "solution " << k << " l1 " << l1 << " l2 " << l2 << " target " << target.transpose();
    }
    EXPECT_GT(result.solutions[0].theta2, 0.0);
    EXPECT_NEAR(result.solutions[1].theta2, -result.solutions[0].theta2, 1e-15);
    // Mirror images: θ1 + θ1' = 2 θ_T (mod 2π).
    const double sum = result.solutions[0].theta1 + result.solutions[1].theta1 -
                       2.0 * std::atan2(target.y(), target.x());
    EXPECT_NEAR(std::remainder(sum, 2.0 * math::kPi), 0.0, 1e-12);
    EXPECT_LT(result.closest_distance, 1e-12 * (1.0 + l1 + l2));
  }
  EXPECT_GT(reachable, 10000);
}

TEST(TwoLink, MatchesTheLectureFormulasOnceCorrected) {
  // θ1 = θ_T − acos((L1² + X² + Y² − L2²) / (2 L1 √(X² + Y²))), θ2 = π − acos((L1² + L2² − X² − Y²)
  // / (2 L1 L2)).
  math::SplitMix64 rng(3);
  for (int trial = 0; trial < 1000; ++trial) {
    const double l1 = rng.uniform(0.5, 1.5);
    const double l2 = rng.uniform(0.5, 1.5);
    const double r = rng.uniform(std::abs(l1 - l2) + 0.01, l1 + l2 - 0.01);
    const double phi = rng.uniform(-math::kPi, math::kPi);
    const Vec2 target(r * std::cos(phi), r * std::sin(phi));
    const double r2 = target.squaredNorm();
    const double theta_t = std::atan2(target.y(), target.x());
    const double theta1 =
        theta_t - std::acos((l1 * l1 + r2 - l2 * l2) / (2.0 * l1 * std::sqrt(r2)));
    const double theta2 = math::kPi - std::acos((l1 * l1 + l2 * l2 - r2) / (2.0 * l1 * l2));
    const TwoLinkResult result = solve_two_link(l1, l2, target);
    EXPECT_NEAR(std::remainder(result.solutions[0].theta1 - theta1, 2.0 * math::kPi), 0.0, 1e-9);
    EXPECT_NEAR(result.solutions[0].theta2, theta2, 1e-9);
  }
  // The slide's θ2 line with (X² + Y²)^{1/2} misses the target: keep that fact visible.
  const double l1 = 1.0;
  const double l2 = 1.0;
  const Vec2 target(1.2, 0.7);
  const double wrong = math::kPi - std::acos((l1 * l1 + l2 * l2 - target.norm()) / (2.0 * l1 * l2));
  EXPECT_GT(std::abs(wrong - solve_two_link(l1, l2, target).solutions[0].theta2), 0.1);
}

TEST(TwoLink, ClassifiesTheBoundariesAndGivesTheClosestPoseOutside) {
  // Outer circle: stretched, one solution.
  TwoLinkResult r = solve_two_link(1.0, 0.5, Vec2(0.0, 1.5));
  EXPECT_EQ(r.classification, TwoLinkClass::kBoundary);
  ASSERT_EQ(r.count, 1U);
  EXPECT_NEAR(r.solutions[0].theta1, math::kPi / 2, 1e-15);
  EXPECT_EQ(r.solutions[0].theta2, 0.0);
  // Inner circle: folded.
  r = solve_two_link(1.0, 0.5, Vec2(-0.5, 0.0));
  EXPECT_EQ(r.classification, TwoLinkClass::kBoundary);
  EXPECT_LT((two_link_end(1.0, 0.5, r.solutions[0]) - Vec2(-0.5, 0.0)).norm(), 1e-15);
  r = solve_two_link(0.5, 1.0, Vec2(0.0, -0.5));  // L2 > L1: link 1 points away from the target
  EXPECT_EQ(r.classification, TwoLinkClass::kBoundary);
  EXPECT_LT((two_link_end(0.5, 1.0, r.solutions[0]) - Vec2(0.0, -0.5)).norm(), 1e-15);
  // Too far: stretched towards it, the gap reported.
  r = solve_two_link(1.0, 0.5, Vec2(3.0, 4.0));
  EXPECT_EQ(r.classification, TwoLinkClass::kUnreachable);
  EXPECT_EQ(r.count, 0U);
  EXPECT_NEAR(r.closest_distance, 5.0 - 1.5, 1e-14);
  EXPECT_NEAR(r.closest.theta1, std::atan2(4.0, 3.0), 1e-15);
  // Too near: folded towards it.
  r = solve_two_link(1.0, 0.5, Vec2(0.0, 0.2));
  EXPECT_EQ(r.classification, TwoLinkClass::kUnreachable);
  EXPECT_NEAR(r.closest_distance, 0.3, 1e-14);
  EXPECT_NEAR((r.closest_point - Vec2(0.0, 0.5)).norm(), 0.0, 1e-14);
  r = solve_two_link(0.4, 1.0, Vec2(0.1, 0.0));
  EXPECT_EQ(r.classification, TwoLinkClass::kUnreachable);
  EXPECT_NEAR((r.closest_point - Vec2(0.6, 0.0)).norm(), 0.0, 1e-14);
  // Equal links and the origin: the inner circle has shrunk to the target.
  r = solve_two_link(1.0, 1.0, Vec2(0.0, 0.0));
  EXPECT_EQ(r.classification, TwoLinkClass::kBoundary);
  EXPECT_LT(two_link_end(1.0, 1.0, r.solutions[0]).norm(), 1e-15);
}

// A random limb: start at a, a mid joint and an end with random bone lengths and bend.
struct Limb {
  Vec3 start, mid, end;
};
Limb random_limb(math::SplitMix64& rng) {
  Limb limb;
  limb.start = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  const math::Quat r1 = math::random_rotation(rng);
  const math::Quat r2 = math::random_rotation(rng);
  limb.mid = limb.start + r1 * Vec3(rng.uniform(0.2, 0.6), 0, 0);
  limb.end = limb.mid + r2 * Vec3(rng.uniform(0.2, 0.6), 0, 0);
  return limb;
}

TEST(TwoBone, ReachesKeepsBoneLengthsAndBendsTowardsThePoleOrAway) {
  math::SplitMix64 rng(11);
  for (int trial = 0; trial < 5000; ++trial) {
    const Limb limb = random_limb(rng);
    const double l1 = (limb.mid - limb.start).norm();
    const double l2 = (limb.end - limb.mid).norm();
    const Vec3 direction = math::random_rotation(rng) * Vec3::UnitX();
    const double d = rng.uniform(std::abs(l1 - l2) + 1e-3, l1 + l2 - 1e-3);
    const Vec3 target = limb.start + d * direction;
    const Vec3 pole = math::random_rotation(rng) * Vec3::UnitX();
    const TwoBoneResult result =
        solve_two_bone(limb.start, limb.mid, limb.end, target, {.pole = pole});
    ASSERT_TRUE(result.reached) << trial;
    const Vec3 side = pole - pole.dot(direction) * direction;
    for (std::size_t k = 0; k < 2; ++k) {
      const TwoBoneSolution& s = result.solutions[k];
      // Applying the corrections as rotations about the joints reproduces the reported positions.
      const Vec3 mid = limb.start + s.start_correction * (limb.mid - limb.start);
      const Vec3 end = mid + s.mid_correction * (s.start_correction * (limb.end - limb.mid));
      EXPECT_LT((mid - s.mid_position).norm(), 1e-12);
      EXPECT_LT((end - target).norm(), 1e-9) << trial << " solution " << k;
      EXPECT_NEAR((mid - limb.start).norm(), l1, 1e-12);
      EXPECT_NEAR((end - mid).norm(), l2, 1e-12);
      // The mid joint lies in the plane of the target line and the pole, on the pole's side for 0.
      const Vec3 normal = direction.cross(side).normalized();
      EXPECT_NEAR((mid - limb.start).dot(normal), 0.0, 1e-9);
      const double towards = (mid - limb.start).dot(side);
      if (k == 0) {
        EXPECT_GE(towards, -1e-12);
      } else {
        EXPECT_LE(towards, 1e-12);
      }
    }
  }
}

TEST(TwoBone, AStraightLimbAndPartialWeightsTakeTheGeneralPath) {
  // A fully stretched limb has no bend plane of its own; the pole gives it one.
  const Vec3 a(0, 0, 0);
  const Vec3 b(0.3, 0, 0);
  const Vec3 c(0.55, 0, 0);
  const Vec3 target(0.2, 0.3, 0.1);
  const TwoBoneResult r = solve_two_bone(a, b, c, target, {.pole = Vec3::UnitZ()});
  ASSERT_TRUE(r.reached);
  for (const auto& s : r.solutions) {
    EXPECT_LT((s.end_position - target).norm(), 1e-12);
    EXPECT_NEAR((s.mid_position - a).norm(), 0.3, 1e-12);
    EXPECT_NEAR((s.end_position - s.mid_position).norm(), 0.25, 1e-12);
  }
  // Half weight: the corrections are half-way slerps, so the end lies strictly between.
  const Vec3 bent(0.3, 0.2, 0.0);
  const TwoBoneResult half = solve_two_bone(a, bent, bent + Vec3(0.2, -0.1, 0), target,
                                            {.pole = Vec3::UnitZ(), .weight = 0.5});
  const TwoBoneResult full =
      solve_two_bone(a, bent, bent + Vec3(0.2, -0.1, 0), target, {.pole = Vec3::UnitZ()});
  EXPECT_FALSE(half.reached);
  EXPECT_NEAR(half.solutions[0].start_correction.angularDistance(Quat::Identity()),
              0.5 * full.solutions[0].start_correction.angularDistance(Quat::Identity()), 1e-12);
}

TEST(TwoBone, UnreachableStretchesSoftIkEasesAndDegenerateInputIsHarmless) {
  const Vec3 a(0, 0, 0);
  const Vec3 b(0.3, 0.1, 0);
  const Vec3 c(0.6, 0, 0);
  const double reach = (b - a).norm() + (c - b).norm();
  TwoBoneResult far = solve_two_bone(a, b, c, Vec3(0, 2, 0));
  EXPECT_FALSE(far.reached);
  EXPECT_NEAR(far.distance, 2.0 - reach, 1e-12);
  EXPECT_LT((far.solutions[0].end_position - Vec3(0, reach, 0)).norm(), 1e-12);
  // Soft IK: at 99 % of full reach with soften 0.9 the end stays short of the target, smoothly.
  const Vec3 near_full(0, 0.99 * reach, 0);
  const TwoBoneResult soft = solve_two_bone(a, b, c, near_full, {.soften = 0.9});
  EXPECT_FALSE(soft.reached);
  const double reached = soft.solutions[0].end_position.norm();
  EXPECT_LT(reached, 0.99 * reach);
  EXPECT_GT(reached, 0.9 * reach);
  const double expected =
      0.9 * reach + 0.1 * reach * (1.0 - std::exp(-(0.09 * reach) / (0.1 * reach)));
  EXPECT_NEAR(reached, expected, 1e-12);
  // Weight 0 leaves the limb as it is.
  const TwoBoneResult none = solve_two_bone(a, b, c, Vec3(0, 0.5, 0), {.weight = 0.0});
  EXPECT_LT((none.solutions[0].end_position - c).norm(), 1e-15);
  // Zero-length bone, target on the start, NaN: identities, no NaN.
  for (const TwoBoneResult& r :
       {solve_two_bone(a, a, c, Vec3(0, 0.5, 0)), solve_two_bone(a, b, c, a),
        solve_two_bone(a, b, c, Vec3(std::nan(""), 0, 0))}) {
    EXPECT_FALSE(r.reached);
    EXPECT_TRUE(r.solutions[0].start_correction.coeffs().allFinite());
    EXPECT_EQ(r.solutions[0].start_correction.w(), 1.0);
  }
}

// shoulder (ball) – elbow (ball) – wrist (site) along +x.
skeleton::Skeleton arm() {
  skeleton::SkeletonDesc desc;
  desc.joints.push_back({.name = "shoulder", .articulation = skeleton::BallJoint{}});
  desc.joints.push_back({.name = "elbow",
                         .parent = "shoulder",
                         .offset = {.translation = Vec3(0.3, 0, 0)},
                         .articulation = skeleton::BallJoint{}});
  desc.joints.push_back({.name = "wrist",
                         .parent = "elbow",
                         .offset = {.translation = Vec3(0.25, 0, 0)},
                         .articulation = skeleton::FixedJoint{},
                         .is_site = true});
  return skeleton::Skeleton::build(desc).value();
}

TEST(TwoBone, OnAPoseBothBendsPutTheWristOnTheTarget) {
  const skeleton::Skeleton s = arm();
  const auto shoulder = s.find("shoulder");
  const auto elbow = s.find("elbow");
  const auto wrist = s.find("wrist");
  for (int bend = 0; bend < 2; ++bend) {
    std::vector<double> q = skeleton::rest_pose(s);
    q[4] = std::cos(0.3);  // a slightly bent elbow about z
    q[7] = std::sin(0.3);
    const Vec3 target(0.2, 0.3, 0.1);
    const auto result =
        solve_two_bone(s, q, shoulder, elbow, wrist, target, {.pole = Vec3(0, 0, -1)}, bend);
    ASSERT_TRUE(result) << result.error().to_string();
    EXPECT_TRUE(result->reached);
    std::vector<math::RigidTransform> world(s.joint_count());
    skeleton::forward_kinematics(s, q, world);
    EXPECT_LT((world[wrist.index()].translation - target).norm(), 1e-12) << bend;
    EXPECT_LT((world[elbow.index()].translation -
               result->solutions[static_cast<std::size_t>(bend)].mid_position)
                  .norm(),
              1e-12);
  }
  std::vector<double> q = skeleton::rest_pose(s);
  EXPECT_FALSE(solve_two_bone(s, q, elbow, shoulder, wrist, Vec3::Zero()));
  EXPECT_FALSE(solve_two_bone(s, q, shoulder, elbow, wrist, Vec3::Zero(), {}, 2));
}

TEST(Aim, PointsTheForwardAxisAtTheTargetWithUpInPlane) {
  math::SplitMix64 rng(5);
  for (int trial = 0; trial < 2000; ++trial) {
    const math::RigidTransform joint{math::random_rotation(rng),
                                     Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 0)};
    const Vec3 target(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));
    const Vec3 up = Vec3::UnitY();
    const bool offset = trial % 2 == 1;
    const AimOptions options{.forward_in_joint = Vec3::UnitZ(),
                             .up_in_joint = Vec3::UnitY(),
                             .up = up,
                             .offset_in_joint = offset ? Vec3(0.0, 0.05, 0.02) : Vec3::Zero()};
    const math::Quat rotation = aim_correction(joint, target, options) * joint.rotation;
    const Vec3 from = joint.translation + rotation * options.offset_in_joint;
    const Vec3 forward = rotation * Vec3::UnitZ();
    EXPECT_GT(forward.dot((target - from).normalized()), 1.0 - 1e-10) << trial;
    // The joint's up axis lies in the plane of forward and world up, on up's side.
    const Vec3 joint_up = rotation * Vec3::UnitY();
    EXPECT_NEAR(joint_up.dot(forward.cross(up).normalized()), 0.0, 1e-9);
    EXPECT_GT(joint_up.dot(up), -1e-12);
  }
  // On a pose.
  const skeleton::Skeleton s = arm();
  std::vector<double> q = skeleton::rest_pose(s);
  const Vec3 target(1, 2, 3);
  ASSERT_TRUE(solve_aim(s, q, s.find("elbow"), target, {.forward_in_joint = Vec3::UnitX()}));
  std::vector<math::RigidTransform> world(s.joint_count());
  skeleton::forward_kinematics(s, q, world);
  const Vec3 hand =
      world[s.find("wrist").index()].translation - world[s.find("elbow").index()].translation;
  EXPECT_GT(
      hand.normalized().dot((target - world[s.find("elbow").index()].translation).normalized()),
      1.0 - 1e-12);
}

}  // namespace
}  // namespace kinema::ik
