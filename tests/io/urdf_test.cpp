// URDF: DART's link transforms on real robots, the UR5 tool position, and clear errors.
#include "kinema/io/urdf.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "kinema_test/matchers.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::io {
namespace {

using skeleton::JointId;

TEST(UrdfSharedData, LinkTransformsMatchDart) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  std::ifstream in(data / "robots_urdf" / "reference" / "dart-6.12.1_forward_kinematics.dev.json");
  const auto ref = nlohmann::json::parse(in);
  // The reference prints q and every matrix entry to 10 decimals. At q = 0 (exact) agreement is
  // bounded by that rounding (5e-11); at the random configurations the rounded q moves each link
  // by up to a few 1e-10 more.
  double worst_zero = 0.0;
  double worst = 0.0;
  int transforms = 0;
  for (const auto& [file, robot] : ref["robots"].items()) {
    const auto urdf = read_urdf(data / "robots_urdf" / "example-robot-data" / file);
    ASSERT_TRUE(urdf.has_value()) << urdf.error().to_string();
    const auto& s = urdf->skeleton;
    // Our DOFs by URDF joint name, in DART's order.
    std::vector<int> dof_of;
    for (const auto& name : robot["dof_names"]) {
      int found = -1;
      for (int d = 0; d < static_cast<int>(s.dof_count()); ++d) {
        if (s.dof_name(d) == name.get<std::string>()) found = d;
      }
      ASSERT_GE(found, 0) << name;
      dof_of.push_back(found);
    }
    EXPECT_EQ(s.dof_count(), dof_of.size());
    const JointId root = s.find(robot["root_link"].get<std::string>());
    ASSERT_TRUE(root.valid());
    std::vector<math::RigidTransform> world(s.joint_count());
    for (std::size_t ci = 0; ci < robot["configs"].size(); ++ci) {
      const auto& config = robot["configs"][ci];
      std::vector<double> q = skeleton::rest_pose(s);
      for (std::size_t i = 0; i < dof_of.size(); ++i)
        q[static_cast<std::size_t>(dof_of[i])] = config["q"][i].get<double>();
      skeleton::forward_kinematics(s, q, world);
      const math::RigidTransform root_from_world = world[root.index()].inverse();
      for (const auto& [link, matrix] : config["T_world_link"].items()) {
        const JointId j = s.find(link);
        ASSERT_TRUE(j.valid()) << link;
        const math::Mat4 ours = (root_from_world * world[j.index()]).matrix();
        for (int r = 0; r < 4; ++r) {
          for (int c = 0; c < 4; ++c) {
            const double d = std::abs(ours(r, c) - matrix[r][c].get<double>());
            (ci == 0 ? worst_zero : worst) = std::max(ci == 0 ? worst_zero : worst, d);
          }
        }
        ++transforms;
      }
    }
  }
  EXPECT_GT(transforms, 250);
  EXPECT_LE(worst_zero, 5.0001e-11);
  EXPECT_LT(worst, 1e-9);
  std::cout << transforms << " link transforms; worst entry difference from DART: " << worst_zero
            << " at q = 0, " << worst << " at random q (the reference has 10 decimals)\n";
}

TEST(UrdfSharedData, Ur5ToolAtZero) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto urdf =
      read_urdf(data / "robots_urdf/example-robot-data/ur_description/urdf/ur5_robot.urdf");
  ASSERT_TRUE(urdf.has_value());
  const auto& s = urdf->skeleton;
  EXPECT_EQ(s.dof_count(), 6u);
  std::vector<math::RigidTransform> world(s.joint_count());
  skeleton::forward_kinematics(s, skeleton::rest_pose(s), world);
  const math::Vec3 tool = world[s.find("base_link").index()].inverse().apply(
      world[s.find("tool0").index()].translation);
  EXPECT_VECTOR_NEAR(tool, math::Vec3(0.81725, 0.19145, -0.005491), 1e-9);
  EXPECT_FALSE(urdf->masses.empty());
  // Limits come through: ±2π on the UR5's shoulder pan.
  EXPECT_NEAR(s.dof_limits()[0].upper, 2 * math::kPi, 1e-4);
}

