// `kinema bvh info`, `kinema bvh fk` and `kinema convert`, in process.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "kinema_test/cli_runner.hpp"
#include "kinema_test/paths.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/core/file.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"

namespace kinema::cli {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

const std::string kWalk = kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh";

fs::path scratch(const std::string& name) {
  const fs::path dir = kinema::test::binary_dir() / "test-output" / "cli-bvh";
  fs::create_directories(dir);
  return dir / name;
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(BvhInfo, TextAndJson) {
  const auto text = run_cli({"bvh", "info", kWalk});
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(
      text.out.find("31 joints + 7 end sites, 96 channels, 278 frames at 0.0083333 s (120 fps)"),
      std::string::npos)
      << text.out;
  EXPECT_NE(
      text.out.find("Hips: 6 channels Xposition Yposition Zposition Zrotation Yrotation Xrotation"),
      std::string::npos);
  const auto json = run_cli({"bvh", "info", kWalk, "--json"});
  ASSERT_EQ(json.code, 0) << json.err;
  const auto doc = nlohmann::json::parse(json.out);
  EXPECT_EQ(doc["joints"], 31);
  EXPECT_EQ(doc["end_sites"], 7);
  EXPECT_EQ(doc["frames"], 278);
  EXPECT_DOUBLE_EQ(doc["frame_time"].get<double>(), 0.0083333);
  EXPECT_NEAR(doc["duration"].get<double>(), 277 * 0.0083333, 1e-12);
  EXPECT_EQ(doc["joint_list"][1]["parent"], "Hips");
  EXPECT_EQ(doc["joint_list"][0]["channels"].size(), 6u);
  // The bounding box holds every joint of every frame.
  const auto motion = io::read_bvh(kWalk);
  ASSERT_TRUE(motion.has_value());
  std::vector<math::RigidTransform> w(motion->skeleton.joint_count());
  skeleton::forward_kinematics(motion->skeleton, motion->frame(100), w);
  for (const auto& t : w) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(doc["bounding_box"]["min"][i].get<double>(), t.translation[i]);
      EXPECT_GE(doc["bounding_box"]["max"][i].get<double>(), t.translation[i]);
    }
  }
}

TEST(BvhFk, PrintsTheDocumentedJson) {
  const auto o =
      run_cli({"bvh", "fk", kWalk, "--frames", "0,277", "--joints", "Hips,LeftToeBase_End"});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto doc = nlohmann::json::parse(o.out);
  ASSERT_EQ(doc["frames"].size(), 2u);
  EXPECT_EQ(doc["frames"][1]["frame"], 277);
  const auto& toe = doc["frames"][1]["joints"]["LeftToeBase_End"];
  ASSERT_EQ(toe["position"].size(), 3u);
  ASSERT_EQ(toe["rotation"].size(), 4u);
  EXPECT_EQ(doc["frames"][0]["joints"].size(), 2u);
  const auto motion = io::read_bvh(kWalk);
  std::vector<math::RigidTransform> w(motion->skeleton.joint_count());
  skeleton::forward_kinematics(motion->skeleton, motion->frame(277), w);
  const auto& expected = w[motion->skeleton.find("LeftToeBase_End").index()];
  for (int i = 0; i < 3; ++i)
    EXPECT_DOUBLE_EQ(toe["position"][i].get<double>(), expected.translation[i]);
  EXPECT_DOUBLE_EQ(toe["rotation"][0].get<double>(), expected.rotation.w());
  // Root position at frame 0 is the file's first three values (the root OFFSET is zero).
  const auto& hips = doc["frames"][0]["joints"]["Hips"]["position"];
  EXPECT_DOUBLE_EQ(hips[1].get<double>(), motion->frame(0)[1]);
  // The walk's root OFFSET is zero, so replacing it changes nothing.
  const auto replaced = run_cli({"bvh", "fk", kWalk, "--frames", "0,277", "--joints",
                                 "Hips,LeftToeBase_End", "--positions", "replace"});
  EXPECT_EQ(replaced.out, o.out);
  const auto all = run_cli({"bvh", "fk", kWalk, "--frames", "all"});
  ASSERT_EQ(all.code, 0);
  const auto every = nlohmann::json::parse(all.out);
  EXPECT_EQ(every["frames"].size(), 278u);
  EXPECT_EQ(every["frames"][0]["joints"].size(), 38u);  // 31 joints + 7 end sites
}

