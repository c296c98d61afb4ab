// Iterative IK: every method on chains with known answers, limits, statuses, null-space goals,
// priorities, determinism, and the round trips of the issue (10,000 seeded random in-limit poses
// of UR5, Panda and the CMU limbs: target = FK(q), solved from a fixed mid-range seed).
#include "kinema/ik/solve.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "kinema_test/allocations.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/reduced.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/ik/two_bone.hpp"
#include "kinema/ik/two_link.hpp"
#include "kinema/ik/workspace.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/io/urdf.hpp"
#include "kinema/math/axis_angle.hpp"
#include "kinema/math/random_rotation.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/jacobian.hpp"
#include "kinema/skeleton/pose.hpp"

KINEMA_TEST_COUNT_MALLOC()

namespace kinema::ik {
namespace {

using math::Vec3;
using skeleton::JointId;
using skeleton::Skeleton;

// A planar arm of revolute joints about z with the given lengths, limits ± limit, a tip site.
Skeleton planar_arm(const std::vector<double>& lengths, double limit = 0.0) {
  skeleton::SkeletonDesc desc;
  std::string parent;
  double offset = 0.0;
  for (std::size_t k = 0; k < lengths.size(); ++k) {
    skeleton::JointDesc joint{.name = std::string("j").append(std::to_string(k)),
                              .parent = parent,
                              .offset = {.translation = Vec3(offset, 0, 0)},
                              .articulation = skeleton::RevoluteJoint{Vec3::UnitZ()}};
    if (limit > 0.0) joint.limits = {{-limit, limit}};
    desc.joints.push_back(joint);
    parent = joint.name;
    offset = lengths[k];
  }
  desc.joints.push_back({.name = "tip",
                         .parent = parent,
                         .offset = {.translation = Vec3(offset, 0, 0)},
                         .is_site = true});
  return Skeleton::build(desc).value();
}

// A 3-D arm: ball shoulder, ball elbow, ball wrist, tip.
Skeleton ball_arm() {
  skeleton::SkeletonDesc desc;
  desc.joints.push_back({.name = "shoulder", .articulation = skeleton::BallJoint{}});
  desc.joints.push_back({.name = "elbow",
                         .parent = "shoulder",
                         .offset = {.translation = Vec3(0.3, 0, 0)},
                         .articulation = skeleton::BallJoint{}});
  desc.joints.push_back({.name = "wrist",
                         .parent = "elbow",
                         .offset = {.translation = Vec3(0.25, 0, 0)},
                         .articulation = skeleton::BallJoint{}});
  desc.joints.push_back({.name = "tip",
                         .parent = "wrist",
                         .offset = {.translation = Vec3(0.08, 0, 0)},
                         .is_site = true});
  return Skeleton::build(desc).value();
}

std::vector<math::RigidTransform> fk(const Skeleton& s, std::span<const double> q) {
  std::vector<math::RigidTransform> world(s.joint_count());
  skeleton::forward_kinematics(s, q, world);
  return world;
}

constexpr IkMethod kAllMethods[] = {
    IkMethod::kTranspose,          IkMethod::kPseudoInverse, IkMethod::kDls,   IkMethod::kSdls,
    IkMethod::kLevenbergMarquardt, IkMethod::kCcd,           IkMethod::kFabrik};

TEST(IkSolve, EveryMethodReachesPositionTargetsOfAPlanarArmAndAgreesWithTheAnalyticSolution) {
  const Skeleton s = planar_arm({0.5, 0.4});
  const JointId tip = s.find("tip");
  math::SplitMix64 rng(21);
  for (const IkMethod method : kAllMethods) {
    int converged = 0;
    for (int trial = 0; trial < 50; ++trial) {
      const double r = rng.uniform(0.2, 0.85);
      const double phi = rng.uniform(-math::kPi, math::kPi);
      const Vec3 target(r * std::cos(phi), r * std::sin(phi), 0.0);
      std::vector<double> q = {0.3, 0.5};
      const IkTarget goal{.effector = tip, .position = target};
      const IkResult result =
          solve_ik(s, std::span(&goal, 1), q, {.method = method, .max_iterations = 5000});
      const double error = (fk(s, q)[tip.index()].translation - target).norm();
      EXPECT_NEAR(error, result.position_error_m, 1e-15);
      if (result.status != IkStatus::kConverged) continue;
      ++converged;
      EXPECT_LE(result.position_error_m, 1e-6) << to_string(method);
      // The analytic answer: one of the two solutions (θ2 sign), angles equal mod 2π.
      const TwoLinkResult analytic = solve_two_link(0.5, 0.4, target.head<2>());
      bool matches = false;
      for (std::size_t k = 0; k < analytic.count; ++k) {
        matches =
            matches ||
            (std::abs(std::remainder(q[0] - analytic.solutions[k].theta1, 2 * math::kPi)) < 1e-4 &&
             std::abs(std::remainder(q[1] - analytic.solutions[k].theta2, 2 * math::kPi)) < 1e-4);
      }
      EXPECT_TRUE(matches) << to_string(method) << " q " << q[0] << " " << q[1];
    }
    EXPECT_GE(converged, 48) << to_string(method);
  }
}

TEST(IkSolve, EveryMethodSolvesASixDTargetOnABallArm) {
  const Skeleton s = ball_arm();
  const JointId tip = s.find("tip");
  math::SplitMix64 rng(4);
  for (const IkMethod method : kAllMethods) {
    int converged = 0;
    for (int trial = 0; trial < 30; ++trial) {
      std::vector<double> truth = skeleton::rest_pose(s);
      for (int j = 0; j < 3; ++j) {
        const math::Quat r = math::random_rotation(rng);
        truth[static_cast<std::size_t>(4 * j)] = r.w();
        truth[static_cast<std::size_t>(4 * j + 1)] = r.x();
        truth[static_cast<std::size_t>(4 * j + 2)] = r.y();
        truth[static_cast<std::size_t>(4 * j + 3)] = r.z();
      }
      const auto world = fk(s, truth);
      const IkTarget goal{.effector = tip,
                          .position = world[tip.index()].translation,
                          .orientation = world[tip.index()].rotation};
      std::vector<double> q = skeleton::rest_pose(s);
      const IkResult result =
          solve_ik(s, std::span(&goal, 1), q, {.method = method, .max_iterations = 20000});
      if (result.status == IkStatus::kConverged) ++converged;
      const TargetError e = target_error(fk(s, q), goal);
      EXPECT_NEAR(e.position_m, result.position_error_m, 1e-12);
      EXPECT_NEAR(e.orientation_rad, result.orientation_error_rad, 1e-9);
    }
    EXPECT_GE(converged, method == IkMethod::kTranspose ? 20 : 29) << to_string(method);
  }
}

TEST(IkSolve, UnreachableTargetsEndStretchedAtTheClosestPoint) {
  const Skeleton s = planar_arm({0.5, 0.4});
  const JointId tip = s.find("tip");
  const Vec3 target(2.0, 1.0, 0.0);
  for (const IkMethod method : kAllMethods) {
    std::vector<double> q = {0.3, 0.5};
    const IkTarget goal{.effector = tip, .position = target};
    const IkResult result = solve_ik(s, std::span(&goal, 1), q,
                                     {.method = method, .max_iterations = 3000, .max_restarts = 2});
    // Damped least squares slows down at the stretched (singular) pose it approaches: it may end
    // on the budget, a little short of the closest point.
    const bool slow = method == IkMethod::kDls;
    EXPECT_TRUE(result.status == IkStatus::kReachedClosest ||
                result.status == IkStatus::kSingular ||
                (slow && result.status == IkStatus::kBudgetExhausted))
        << to_string(method) << " " << to_string(result.status);
    EXPECT_NEAR(result.position_error_m, target.norm() - 0.9, slow ? 1e-3 : 1e-5)
        << to_string(method);
    EXPECT_TRUE(std::isfinite(q[0]) && std::isfinite(q[1]));
  }
  // A target on a joint nobody can move: nothing to solve with.
  std::vector<double> q = {0.0, 0.0};
  const IkTarget fixed{.effector = s.find("j0"), .position = Vec3(1, 1, 0)};
  const IkResult none = solve_ik(s, std::span(&fixed, 1), q, {.root = s.find("j1")});
  EXPECT_EQ(none.status, IkStatus::kSingular);
  EXPECT_TRUE(none.singular);
  // NaN targets are refused, q untouched.
  q = {0.1, 0.2};
  const IkTarget bad{.effector = tip, .position = Vec3(std::nan(""), 0, 0)};
  EXPECT_EQ(solve_ik(s, std::span(&bad, 1), q).status, IkStatus::kSingular);
  EXPECT_EQ(q[0], 0.1);
}

TEST(IkSolve, LimitsAlwaysHoldAndTheMaxChangeBoundsEachFrame) {
  const Skeleton s = planar_arm({0.3, 0.3, 0.3, 0.3}, 1.0);
  const JointId tip = s.find("tip");
  math::SplitMix64 rng(8);
  for (const IkMethod method : kAllMethods) {
    for (int trial = 0; trial < 40; ++trial) {
      const Vec3 target(rng.uniform(-1.3, 1.3), rng.uniform(-1.3, 1.3), 0.0);
      std::vector<double> q = {0.1, -0.2, 0.3, 0.0};
      const IkTarget goal{.effector = tip, .position = target};
      const IkResult result =
          solve_ik(s, std::span(&goal, 1), q, {.method = method, .max_iterations = 2000});
      EXPECT_TRUE(skeleton::within_limits(s, q, 1e-12)) << to_string(method);
      for (const double v : q) EXPECT_TRUE(std::isfinite(v));
      EXPECT_TRUE(std::isfinite(result.position_error_m));
    }
  }
  // Animation: each DOF moves at most 0.05 from the previous frame.
  std::vector<double> q = {0.0, 0.0, 0.0, 0.0};
  const std::vector<double> start = q;
  const std::vector<double> max_change(4, 0.05);
  const IkTarget goal{.effector = tip, .position = Vec3(0.0, 1.0, 0.0)};
  const IkResult result = solve_ik(s, std::span(&goal, 1), q, {.max_change = max_change});
  EXPECT_NE(result.status, IkStatus::kConverged);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_LE(std::abs(q[k] - start[k]), 0.05 + 1e-15);
}

TEST(IkSolve, NullSpaceGoalsMoveOnlyWhereTheTargetLeavesFreedom) {
  // Four links in the plane for a position target: two redundant DOFs.
  const Skeleton s = planar_arm({0.3, 0.3, 0.3, 0.3}, 2.5);
  const JointId tip = s.find("tip");
  const IkTarget goal{.effector = tip, .position = Vec3(0.6, 0.5, 0.0)};
  const std::vector<double> rest = {0.0, 0.0, 0.0, 0.0};
  for (const IkMethod method :
       {IkMethod::kPseudoInverse, IkMethod::kDls, IkMethod::kSdls, IkMethod::kLevenbergMarquardt}) {
    std::vector<double> plain = {1.2, -1.0, 1.4, -0.3};
    std::vector<double> pulled = plain;
    const IkResult a =
        solve_ik(s, std::span(&goal, 1), plain, {.method = method, .max_iterations = 200});
    // Keep iterating after convergence on the null-space goal: tolerance 0 for position means the
    // solver runs its budget; use a tight tolerance and many iterations instead.
    const IkResult b = solve_ik(s, std::span(&goal, 1), pulled,
                                {.method = method,
                                 .position_tolerance_m = 1e-13,
                                 .max_iterations = 400,
                                 .iterations_per_attempt = 400,
                                 .max_restarts = 0,
                                 .rest_pose = rest,
                                 .rest_weight = 0.2});
    ASSERT_EQ(a.status, IkStatus::kConverged) << to_string(method);
    EXPECT_LE(b.position_error_m, 1e-6) << to_string(method);
    double plain_norm = 0.0;
    double pulled_norm = 0.0;
    for (std::size_t k = 0; k < 4; ++k) {
      plain_norm += plain[k] * plain[k];
      pulled_norm += pulled[k] * pulled[k];
    }
    EXPECT_LT(pulled_norm, plain_norm) << to_string(method);
  }
}

TEST(IkSolve, StrictPrioritiesMeetTheFirstTargetExactlyWhenTheyConflict) {
  const Skeleton s = planar_arm({0.3, 0.3, 0.3, 0.3});
  const IkTarget goals[] = {
      {.effector = s.find("tip"), .position = Vec3(0.8, 0.3, 0.0), .priority = 0},
      {.effector = s.find("j2"),
       .position = Vec3(-0.5, 0.5, 0.0),
       .priority = 1},  // cannot hold as well
  };
  for (const IkMethod method : {IkMethod::kPseudoInverse, IkMethod::kDls}) {
    std::vector<double> q = {0.2, 0.2, 0.2, 0.2};
    const IkResult result =
        solve_ik(s, goals, q, {.method = method, .max_iterations = 300, .max_restarts = 0});
    const auto world = fk(s, q);
    EXPECT_LT(target_error(world, goals[0]).position_m, 1e-6) << to_string(method);
    EXPECT_GT(target_error(world, goals[1]).position_m, 0.05);
    EXPECT_NE(result.status, IkStatus::kConverged);
  }
}

TEST(IkSolve, AWallClockBudgetEndsAnEndlessSolve) {
  // An unreachable tolerance and no iteration cap: only max_seconds can end it.
  const Skeleton s = ball_arm();
  const IkTarget goal{.effector = s.find("tip"),
                      .position = Vec3(0.2, 0.4, -0.1),
                      .orientation = math::Quat(Eigen::AngleAxisd(1.0, Vec3::UnitZ()))};
  std::vector<double> q = skeleton::rest_pose(s);
  const auto start = std::chrono::steady_clock::now();
  const IkResult result = solve_ik(s, std::span(&goal, 1), q,
                                   {.method = IkMethod::kTranspose,
                                    .position_tolerance_m = 0.0,
                                    .orientation_tolerance_rad = 0.0,
                                    .max_iterations = 1 << 30,
                                    .max_restarts = 1 << 30,
                                    .max_seconds = 0.05});
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(elapsed, 10.0);  // functional (it stopped), not a timing claim
  EXPECT_NE(result.status, IkStatus::kConverged);
  EXPECT_GT(result.iterations, 0);
  EXPECT_TRUE(skeleton::within_limits(s, q));
}

TEST(IkSolve, IsDeterministicForASeedAndWarmStartsFast) {
  const Skeleton s = ball_arm();
  const IkTarget goal{.effector = s.find("tip"), .position = Vec3(0.2, 0.4, -0.1)};
  std::vector<double> a = skeleton::rest_pose(s);
  std::vector<double> b = a;
  const IkResult ra = solve_ik(s, std::span(&goal, 1), a, {.seed = 99});
  const IkResult rb = solve_ik(s, std::span(&goal, 1), b, {.seed = 99});
  EXPECT_EQ(a, b);
  EXPECT_EQ(ra.iterations, rb.iterations);
  // A target moved by 1 mm from a solved pose: a warm start converges in a few iterations.
  IkTarget moved = goal;
  *moved.position += Vec3(0.001, 0, 0);
  const IkResult warm = solve_ik(s, std::span(&moved, 1), a);
  EXPECT_EQ(warm.status, IkStatus::kConverged);
  EXPECT_LE(warm.iterations, 5);
}

TEST(IkSolve, FullBodyBothHandsAndFeetOnTheCmuSkeleton) {
  const auto motion =
      io::read_bvh(kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh");
  ASSERT_TRUE(motion) << motion.error().to_string();
  const Skeleton& s = motion->skeleton;
  std::vector<double> q(motion->frame(30).begin(), motion->frame(30).end());
  const auto world = fk(s, q);
  // Hands 10 cm forward and up, feet kept where they are, the head turned: five targets at once.
  std::vector<IkTarget> goals;
  // (emplace_back and member assignment: GCC 12's sanitizer build flags moving an empty
  // optional<Quat> as maybe-uninitialised.)
  for (const char* hand : {"LeftHand", "RightHand"}) {
    IkTarget& goal = goals.emplace_back();
    goal.effector = s.find(hand);
    goal.position = world[s.find(hand).index()].translation + Vec3(0, 2, 4);
  }
  for (const char* foot : {"LeftFoot", "RightFoot"}) {
    IkTarget& goal = goals.emplace_back();
    goal.effector = s.find(foot);
    goal.position = world[s.find(foot).index()].translation;
    goal.orientation = world[s.find(foot).index()].rotation;
  }
  // Look-at: the head's orientation that aims its +z axis at a point ahead and to the side (aim
  // constraint), as a lower-priority orientation target.
  const auto& head = world[s.find("Head").index()];
  const Vec3 look_at = head.translation + Vec3(20, -5, 40);
  const math::Quat turned =
      aim_correction(head, look_at, {.forward_in_joint = Vec3::UnitZ()}) * head.rotation;
  IkTarget& look = goals.emplace_back();
  look.effector = s.find("Head");
  look.orientation = turned;
  look.priority = 1;
  for (const IkMethod method : {IkMethod::kLevenbergMarquardt, IkMethod::kDls, IkMethod::kCcd}) {
    std::vector<double> solved = q;
    const IkResult result = solve_ik(s, goals, solved,
                                     {.method = method,
                                      .position_tolerance_m = 1e-4,
                                      .orientation_tolerance_rad = 1e-4,
                                      .max_iterations = 3000});
    EXPECT_EQ(result.status, IkStatus::kConverged)
        << to_string(method) << " " << to_string(result.status) << " " << result.position_error_m
        << " " << result.orientation_error_rad;
  }
}

// The round trips of the issue.
struct Chain {
  std::string name;
  Skeleton skeleton;
  JointId root, effector;
  bool orientation = true;
};

double round_trip_success(const Chain& chain, int samples, IkMethod method,
                          double* median_iterations) {
  const Skeleton& s = chain.skeleton;
  math::SplitMix64 rng(2026);
  IkScratch scratch = make_ik_scratch(s);
  // The movable DOFs: root → effector.
  std::vector<int> dofs;
  for (JointId j = chain.effector; j.valid(); j = s.parent(j)) {
    for (int d = 0; d < s.dof_count(j); ++d) dofs.push_back(s.dof_begin(j) + d);
    if (j == chain.root) break;
  }
  std::vector<double> seed = skeleton::rest_pose(s);
  const auto limits = s.dof_limits();
  for (const int d : dofs) {
    const JointId j = s.joint_of_dof(d);
    const auto at = static_cast<std::size_t>(s.position_begin(j) + d - s.dof_begin(j));
    const auto& l = limits[static_cast<std::size_t>(d)];
    seed[at] = std::isfinite(l.lower) && std::isfinite(l.upper) ? 0.5 * (l.lower + l.upper) : 0.0;
  }
  int success = 0;
  std::vector<int> iterations;
  std::vector<double> truth(seed.size());
  std::vector<math::RigidTransform> world(s.joint_count());
  for (int sample = 0; sample < samples; ++sample) {
    truth = seed;
    for (const int d : dofs) {
      const JointId j = s.joint_of_dof(d);
      const auto at = static_cast<std::size_t>(s.position_begin(j) + d - s.dof_begin(j));
      const auto& l = limits[static_cast<std::size_t>(d)];
      truth[at] = std::isfinite(l.lower) && std::isfinite(l.upper)
                      ? rng.uniform(l.lower, l.upper)
                      : rng.uniform(-0.5 * math::kPi, 0.5 * math::kPi);
    }
    skeleton::forward_kinematics(s, truth, world);
    IkTarget goal{.effector = chain.effector,
                  .position = world[chain.effector.index()].translation};
    if (chain.orientation) goal.orientation = world[chain.effector.index()].rotation;
    std::vector<double> q = seed;
    const IkResult result =
        solve_ik(s, std::span(&goal, 1), q, {.method = method, .root = chain.root}, scratch);
    EXPECT_TRUE(skeleton::within_limits(s, q, 1e-12));
    skeleton::forward_kinematics(s, q, world);
    const TargetError e = target_error(world, goal);
    const bool ok = e.position_m <= 1e-6 && e.orientation_rad <= 1e-6;
    EXPECT_EQ(ok, result.status == IkStatus::kConverged) << chain.name << " sample " << sample;
    success += ok ? 1 : 0;
    if (!ok && std::getenv("KINEMA_IK_DEBUG")) {
      std::printf("  fail %d: %s it %d restarts %d pos %.3g ori %.3g\n", sample,
                  std::string(to_string(result.status)).c_str(), result.iterations, result.restarts,
                  e.position_m, e.orientation_rad);
    }
    iterations.push_back(result.iterations);
  }
  std::nth_element(iterations.begin(), iterations.begin() + samples / 2, iterations.end());
  *median_iterations = iterations[static_cast<std::size_t>(samples / 2)];
  return static_cast<double>(success) / samples;
}

TEST(IkRoundTrip, TenThousandRandomPosesOfTheCmuArmsAndLegs) {
  const auto motion =
      io::read_bvh(kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh");
  ASSERT_TRUE(motion) << motion.error().to_string();
  const Skeleton& s = motion->skeleton;
  for (const auto& [root, effector] :
       {std::pair{"LeftArm", "LeftHand"}, std::pair{"RightArm", "RightHand"},
        std::pair{"LeftUpLeg", "LeftFoot"}, std::pair{"RightUpLeg", "RightFoot"}}) {
    const Chain chain{std::string(root).append("→").append(effector), s, s.find(root),
                      s.find(effector)};
    double median = 0.0;
    // 10 000 poses (2 000 under the sanitizers: the same claim on the first of them).
    const double success = round_trip_success(chain, kinema::test::test_size(10000, 2000),
                                              IkMethod::kLevenbergMarquardt, &median);
    EXPECT_GE(success, 0.999) << chain.name;
    std::printf("[ round trip ] %s: %.2f %% converged, median %.0f iterations\n",
                chain.name.c_str(), 100 * success, median);
  }
}

TEST(IkRoundTrip, TenThousandRandomPosesOfUr5AndPanda) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "robots_urdf" / "example-robot-data";
  for (const auto& [file, root, effector] :
       {std::tuple{"ur_description/urdf/ur5_robot.urdf", "base_link", "tool0"},
        std::tuple{"panda_description/urdf/panda.urdf", "panda_link0", "panda_hand_tcp"}}) {
    const auto robot = io::read_urdf(dir / file);
    ASSERT_TRUE(robot) << robot.error().to_string();
    const Chain chain{file, robot->skeleton, robot->skeleton.find(root),
                      robot->skeleton.find(effector)};
    ASSERT_TRUE(chain.effector.valid());
    double median = 0.0;
    // 10 000 poses (2 000 under the sanitizers: the same claim on the first of them).
    const double success = round_trip_success(chain, kinema::test::test_size(10000, 2000),
                                              IkMethod::kLevenbergMarquardt, &median);
    EXPECT_GE(success, 0.999) << chain.name;
    std::printf("[ round trip ] %s: %.2f %% converged, median %.0f iterations\n", file,
                100 * success, median);
  }
}

TEST(IkJacobian, MatchesFiniteDifferencesOnTheRobotChains) {
  // The solvers' Jacobian (skeleton::jacobian, [v; ω] of the tool) against central differences
  // of forward kinematics, on the URDF chains the round trips use.
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "robots_urdf" / "example-robot-data";
  for (const auto& [file, effector] :
       {std::pair{"ur_description/urdf/ur5_robot.urdf", "tool0"},
        std::pair{"panda_description/urdf/panda.urdf", "panda_hand_tcp"}}) {
    const auto robot = io::read_urdf(dir / file);
    ASSERT_TRUE(robot) << robot.error().to_string();
    const Skeleton& s = robot->skeleton;
    const JointId tool = s.find(effector);
    math::SplitMix64 rng(9);
    std::vector<math::RigidTransform> world(s.joint_count()), plus(s.joint_count()),
        minus(s.joint_count());
    skeleton::Jacobian j(6, static_cast<Eigen::Index>(s.dof_count()));
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<double> q = skeleton::rest_pose(s);
      for (double& v : q) v = rng.uniform(-1.5, 1.5);
      skeleton::clamp_to_limits(s, q);
      skeleton::forward_kinematics(s, q, world);
      skeleton::jacobian(s, q, world, tool, Vec3::Zero(), j);
      const double h = 1e-6;
      for (std::size_t d = 0; d < s.dof_count(); ++d) {
        std::vector<double> step(s.dof_count(), 0.0);
        step[d] = 1.0;
        std::vector<double> qp(q.size()), qm(q.size());
        skeleton::integrate(s, q, step, h, qp);
        skeleton::integrate(s, q, step, -h, qm);
        skeleton::forward_kinematics(s, qp, plus);
        skeleton::forward_kinematics(s, qm, minus);
        const Vec3 v = (plus[tool.index()].translation - minus[tool.index()].translation) / (2 * h);
        const Vec3 w = math::rotvec_from_quat(plus[tool.index()].rotation *
                                              minus[tool.index()].rotation.conjugate()) /
                       (2 * h);
        const auto column = static_cast<Eigen::Index>(d);
        EXPECT_LT((j.col(column).head<3>() - v).norm(), 1e-7) << file << " dof " << d;
        EXPECT_LT((j.col(column).tail<3>() - w).norm(), 1e-7) << file << " dof " << d;
      }
    }
  }
}

TEST(IkRoundTrip, EveryMethodOnTheUr5) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto robot =
      io::read_urdf(data / "robots_urdf/example-robot-data/ur_description/urdf/ur5_robot.urdf");
  ASSERT_TRUE(robot) << robot.error().to_string();
  const Chain chain{"ur5", robot->skeleton, robot->skeleton.find("base_link"),
                    robot->skeleton.find("tool0")};
  for (const IkMethod method : kAllMethods) {
    double median = 0.0;
    const double success =
        round_trip_success(chain, kinema::test::test_size(200, 100), method, &median);
    std::printf("[ round trip ] ur5 %s: %.1f %% converged, median %.0f iterations\n",
                std::string(to_string(method)).c_str(), 100 * success, median);
    // Measured (docs/ik.md): lm and pinv ≥ 98 %, dls and sdls ≥ 85 % within the default budget;
    // the first-order methods are slow at 1e-6 on six-dimensional targets and are not held to a
    // rate.
    if (method == IkMethod::kLevenbergMarquardt || method == IkMethod::kPseudoInverse) {
      EXPECT_GE(success, 0.98) << to_string(method);
    } else if (method == IkMethod::kDls || method == IkMethod::kSdls) {
      EXPECT_GE(success, 0.85) << to_string(method);
    }
  }
}

// The scratch of make_ik_scratch: reusing one across solves changes no result, the second solve
// of a layout allocates nothing, and a scratch of another skeleton is refused.
TEST(IkScratch, AReusedScratchGivesTheResultsOfFreshOnesAndAllocatesNothingAfterTheFirstSolve) {
  const Skeleton s = planar_arm({0.5, 0.4, 0.3, 0.2}, 2.5);
  const JointId tip = s.find("tip");
  IkScratch reused = make_ik_scratch(s);
  for (const IkMethod method : kAllMethods) {
    for (const Vec3& target : {Vec3(0.6, 0.5, 0.0), Vec3(-0.3, 0.7, 0.0), Vec3(2.0, 0.0, 0.0)}) {
      const IkTarget goal{.effector = tip, .position = target};
      const IkOptions options{.method = method, .max_iterations = 300};
      std::vector<double> a = skeleton::rest_pose(s), b = a;
      const IkResult fresh = solve_ik(s, std::span(&goal, 1), a, options);
      const IkResult again = solve_ik(s, std::span(&goal, 1), b, options, reused);
      EXPECT_EQ(a, b) << to_string(method);
      EXPECT_EQ(fresh.status, again.status) << to_string(method);
      EXPECT_EQ(fresh.iterations, again.iterations) << to_string(method);
      EXPECT_EQ(fresh.position_error_m, again.position_error_m) << to_string(method);
    }
  }
  if (!KINEMA_TEST_CAN_COUNT_MALLOC) GTEST_SKIP() << "malloc cannot be counted in this build";
  // Levenberg–Marquardt on a 6-D target of the CMU left arm, as bench_ik runs it: the first solve
  // sizes the scratch.
  const auto motion =
      io::read_bvh(kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh");
  ASSERT_TRUE(motion) << motion.error().to_string();
  const Skeleton& body = motion->skeleton;
  const JointId hand = body.find("LeftHand");
  const IkOptions options{.root = body.find("LeftShoulder")};
  std::vector<double> q(motion->frame(10).begin(), motion->frame(10).end());
  std::vector<math::RigidTransform> world(body.joint_count());
  skeleton::forward_kinematics(body, q, world);
  const IkTarget goal{.effector = hand,
                      .position = world[hand.index()].translation,
                      .orientation = world[hand.index()].rotation};
  const std::vector<double> seed(motion->frame(0).begin(), motion->frame(0).end());
  IkScratch scratch = make_ik_scratch(body);
  q = seed;
  IkResult first;
  const std::size_t sizing = kinema::test::count_mallocs(
      [&] { first = solve_ik(body, std::span(&goal, 1), q, options, scratch); });
  ASSERT_EQ(first.status, IkStatus::kConverged);
  EXPECT_GT(sizing, 0u);  // the count is live: the first solve sizes the buffers
  IkResult second;
  q = seed;
  const std::size_t mallocs = kinema::test::count_mallocs(
      [&] { second = solve_ik(body, std::span(&goal, 1), q, options, scratch); });
  EXPECT_EQ(mallocs, 0u);
  EXPECT_EQ(second.iterations, first.iterations);
}

TEST(IkScratch, AScratchOfAnotherSkeletonTripsTheContract) {
  const Skeleton small = planar_arm({0.5, 0.4});
  const Skeleton large = planar_arm({0.5, 0.4, 0.3});
  IkScratch scratch = make_ik_scratch(small);
  std::vector<double> q = skeleton::rest_pose(large);
  const IkTarget goal{.effector = large.find("tip"), .position = Vec3(0.5, 0.5, 0.0)};
  const auto previous =
      core::set_assertion_handler([](const core::AssertionSite&, std::string_view message) {
        throw std::runtime_error(std::string(message));
      });
  EXPECT_THROW((void)solve_ik(large, std::span(&goal, 1), q, {}, scratch), std::runtime_error);
  core::set_assertion_handler(previous);
}

TEST(IkOptions, ValidateAcceptsTheDefaultsAndNamesTheFieldItRefuses) {
  const Skeleton s = planar_arm({0.5, 0.4});
  EXPECT_TRUE(IkOptions{}.validate(s));
  const std::vector<double> short_pose(1, 0.0);
  const std::vector<double> negative(s.dof_count(), -0.1);
  const std::vector<int> far_dof{7};
  const std::pair<IkOptions, const char*> cases[] = {
      {{.position_tolerance_m = -1.0}, "position_tolerance_m"},
      {{.orientation_tolerance_rad = std::nan("")}, "orientation_tolerance_rad"},
      {{.max_iterations = -1}, "max_iterations"},
      {{.max_restarts = -2}, "max_restarts"},
      {{.max_seconds = -1.0}, "max_seconds"},
      {{.max_step = 0.0}, "max_step"},
      {{.damping = std::numeric_limits<double>::infinity()}, "damping"},
      {{.rest_weight = -1.0}, "rest_weight"},
      {{.active_dofs = far_dof}, "active_dofs"},
      {{.rest_pose = short_pose}, "rest_pose"},
      {{.max_change = negative}, "max_change"},
  };
  for (const auto& [options, field] : cases) {
    const auto valid = options.validate(s);
    ASSERT_FALSE(valid) << field;
    EXPECT_EQ(valid.error().code, core::ErrorCode::kInvalidArgument);
    EXPECT_NE(valid.error().message.find(field), std::string::npos) << valid.error().message;
  }
}

TEST(IkNames, RoundTrip) {
  for (const IkMethod m : kAllMethods) EXPECT_EQ(parse_ik_method(to_string(m)).value(), m);
  const auto unknown = parse_ik_method("newton");
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code, core::ErrorCode::kParse);
  EXPECT_NE(unknown.error().message.find("pinv"), std::string::npos) << unknown.error().message;
  for (const IkStatus status : {IkStatus::kConverged, IkStatus::kReachedClosest,
                                IkStatus::kSingular, IkStatus::kBudgetExhausted})
    EXPECT_EQ(parse_ik_status(to_string(status)).value(), status);
  EXPECT_FALSE(parse_ik_status("done"));
  EXPECT_EQ(to_string(IkStatus::kReachedClosest), "reached_closest");
}

}  // namespace
}  // namespace kinema::ik

