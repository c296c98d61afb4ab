// URDF against Debian's urdfdom (the ROS parser) as a second oracle: tests/oracle/urdfdom_tree.py
// writes what check_urdf (liburdfdom-tools) and tests/oracle/urdfdom_model.cpp (liburdfdom-dev)
// read from every URDF in ../shared/data and tests/data/urdf. kinema must read every file urdfdom
// accepts, with the same tree (links, each link's parent link and joint, joint types, origins,
// axes, limits, mimics, masses), except what the file's "expect:" comment says it refuses, and
// must agree with that comment on each file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <variant>

#include <nlohmann/json.hpp>

#include "kinema_test/oracle.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/urdf.hpp"

namespace kinema::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using skeleton::JointId;

// What the file's "<!-- expect: KIND "kinema's message" -->" comment says (shared files: both).
struct Expectation {
  std::string kind = "both";  // both | kinema-refuses | urdfdom-refuses | both-refuse
  std::string message{};      // a part of kinema's error, for the refusals
};

Expectation expectation_of(const std::string& text) {
  static const std::regex kExpect(R"re(<!-- expect: ([a-z-]+)(?: "([^"]*)")? -->)re");
  std::smatch m;
  if (!std::regex_search(text, m, kExpect)) return {};
  return {m[1].str(), m[2].str()};
}

// The skeleton joint type kinema should build for a urdfdom joint type.
bool same_type(const skeleton::Articulation& a, const std::string& urdfdom_type) {
  if (urdfdom_type == "revolute" || urdfdom_type == "continuous")
    return std::holds_alternative<skeleton::RevoluteJoint>(a);
  if (urdfdom_type == "prismatic") return std::holds_alternative<skeleton::PrismaticJoint>(a);
  if (urdfdom_type == "fixed") return std::holds_alternative<skeleton::FixedJoint>(a);
  if (urdfdom_type == "floating") return std::holds_alternative<skeleton::FreeJoint>(a);
  return false;
}

math::Vec3 vec3(const json& v) {
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

// check_urdf's tree: the root link and every other link's parent link.
void expect_check_urdf_tree(const UrdfRobot& robot, const json& check, const std::string& key) {
  const auto& s = robot.skeleton;
  const auto roots = s.roots();
  ASSERT_EQ(roots.size(), 1U) << key;
  EXPECT_EQ(s.name(roots[0]), check["root"].get<std::string>()) << key;
  EXPECT_EQ(s.joint_count(), check["parents"].size() + 1) << key << ": link count";
  for (const auto& [link, parent] : check["parents"].items()) {
    const JointId j = s.find(link);
    ASSERT_TRUE(j.valid()) << key << ": kinema lacks link " << link;
    ASSERT_TRUE(s.parent(j).valid()) << key << ": " << link;
    EXPECT_EQ(s.name(s.parent(j)), parent.get<std::string>()) << key << ": parent of " << link;
  }
}

// urdfdom's model: joints (type, links, origin, axis, limits), mimics and masses; `joints`
// counts the joints compared.
void expect_urdfdom_model(const UrdfRobot& robot, const json& model, const std::string& key,
                          int& joints) {
  const auto& s = robot.skeleton;
  EXPECT_EQ(robot.name, model["name"].get<std::string>()) << key;
  EXPECT_EQ(s.joint_count(), model["links"].size()) << key;
  std::vector<UrdfMimic> mimics;
  for (const auto& [name, joint] : model["joints"].items()) {
    const std::string where = key + ": joint " + name;
    const JointId j = s.find(joint["child"].get<std::string>());
    ASSERT_TRUE(j.valid()) << where;
    const skeleton::JointDesc& desc = s.joint(j);
    EXPECT_EQ(desc.articulation_name, name) << where;
    ASSERT_TRUE(s.parent(j).valid()) << where;
    EXPECT_EQ(s.name(s.parent(j)), joint["parent"].get<std::string>()) << where;
    const std::string type = joint["type"].get<std::string>();
    EXPECT_TRUE(same_type(desc.articulation, type)) << where << " is " << type;
    EXPECT_LT((desc.offset.translation - vec3(joint["xyz"])).norm(), 1e-15) << where;
    const auto& q = joint["quaternion"];
    const math::Quat theirs(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(),
                            q[3].get<double>());
    EXPECT_LT(desc.offset.rotation.angularDistance(theirs), 1e-14) << where;
    // The axis urdfdom stores as written; kinema's is the same direction, unit length.
    const math::Vec3 axis = vec3(joint["axis"]);
    if (const auto* r = std::get_if<skeleton::RevoluteJoint>(&desc.articulation)) {
      EXPECT_LT((r->axis - axis.normalized()).norm(), 1e-15) << where;
    }
    if (const auto* p = std::get_if<skeleton::PrismaticJoint>(&desc.articulation)) {
      EXPECT_LT((p->axis - axis.normalized()).norm(), 1e-15) << where;
    }
    // Position limits of revolute and prismatic joints (0, 0 means none in kinema and DART).
    if ((type == "revolute" || type == "prismatic") && joint.contains("limits")) {
      const double lower = joint["limits"][0].get<double>();
      const double upper = joint["limits"][1].get<double>();
      if (lower != 0.0 || upper != 0.0) {
        const auto& limit = s.dof_limits()[static_cast<std::size_t>(s.dof_begin(j))];
        EXPECT_EQ(limit.lower, lower) << where;
        EXPECT_EQ(limit.upper, upper) << where;
      }
    }
    if (joint.contains("mimic")) {
      mimics.push_back({name, joint["mimic"]["joint"].get<std::string>(),
                        joint["mimic"]["multiplier"].get<double>(),
                        joint["mimic"]["offset"].get<double>()});
    }
    ++joints;
  }
  // Mimics: the same set (urdfdom's map is ordered by name, kinema's list by the file).
  EXPECT_EQ(robot.mimics.size(), mimics.size()) << key;
  for (const UrdfMimic& m : mimics) {
    bool found = false;
    for (const UrdfMimic& ours : robot.mimics) {
      if (ours.joint == m.joint) {
        found = true;
        EXPECT_EQ(ours.mimicked, m.mimicked) << key << ": " << m.joint;
        EXPECT_EQ(ours.multiplier, m.multiplier) << key << ": " << m.joint;
        EXPECT_EQ(ours.offset, m.offset) << key << ": " << m.joint;
      }
    }
    EXPECT_TRUE(found) << key << ": kinema did not record the mimic of " << m.joint;
  }
  // Masses: every link with a positive urdfdom mass, at the same centre.
  std::size_t massive = 0;
  for (const auto& [link, l] : model["links"].items()) {
    if (!l.contains("mass") || !(l["mass"].get<double>() > 0.0)) continue;
    ++massive;
    bool found = false;
    for (const auto& m : robot.masses) {
      if (s.name(m.joint) != link) continue;
      found = true;
      EXPECT_EQ(m.mass, l["mass"].get<double>()) << key << ": " << link;
      EXPECT_LT((m.center_in_joint - vec3(l["centre"])).norm(), 1e-15) << key << ": " << link;
    }
    EXPECT_TRUE(found) << key << ": kinema lacks the mass of " << link;
  }
  EXPECT_EQ(robot.masses.size(), massive) << key;
}

TEST(UrdfdomOracle, KinemaReadsWhatUrdfdomReadsWithTheSameTree) {
  const fs::path file = fs::path(test::oracle_dir()) / "urdfdom_tree.json";
  if (test::oracle_dir().empty() || !fs::exists(file)) {
    GTEST_SKIP() << "no urdfdom reference (check_urdf, Debian's liburdfdom-tools, missing): "
                    "skipping";
  }
  std::ifstream in(file);
  const json ref = json::parse(in);
  const bool model_tool = ref["model_tool"].get<bool>();
  const auto shared = test::shared_data_dir();
  // Every synthetic file, and with ../shared/data every robot there, is in the reference.
  const fs::path synthetic = test::source_dir() / "tests" / "data" / "urdf";
  int expected_files = 0;
  for (const auto& entry : fs::directory_iterator(synthetic)) {
    if (entry.path().extension() != ".urdf") continue;
    ++expected_files;
    EXPECT_TRUE(ref["files"].contains("tests/data/urdf/" + entry.path().filename().string()))
        << entry.path();
  }
  if (shared) expected_files += 3;  // the UR5, the Panda and the double pendulum
  EXPECT_EQ(static_cast<int>(ref["files"].size()), expected_files);

  int agreed_trees = 0;
  int compared_joints = 0;
  int real_robots = 0;
  for (const auto& [key, entry] : ref["files"].items()) {
    const bool is_shared = key.rfind("shared/", 0) == 0;
    if (is_shared && !shared) continue;
    const fs::path path = is_shared ? *shared / key.substr(7) : test::source_dir() / key;
    const auto text = core::read_file(path);
    ASSERT_TRUE(text) << text.error().to_string();
    const Expectation expect = is_shared ? Expectation{} : expectation_of(*text);
    const bool urdfdom_accepts = entry["check_urdf"]["accepted"].get<bool>();
    if (model_tool) {
      EXPECT_EQ(entry["model"]["accepted"].get<bool>(), urdfdom_accepts) << key;
    }
    const auto robot = read_urdf(path);
    const bool urdfdom_should = expect.kind == "both" || expect.kind == "kinema-refuses";
    const bool kinema_should = expect.kind == "both" || expect.kind == "urdfdom-refuses";
    EXPECT_EQ(urdfdom_accepts, urdfdom_should) << key << " (" << expect.kind << "): urdfdom says "
                                               << entry["check_urdf"]["error"].get<std::string>();
    ASSERT_EQ(robot.has_value(), kinema_should)
        << key << " (" << expect.kind
        << "): " << (robot ? std::string("kinema reads it") : robot.error().to_string());
    if (!robot) {
      EXPECT_NE(robot.error().message.find(expect.message), std::string::npos)
          << key << ": " << robot.error().message;
      EXPECT_GT(robot.error().location.line, 0) << key;
      continue;
    }
    if (!urdfdom_accepts) continue;  // urdfdom-refuses: nothing of urdfdom's to compare
    expect_check_urdf_tree(*robot, entry["check_urdf"], key);
    if (model_tool) expect_urdfdom_model(*robot, entry["model"], key, compared_joints);
    ++agreed_trees;
    real_robots += is_shared ? 1 : 0;
  }
  EXPECT_GE(agreed_trees, 4);
  if (shared) {
    EXPECT_EQ(real_robots, 3);
  }
  if (model_tool) {
    EXPECT_GT(compared_joints, shared ? 30 : 10);
  }
  std::cout << agreed_trees << " URDF files read with urdfdom's tree (" << real_robots
            << " real robots); " << compared_joints << " joints compared with urdfdom's model"
            << (model_tool ? "" : " (urdfdom_model not built: liburdfdom-dev absent)") << '\n';
}

}  // namespace
}  // namespace kinema::io