TEST(BvhCommands, BadInputIsOneLineAndExitTwo) {
  const auto bad = scratch("broken.bvh");
  ASSERT_TRUE(core::write_file_atomic(bad, "HIERARCHY\nROOT a\n{\n OFFSET 0 0\n}\n").has_value());
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"bvh", "info", "/nonexistent.bvh"},
           {"bvh", "info", bad.string()},
           {"bvh", "fk", kWalk, "--frames", "278"},
           {"bvh", "fk", kWalk, "--frames", "1,x"},
           {"bvh", "fk", kWalk, "--frames", "0", "--joints", "Tail"},
           {"bvh", "fk", kWalk},
           {"bvh", "fk", kWalk, "--frames", "0", "--positions", "ignore"},
           {"convert", kWalk, "-o", scratch("out.fbx").string()},
           {"convert", kWalk, "-o", scratch("out.bvh").string(), "--up", "x"},
           {"convert", kWalk, "-o", scratch("out.bvh").string(), "--scale", "-1"},
           {"convert", kWalk, "-o", scratch("out.bvh").string(), "--fps", "0"},
           {"convert", bad.string(), "-o", scratch("out.bvh").string()}}) {
    const auto o = run_cli(args);
    EXPECT_EQ(o.code, 2) << ::testing::PrintToString(args);
    EXPECT_EQ(lines(o.err), 1) << o.err;
  }
  const auto o = run_cli({"bvh", "info", bad.string()});
  EXPECT_NE(o.err.find("broken.bvh:4:"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(scratch("out.bvh")));
}

TEST(Convert, BvhGltfGlbWithScaleUpAndFps) {
  const auto bvh = scratch("walk_30fps.bvh");
  auto o = run_cli({"convert", kWalk, "-o", bvh.string(), "--fps", "30", "--scale", "0.056444"});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto m = io::read_bvh(bvh);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->frame_count, 70u);  // 277/120 s at 30 fps: frames 0 … 69
  EXPECT_DOUBLE_EQ(m->frame_time, 1.0 / 30.0);
  const auto original = io::read_bvh(kWalk, {.length_scale = 0.056444});
  // Frame 10 at 30 fps is frame 40 at 120 fps: the same pose (6 decimals written).
  std::vector<math::RigidTransform> a(m->skeleton.joint_count()), b(a.size());
  skeleton::forward_kinematics(m->skeleton, m->frame(10), a);
  skeleton::forward_kinematics(original->skeleton, original->frame(40), b);
  for (std::size_t k = 0; k < a.size(); ++k)
    EXPECT_LT((a[k].translation - b[k].translation).norm(), 1e-5);
  o = run_cli({"convert", kWalk, "-o", scratch("walk_z.bvh").string(), "--up", "z", "--lossless"});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto z = io::read_bvh(scratch("walk_z.bvh"));
  ASSERT_TRUE(z.has_value());
  std::vector<math::RigidTransform> zw(z->skeleton.joint_count()), yw(zw.size());
  const auto y = io::read_bvh(kWalk);
  skeleton::forward_kinematics(z->skeleton, z->frame(5), zw);
  skeleton::forward_kinematics(y->skeleton, y->frame(5), yw);
  for (std::size_t k = 0; k < zw.size(); ++k) {
    EXPECT_NEAR(zw[k].translation.z(), yw[k].translation.y(), 1e-9);
    EXPECT_NEAR(zw[k].translation.y(), -yw[k].translation.z(), 1e-9);
  }
  o = run_cli({"convert", kWalk, "-o", scratch("walk.gltf").string(), "--scale", "0.056444"});
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(fs::exists(scratch("walk.bin")));
  o = run_cli(
      {"convert", kWalk, "-o", scratch("walk.glb").string(), "--scale", "0.056444", "--up", "z"});
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_GT(fs::file_size(scratch("walk.glb")), 10000u);
  const std::string flyby =
      kinema::test::source_dir().string() + "/examples/paths/flyby_camera.json";
  o = run_cli({"convert", kWalk, "-o", scratch("walk_cam.gltf").string(), "--scale", "0.056444",
               "--up", "z", "--camera", flyby});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto gltf = nlohmann::json::parse(*core::read_file(scratch("walk_cam.gltf")));
  ASSERT_EQ(gltf["cameras"].size(), 1u);
  EXPECT_EQ(gltf["animations"][0]["channels"].size() % 2, 0u);
  o = run_cli({"convert", kWalk, "-o", scratch("walk_cam.bvh").string(), "--camera", flyby});
  EXPECT_EQ(o.code, 2);
}

}  // namespace
}  // namespace kinema::cli