namespace kinema::ik {
namespace {

TEST(Workspace, ABallArmFillsItsSphericalShellAndAWristedArmItsDextrousShell) {
  // Shoulder and elbow balls, lengths 0.3 and 0.2: every point at 0.1 ≤ r ≤ 0.5 is reachable in
  // some orientation; the shell's volume is 4/3 π (0.5³ − 0.1³).
  skeleton::SkeletonDesc desc;
  desc.joints.push_back({.name = "shoulder", .articulation = skeleton::BallJoint{}});
  desc.joints.push_back({.name = "elbow",
                         .parent = "shoulder",
                         .offset = {.translation = Vec3(0.3, 0, 0)},
                         .articulation = skeleton::BallJoint{}});
  desc.joints.push_back({.name = "tip",
                         .parent = "elbow",
                         .offset = {.translation = Vec3(0.2, 0, 0)},
                         .is_site = true});
  const Skeleton s = Skeleton::build(desc).value();
  const auto q = skeleton::rest_pose(s);
  const Workspace w = sample_workspace(s, q, s.find("shoulder"), s.find("tip"), Vec3::Zero(),
                                       {.samples = 200000, .voxel_size = 0.02, .dextrous = false});
  const double shell = 4.0 / 3.0 * math::kPi * (0.125 - 0.001);
  EXPECT_NEAR(w.reachable_volume / shell, 1.0, 0.06) << w.reachable_volume << " vs " << shell;
  EXPECT_NEAR(w.max_reach, 0.5, 1e-3);
  for (const Vec3& p : w.samples) {
    EXPECT_LE(p.norm(), 0.5 + 1e-12);
    EXPECT_GE(p.norm(), 0.1 - 1e-12);
  }
  // The dextrous workspace of a wrist added (ball, tip 0.05 beyond): for orientation R the wrist
  // must sit at p − 0.05 R x̂ within the shell 0.1 … 0.5, for R x̂ ∈ {+x, +z, −z} (the six default
  // orientations turn x̂ only into those), so the set lies between the shells 0.15 … 0.45 and
  // 0.05 … 0.55.
  desc.joints.back() = {.name = "wrist",
                        .parent = "elbow",
                        .offset = {.translation = Vec3(0.2, 0, 0)},
                        .articulation = skeleton::BallJoint{}};
  desc.joints.push_back({.name = "tip",
                         .parent = "wrist",
                         .offset = {.translation = Vec3(0.05, 0, 0)},
                         .is_site = true});
  const Skeleton hand = Skeleton::build(desc).value();
  const Workspace d = sample_workspace(
      hand, skeleton::rest_pose(hand), hand.find("shoulder"), hand.find("tip"), Vec3::Zero(),
      {.samples = 20000, .voxel_size = 0.05, .dextrous_iterations = 150});
  const double inner = 4.0 / 3.0 * math::kPi * (std::pow(0.45, 3) - std::pow(0.15, 3));
  const double outer = 4.0 / 3.0 * math::kPi * (std::pow(0.55, 3) - std::pow(0.05, 3));
  EXPECT_GT(d.dextrous_volume, 0.85 * inner) << d.dextrous_volume;
  EXPECT_LT(d.dextrous_volume, outer);
  EXPECT_LT(d.dextrous_volume, d.reachable_volume);
  for (const Vec3& p : d.dextrous_voxels) {
    EXPECT_LE(p.norm(), 0.55 + 0.03);
    EXPECT_GE(p.norm(), 0.05 - 0.03);
  }
  EXPECT_EQ(d.orientations, 6);
}

}  // namespace
}  // namespace kinema::ik
