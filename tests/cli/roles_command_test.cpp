// `kinema bvh roles` and the role options of `kinema mocap simulate`, in process: the printed map
// (text and JSON), a printed map given back as a role file, the one-line errors, and a Bandai
// Namco file filmed with its positions replacing the offsets.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

namespace kinema::cli {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

const std::string kWalk = kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh";

fs::path scratch(const std::string& name) {
  const fs::path dir = kinema::test::binary_dir() / "test-output" / "cli-roles";
  fs::create_directories(dir);
  return dir / name;
}

void write(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(BvhRoles, PrintsTheMapAsTextAndJson) {
  const auto text = run_cli({"bvh", "roles", kWalk});
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_EQ(lines(text.out), 25);  // the summary and one line per role
  EXPECT_NE(text.out.find("left_hip        LeftUpLeg                   name"), std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("chest           Spine1                      structure"),
            std::string::npos)
      << text.out;
  const auto json = run_cli({"bvh", "roles", kWalk, "--json"});
  ASSERT_EQ(json.code, 0) << json.err;
  const auto doc = nlohmann::json::parse(json.out);
  EXPECT_EQ(doc["roles"].size(), 24u);
  EXPECT_EQ(doc["roles"]["left_hip"], "LeftUpLeg");
  EXPECT_EQ(doc["roles"]["right_clavicle"], "RightShoulder");
  EXPECT_EQ(doc["roles"]["head"], "Head");
  EXPECT_EQ(doc["found_by"]["left_hip"], "name");
  EXPECT_EQ(doc["found_by"]["chest"], "structure");
  // Given back as a role file, every role is an override and the map is the same.
  const fs::path file = scratch("walk_roles.json");
  write(file, json.out);
  const auto again = run_cli({"bvh", "roles", kWalk, "--json", "--roles", file.string()});
  ASSERT_EQ(again.code, 0) << again.err;
  const auto back = nlohmann::json::parse(again.out);
  EXPECT_EQ(back["roles"], doc["roles"]);
  for (const auto& [role, source] : back["found_by"].items()) EXPECT_EQ(source, "override");
}

TEST(BvhRoles, BadInputIsOneLineAndExitTwo) {
  const fs::path bad_role = scratch("bad_role.json");
  write(bad_role, "{\"left_kneecap\": \"LeftLeg\"}");
  const fs::path bad_joint = scratch("bad_joint.json");
  write(bad_joint, "{\"head\": \"Skull\"}");
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"bvh", "roles", kWalk, "--positions", "sideways"},
           {"bvh", "roles", kWalk, "--roles", bad_role.string()},
           {"bvh", "roles", kWalk, "--roles", bad_joint.string()},
           {"bvh", "roles", kWalk, "--roles", "no-such-file.json"},
           {"bvh", "roles", "no-such-file.bvh"}}) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.code, 2) << args.back();
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("kinema bvh roles: ", 0), 0u) << r.err;
  }
  const auto r = run_cli({"bvh", "roles", kWalk, "--roles", bad_role.string()});
  EXPECT_NE(r.err.find("left_kneecap"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(":1:"), std::string::npos) << r.err;  // file:line:column
}

TEST(MocapSimulate, RefusesAMarkerOnARoleTheRoleFileRemoves) {
  const fs::path roles = scratch("no_finger.json");
  write(roles, "{\"left_finger\": null}");
  const auto r = run_cli({"mocap", "simulate", "--motion", kWalk, "--frames", "0:2",
                          "--wand-frames", "50", "--lframe-frames", "10", "--roles", roles.string(),
                          "-o", scratch("no_finger_take").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("marker LFIN"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("left_finger"), std::string::npos) << r.err;
}

TEST(MocapSimulate, FilmsABandaiNamcoFileWithItsPositionsReplacingTheOffsets) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const std::string file = (data / "bvh/bandai_namco/dataset-1_walk_normal_002.bvh").string();
  const auto roles = run_cli({"bvh", "roles", file, "--positions", "replace", "--json"});
  ASSERT_EQ(roles.code, 0) << roles.err;
  EXPECT_EQ(nlohmann::json::parse(roles.out)["roles"]["left_knee"], "LowerLeg_L");
  const auto r = run_cli({"mocap", "simulate", "--motion", file, "--positions", "replace",
                          "--frames", "0:3", "--wand-frames", "50", "--lframe-frames", "10",
                          "--resolution", "640x512", "-o", scratch("bandai_take").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["markers"], 43);
  EXPECT_EQ(summary["frames"], 3);
  EXPECT_DOUBLE_EQ(summary["length_scale"].get<double>(), 0.01);  // centimetres
  EXPECT_GT(summary["views"]["visible"].get<int>(), summary["views"]["occluded"].get<int>());
}

}  // namespace
}  // namespace kinema::cli
