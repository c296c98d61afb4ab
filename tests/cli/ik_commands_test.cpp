// `kinema ik two-link`, `ik solve` and `ik workspace`: the exact JSON, the written files, the
// one-line errors with exit status 2.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/io/bvh.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"

namespace kinema::cli {
namespace {

using test::run_cli;

TEST(IkCommands, TwoLinkPrintsTheClassBothSolutionsAndTheClosestPose) {
  auto r = run_cli({"ik", "two-link", "--l1", "1", "--l2", "0.5", "--target", "1,0.8"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["class"], "reachable");
  ASSERT_EQ(doc["solutions"].size(), 2U);
  for (const auto& s : doc["solutions"]) {
    const double t1 = s["theta1"];
    const double t2 = s["theta2"];
    EXPECT_NEAR(std::cos(t1) + 0.5 * std::cos(t1 + t2), 1.0, 1e-12);
    EXPECT_NEAR(std::sin(t1) + 0.5 * std::sin(t1 + t2), 0.8, 1e-12);
  }
  EXPECT_NEAR(doc["closest"]["distance"].get<double>(), 0.0, 1e-12);
  r = run_cli({"ik", "two-link", "--l1", "1", "--l2", "0.5", "--target", "3,4"});
  doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["class"], "unreachable");
  EXPECT_TRUE(doc["solutions"].empty());
  EXPECT_NEAR(doc["closest"]["distance"].get<double>(), 3.5, 1e-12);
  r = run_cli({"ik", "two-link", "--l1", "1", "--l2", "0.5", "--target", "1.5,0"});
  EXPECT_EQ(nlohmann::json::parse(r.out)["class"], "boundary");
  for (const auto& bad :
       {std::vector<std::string>{"ik", "two-link", "--l1", "0", "--l2", "1", "--target", "1,1"},
        std::vector<std::string>{"ik", "two-link", "--l1", "1", "--l2", "1", "--target", "1,x"},
        std::vector<std::string>{"ik", "two-link", "--l1", "1", "--l2", "1", "--target",
                                 "1,2,3"}}) {
    r = run_cli(bad);
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

TEST(IkCommands, SolveMovesTheCmuArmOntoTheTargetAndWritesTheFrame) {
  const std::string bvh = kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh";
  const auto motion = io::read_bvh(bvh).value();
  std::vector<math::RigidTransform> world(motion.skeleton.joint_count());
  skeleton::forward_kinematics(motion.skeleton, motion.frame(10), world);
  const math::Vec3 hand =
      world[motion.skeleton.find("LeftHand").index()].translation + math::Vec3(2, 3, 1);
  const auto out = std::filesystem::temp_directory_path() / "kinema_ik_solve_test.bvh";
  std::filesystem::remove(out);
  const std::string target = fmt::format("{},{},{}", hand.x(), hand.y(), hand.z());
  auto r =
      run_cli({"ik", "solve", "--skeleton", bvh, "--frame", "10", "--root", "LeftArm", "--effector",
               "LeftHand", "--target", target, "--method", "dls", "-o", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["status"], "converged");
  EXPECT_LE(doc["position_error"].get<double>(), 1e-6);
  EXPECT_EQ(doc["q"].size(), motion.skeleton.position_count());
  const auto solved = io::read_bvh(out).value();
  ASSERT_EQ(solved.frame_count, 1U);
  skeleton::forward_kinematics(solved.skeleton, solved.frame(0), world);
  EXPECT_LT((world[solved.skeleton.find("LeftHand").index()].translation - hand).norm(), 1e-6);
  std::filesystem::remove(out);
  // Errors: one line, status 2, no file written.
  for (const auto& bad :
       {std::vector<std::string>{"ik", "solve", "--skeleton", bvh, "--effector", "Nope", "--target",
                                 "0,0,0"},
        std::vector<std::string>{"ik", "solve", "--skeleton", bvh, "--effector", "LeftHand",
                                 "--target", "0,0"},
        std::vector<std::string>{"ik", "solve", "--skeleton", bvh, "--effector", "LeftHand",
                                 "--target", "0,0,0", "--method", "newton"},
        std::vector<std::string>{"ik", "solve", "--skeleton", bvh, "--effector", "LeftHand",
                                 "--target", "0,0,0", "--root", "RightArm", "-o", out.string()},
        std::vector<std::string>{"ik", "solve", "--skeleton", "/nonexistent.bvh", "--effector", "a",
                                 "--target", "0,0,0"}}) {
    r = run_cli(bad);
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

TEST(IkCommands, SolveAndWorkspaceOnTheUr5) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const std::string urdf =
      (data / "robots_urdf/example-robot-data/ur_description/urdf/ur5_robot.urdf").string();
  auto r = run_cli({"ik", "solve", "--skeleton", urdf, "--root", "base_link", "--effector", "tool0",
                    "--target", "0.4,0.2,0.3", "--orientation", "0,1,0,0"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["status"], "converged");
  const auto ply = std::filesystem::temp_directory_path() / "kinema_ik_workspace_test.ply";
  r = run_cli({"ik", "workspace", "--skeleton", urdf, "--root", "base_link", "--effector", "tool0",
               "--samples", "3000", "-o", ply.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["samples"], 3000);
  EXPECT_GT(doc["reachable_volume"].get<double>(), 0.0);
  EXPECT_LE(doc["dextrous_volume"].get<double>(), doc["reachable_volume"].get<double>());
  // UR5: shoulder height 0.089 m, reach about 0.95 m beyond it.
  EXPECT_GT(doc["max_reach"].get<double>(), 0.9);
  EXPECT_LT(doc["max_reach"].get<double>(), 1.1);
  EXPECT_TRUE(std::filesystem::exists(ply));
  std::filesystem::remove(ply);
  for (const auto& bad :
       {std::vector<std::string>{"ik", "workspace", "--skeleton", urdf, "--root", "tool0",
                                 "--effector", "base_link"},
        std::vector<std::string>{"ik", "workspace", "--skeleton", urdf, "--root", "base_link",
                                 "--effector", "tool0", "-o", "cloud.txt"},
        std::vector<std::string>{"ik", "workspace", "--skeleton", urdf, "--root", "base_link",
                                 "--effector", "tool0", "--samples", "0"},
        std::vector<std::string>{"ik", "solve", "--skeleton", urdf, "--effector", "tool0",
                                 "--target", "0,0,0", "--frame", "3"},
        std::vector<std::string>{"ik", "solve", "--skeleton", urdf, "--effector", "tool0",
                                 "--target", "0,0,0", "-o", "pose.bvh"},
        std::vector<std::string>{"ik", "solve", "--skeleton", urdf, "--effector", "tool0",
                                 "--target", "0,0,0", "--orientation", "0,0,0,0"}}) {
    r = run_cli(bad);
    EXPECT_EQ(r.code, 2) << bad[1];
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(ply));
  }
}

}  // namespace
}  // namespace kinema::cli