constexpr std::string_view kArm = R"(<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0 0 0.2"/><mass value="2"/></inertial></link>
  <link name="lower"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 2 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="upper"/><child link="lower"/>
    <origin xyz="0 0 0.4"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.2" effort="1" velocity="1"/>
  </joint>
</robot>
)";

TEST(Urdf, ReadsJointsOriginsAxesLimitsAndMasses) {
  const auto urdf = parse_urdf(kArm, "arm.urdf");
  ASSERT_TRUE(urdf.has_value()) << urdf.error().to_string();
  EXPECT_EQ(urdf->name, "arm");
  const auto& s = urdf->skeleton;
  ASSERT_EQ(s.joint_count(), 3u);
  EXPECT_EQ(s.dof_name(0), "shoulder");
  EXPECT_EQ(s.dof_limits()[1].upper, 0.2);
  // rpy yaw 90°: the shoulder's y axis (normalised from 0 2 0) points along world −x.
  std::vector<math::RigidTransform> w(3);
  skeleton::forward_kinematics(s, std::vector<double>{0.0, 0.1}, w);
  EXPECT_VECTOR_NEAR(w[2].translation, math::Vec3(0, 0, 0.6), 1e-15);
  skeleton::forward_kinematics(s, std::vector<double>{math::kHalfPi, 0.0}, w);
  EXPECT_VECTOR_NEAR(w[2].translation, math::Vec3(0, 0.4, 0.1), 1e-15);  // +90° about world −x
  ASSERT_EQ(urdf->masses.size(), 1u);
  EXPECT_EQ(urdf->masses[0].mass, 2.0);
}

std::string with(std::string_view from, std::string_view to) {
  std::string s(kArm);
  s.replace(s.find(from), from.size(), to);
  return s;
}

TEST(Urdf, RejectsBrokenFilesWithTheLine) {
  struct Case {
    std::string text;
    std::string message;
    std::int64_t line;
  };
  const std::vector<Case> cases = {
      {with("<child link=\"lower\"/>", "<child link=\"elbow\"/>"),
       "joint 'slide' names the undeclared link 'elbow'", 12},
      {with("type=\"prismatic\"", "type=\"screw\""), "joint 'slide' has the unknown type 'screw'",
       12},
      {with("type=\"prismatic\"", "type=\"planar\""),
       "joint 'slide' is planar, which kinema does not model", 12},
      {with("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 0\"/>"), "joint 'slide' has a zero axis", 15},
      {with("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0\"/>"),
       "<axis xyz=\"0 0\"> needs 3 numbers, found 2", 15},
      {with("xyz=\"0 0 0.4\"", "xyz=\"0 0 x\""), "<origin xyz=\"0 0 x\"> is not 3 finite numbers",
       14},
      {with("lower=\"-1\" upper=\"1\"", "lower=\"1\" upper=\"-1\""),
       "joint 'shoulder' has lower limit 1 above upper limit -1", 10},
      {with("<child link=\"lower\"/>", "<child link=\"upper\"/>"),
       "link 'upper' is the child of both 'shoulder' and 'slide'", 12},
      {with("<parent link=\"upper\"/>", "<parent link=\"lower\"/>"),
       "joint 'lower' is part of a cycle of parents", 2},
      {with("<link name=\"lower\"/>", "<link name=\"lower\"/><link name=\"spare\"/>"),
       "a URDF tree has one root link; this one has 2", 2},
      {with("</robot>", ""), "malformed XML", 0},
      {with("<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>", ""),
       "revolute joint 'shoulder' needs a <limit>", 6},
  };
  for (const Case& c : cases) {
    const auto urdf = parse_urdf(c.text, "arm.urdf");
    ASSERT_FALSE(urdf.has_value()) << c.message;
    EXPECT_NE(urdf.error().message.find(c.message), std::string::npos) << urdf.error().message;
    if (c.line > 0) {
      EXPECT_EQ(urdf.error().location.line, c.line) << urdf.error().to_string();
    }
    EXPECT_EQ(urdf.error().location.file, "arm.urdf");
  }
}

}  // namespace
}  // namespace kinema::io
