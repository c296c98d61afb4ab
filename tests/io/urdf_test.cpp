// URDF: DART's link transforms on real robots, the UR5 tool position, clear errors, the axes
// urdfdom ignores, mimics, and the synthetic files of tests/data/urdf.
#include "kinema/io/urdf.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <variant>

#include <nlohmann/json.hpp>

#include "kinema_test/matchers.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"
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
      {with("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 0\"/>"),
       "joint 'slide' (prismatic) has a zero axis", 15},
      {with("<axis xyz=\"0 0 1\"/>", "<axis/>"),
       "joint 'slide' (prismatic) has an <axis> without xyz", 15},
      {with("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 1\"/><mimic multiplier=\"2\"/>"),
       "joint 'slide' has a <mimic> that names no joint", 15},
      {with("<axis xyz=\"0 0 1\"/>",
            "<axis xyz=\"0 0 1\"/><mimic joint=\"shoulder\" offset=\"x\"/>"),
       "<mimic offset=\"x\"> is not 1 finite numbers", 15},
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

// The fixed and floating joints' axes are not read (urdfdom does not read them): "0 0 0", a
// malformed one or none all load; a movable joint's axis must be a direction.
TEST(Urdf, IgnoresTheAxisOfFixedAndFloatingJoints) {
  for (const char* axis :
       {"<axis xyz=\"0 0 0\"/>", "<axis xyz=\"0 0\"/>", "<axis/>", "<axis xyz=\"nan 1 2\"/>", ""}) {
    for (const char* type : {"fixed", "floating"}) {
      const std::string text = fmt::format(
          R"(<robot name="r"><link name="a"/><link name="b"/>
<joint name="j" type="{}"><parent link="a"/><child link="b"/><origin xyz="1 2 3"/>{}</joint></robot>)",
          type, axis);
      const auto urdf = parse_urdf(text, "r.urdf");
      ASSERT_TRUE(urdf.has_value()) << type << " " << axis << ": " << urdf.error().to_string();
      const auto& b = urdf->skeleton.joint(urdf->skeleton.find("b"));
      EXPECT_EQ(b.offset.translation, math::Vec3(1, 2, 3));
      EXPECT_EQ(std::string(type) == "fixed",
                std::holds_alternative<skeleton::FixedJoint>(b.articulation));
      EXPECT_EQ(std::string(type) == "floating",
                std::holds_alternative<skeleton::FreeJoint>(b.articulation));
    }
  }
  // Movable joints: no <axis> is x (the URDF default); zero, xyz-less or malformed is refused.
  for (const char* type : {"revolute", "continuous", "prismatic"}) {
    const std::string limit =
        std::string(type) == "continuous" ? "" : R"(<limit lower="-1" upper="1"/>)";
    auto robot = [&](const std::string& axis) {
      return parse_urdf(fmt::format(R"(<robot name="r"><link name="a"/><link name="b"/>
<joint name="j" type="{}"><parent link="a"/><child link="b"/>{}{}</joint></robot>)",
                                    type, axis, limit),
                        "r.urdf");
    };
    const auto none = robot("");
    ASSERT_TRUE(none.has_value()) << none.error().to_string();
    const auto& articulation = none->skeleton.joint(none->skeleton.find("b")).articulation;
    const math::Vec3 axis = std::string(type) == "prismatic"
                                ? std::get<skeleton::PrismaticJoint>(articulation).axis
                                : std::get<skeleton::RevoluteJoint>(articulation).axis;
    EXPECT_EQ(axis, math::Vec3::UnitX()) << type;
    for (const char* bad :
         {"<axis xyz=\"0 0 0\"/>", "<axis xyz=\"0 0 1e-13\"/>", "<axis/>", "<axis xyz=\"0 0\"/>"}) {
      const auto refused = robot(bad);
      ASSERT_FALSE(refused.has_value()) << type << " " << bad;
      EXPECT_EQ(refused.error().location.line, 2) << refused.error().to_string();
    }
    const auto zero = robot("<axis xyz=\"0 0 0\"/>");
    EXPECT_NE(zero.error().message.find(fmt::format("joint 'j' ({}) has a zero axis", type)),
              std::string::npos)
        << zero.error().message;
  }
}

// tests/data/urdf: each synthetic file is read or refused as its "expect:" comment says (the
// same files io.urdfdom_oracle gives urdfdom), and what the readable ones hold.
TEST(Urdf, SyntheticFilesMeetTheirExpectations) {
  const auto dir = test::source_dir() / "tests" / "data" / "urdf";
  const std::regex expect_line(R"re(<!-- expect: ([a-z-]+)(?: "([^"]*)")? -->)re");
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".urdf") continue;
    ++files;
    const auto text = core::read_file(entry.path());
    ASSERT_TRUE(text);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(*text, m, expect_line)) << entry.path();
    const bool readable = m[1] == "both" || m[1] == "urdfdom-refuses";
    const auto urdf = read_urdf(entry.path());
    ASSERT_EQ(urdf.has_value(), readable)
        << entry.path() << ": " << (urdf ? "read" : urdf.error().to_string());
    if (!urdf) {
      EXPECT_NE(urdf.error().message.find(m[2].str()), std::string::npos) << urdf.error().message;
    }
  }
  EXPECT_EQ(files, 13);

  // The ignored elements: the transmission's <joint> is no robot joint, <gazebo> no link.
  const auto ignored = read_urdf(dir / "ignored_elements.urdf").value();
  EXPECT_EQ(ignored.skeleton.joint_count(), 4U);
  EXPECT_EQ(ignored.skeleton.dof_count(), 3U);
  EXPECT_EQ(ignored.skeleton.dof_name(0), "lift");
  ASSERT_EQ(ignored.masses.size(), 1U);
  EXPECT_EQ(ignored.masses[0].mass, 2.25);
  EXPECT_EQ(ignored.masses[0].center_in_joint, math::Vec3(0, 0, 0.2));
  ASSERT_EQ(ignored.mimics.size(), 1U);
  EXPECT_EQ(ignored.mimics[0].joint, "finger_b_slide");
  EXPECT_EQ(ignored.mimics[0].mimicked, "finger_a_slide");
  EXPECT_EQ(ignored.mimics[0].multiplier, 1.0);
  EXPECT_EQ(ignored.mimics[0].offset, 0.0);
  // The continuous joint's <limit effort velocity> sets no position limit.
  EXPECT_TRUE(std::isinf(ignored.skeleton.dof_limits()[0].upper));

  // Mimics in file order, as written (even of a joint the file lacks).
  const auto mimic = read_urdf(dir / "mimic.urdf").value();
  ASSERT_EQ(mimic.mimics.size(), 2U);
  EXPECT_EQ(mimic.mimics[0].joint, "right_knuckle");
  EXPECT_EQ(mimic.mimics[0].multiplier, -1.0);
  EXPECT_EQ(mimic.mimics[0].offset, 0.01);
  EXPECT_EQ(mimic.mimics[1].mimicked, "no_such_joint");
  EXPECT_EQ(mimic.mimics[1].multiplier, 0.5);
  EXPECT_EQ(mimic.skeleton.dof_count(), 3U);  // a mimic stays an independent DOF

  // Fixed joints with zero axes keep their origins: the tool 0.3 m along the upper link.
  const auto fixed = read_urdf(dir / "fixed_zero_axis.urdf").value();
  EXPECT_EQ(fixed.skeleton.dof_count(), 1U);
  const auto& tool = fixed.skeleton.joint(fixed.skeleton.find("tool"));
  EXPECT_EQ(tool.offset.translation, math::Vec3(0, 0, 0.3));
  EXPECT_TRUE(std::holds_alternative<skeleton::FixedJoint>(tool.articulation));
  // The shoulder's axis (0 1 1) normalised.
  const auto& shoulder = fixed.skeleton.joint(fixed.skeleton.find("upper"));
  EXPECT_VECTOR_NEAR(std::get<skeleton::RevoluteJoint>(shoulder.articulation).axis,
                     math::Vec3(0, 1, 1).normalized(), 1e-16);

  // A prismatic joint without <limit> (urdfdom refuses it) is unlimited.
  const auto lenient = read_urdf(dir / "limit_without_effort.urdf").value();
  EXPECT_EQ(lenient.skeleton.dof_limits()[0].lower, -2.0);
  EXPECT_TRUE(std::isinf(lenient.skeleton.dof_limits()[1].upper));
}

TEST(UrdfSharedData, PandaRecordsItsFingerMimic) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto panda =
      read_urdf(data / "robots_urdf/example-robot-data/panda_description/urdf/panda.urdf");
  ASSERT_TRUE(panda.has_value()) << panda.error().to_string();
  ASSERT_EQ(panda->mimics.size(), 1U);
  EXPECT_EQ(panda->mimics[0].joint, "panda_finger_joint2");
  EXPECT_EQ(panda->mimics[0].mimicked, "panda_finger_joint1");
  EXPECT_EQ(panda->mimics[0].multiplier, 1.0);
  for (const char* file : {"ur_description/urdf/ur5_robot.urdf",
                           "double_pendulum_description/urdf/double_pendulum.urdf"}) {
    EXPECT_TRUE(read_urdf(data / "robots_urdf/example-robot-data" / file)->mimics.empty()) << file;
  }
}

}  // namespace
}  // namespace kinema::io
