// glTF export: read back with tinygltf's loader and evaluated independently (node hierarchy, TRS
// keys, skin) against kinema's FK; samples for the Khronos validator and Blender (tests/oracle/).
#include "kinema/io/gltf.hpp"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "kinema_test/matchers.hpp"
#include "kinema_test/paths.hpp"

#include "kinema/io/bvh.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"

namespace kinema::io {
namespace {

namespace fs = std::filesystem;

skeleton::Motion walk(double scale = 0.056444) {
  auto m = read_bvh(kinema::test::source_dir() / "examples/motions/cmu_walk.bvh",
                    {.length_scale = scale});
  KINEMA_ASSERT(m.has_value(), "bundled motion must read");
  return std::move(*m);
}

fs::path scratch(const std::string& name) {
  const fs::path dir = kinema::test::binary_dir() / "test-output" / "gltf";
  fs::create_directories(dir);
  return dir / name;
}

tinygltf::Model load(const fs::path& file) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = file.extension() == ".glb"
                      ? loader.LoadBinaryFromFile(&model, &err, &warn, file.string())
                      : loader.LoadASCIIFromFile(&model, &err, &warn, file.string());
  EXPECT_TRUE(ok) << err;
  EXPECT_TRUE(warn.empty()) << warn;
  return model;
}

template <class T>
const T* accessor_data(const tinygltf::Model& m, int accessor) {
  const auto& a = m.accessors[static_cast<std::size_t>(accessor)];
  const auto& v = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
  return reinterpret_cast<const T*>(m.buffers[static_cast<std::size_t>(v.buffer)].data.data() +
                                    v.byteOffset + a.byteOffset);
}

// World transforms of every node at key `key` of the file's first animation (LINEAR/STEP layout,
// or the value of each CUBICSPLINE triple), by an independent walk of the node tree.
std::vector<Eigen::Matrix4d> node_world(const tinygltf::Model& m, std::size_t key) {
  std::vector<Eigen::Vector3d> t(m.nodes.size(), Eigen::Vector3d::Zero());
  std::vector<Eigen::Quaterniond> r(m.nodes.size(), Eigen::Quaterniond::Identity());
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const auto& n = m.nodes[i];
    if (!n.translation.empty()) t[i] = {n.translation[0], n.translation[1], n.translation[2]};
    if (!n.rotation.empty())
      r[i] = Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
  }
  if (!m.animations.empty()) {
    for (const auto& c : m.animations[0].channels) {
      const auto& s = m.animations[0].samplers[static_cast<std::size_t>(c.sampler)];
      const float* out = accessor_data<float>(m, s.output);
      const std::size_t count = m.accessors[static_cast<std::size_t>(s.input)].count;
      const std::size_t k = std::min(key, count - 1);
      const std::size_t width = c.target_path == "rotation" ? 4 : 3;
      const std::size_t at = (s.interpolation == "CUBICSPLINE" ? 3 * k + 1 : k) * width;
      const auto node = static_cast<std::size_t>(c.target_node);
      if (width == 4)
        r[node] = Eigen::Quaterniond(out[at + 3], out[at], out[at + 1], out[at + 2]).normalized();
      else
        t[node] = {out[at], out[at + 1], out[at + 2]};
    }
  }
  std::vector<Eigen::Matrix4d> world(m.nodes.size(), Eigen::Matrix4d::Identity());
  std::vector<int> parent(m.nodes.size(), -1);
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    for (const int c : m.nodes[i].children)
      parent[static_cast<std::size_t>(c)] = static_cast<int>(i);
  }
  std::function<Eigen::Matrix4d(std::size_t)> global = [&](std::size_t i) -> Eigen::Matrix4d {
    Eigen::Matrix4d l = Eigen::Matrix4d::Identity();
    l.topLeftCorner<3, 3>() = r[i].toRotationMatrix();
    l.topRightCorner<3, 1>() = t[i];
    return parent[i] < 0 ? l : Eigen::Matrix4d(global(static_cast<std::size_t>(parent[i])) * l);
  };
  for (std::size_t i = 0; i < m.nodes.size(); ++i) world[i] = global(i);
  return world;
}

void expect_matches_fk(const skeleton::Motion& motion, const tinygltf::Model& m,
                       const Eigen::Matrix4d& wrap) {
  const auto& s = motion.skeleton;
  std::vector<math::RigidTransform> w(s.joint_count());
  for (const std::size_t f : {std::size_t{0}, motion.frame_count / 2, motion.frame_count - 1}) {
    skeleton::forward_kinematics(s, motion.frame(f), w);
    const auto nodes = node_world(m, f);
    for (std::size_t k = 0; k < s.joint_count(); ++k) {
      ASSERT_EQ(m.nodes[k].name, s.name(skeleton::JointId{static_cast<int>(k)}));
      const Eigen::Matrix4d expected = wrap * w[k].matrix();
      EXPECT_LT((nodes[k] - expected).cwiseAbs().maxCoeff(), 2e-5)
          << "frame " << f << " joint " << m.nodes[k].name;
    }
  }
}

TEST(Gltf, ReadsBackAsTheSameMotionAndSkin) {
  const auto motion = walk();
  const auto file = scratch("walk_test.gltf");
  ASSERT_TRUE(write_gltf(file, motion).has_value());
  EXPECT_TRUE(fs::exists(scratch("walk_test.bin")));
  const auto m = load(file);
  ASSERT_EQ(m.skins.size(), 1u);
  ASSERT_EQ(m.animations.size(), 1u);
  expect_matches_fk(motion, m, Eigen::Matrix4d::Identity());
  // Inverse bind matrices undo the rest pose: IBM · world_rest = identity for every joint.
  const auto rest = node_world(tinygltf::Model(m), 0);
  tinygltf::Model still = m;
  still.animations.clear();
  const auto bind = node_world(still, 0);
  const float* ibm = accessor_data<float>(m, m.skins[0].inverseBindMatrices);
  for (std::size_t k = 0; k < m.skins[0].joints.size(); ++k) {
    const Eigen::Matrix4d inv = Eigen::Map<const Eigen::Matrix4f>(ibm + 16 * k).cast<double>();
    EXPECT_LT(
        (inv * bind[static_cast<std::size_t>(m.skins[0].joints[k])] - Eigen::Matrix4d::Identity())
            .cwiseAbs()
            .maxCoeff(),
        1e-5);
  }
  // The figure: one box (24 vertices) per bone of non-zero length.
  const auto& prim = m.meshes.at(0).primitives.at(0);
  EXPECT_EQ(m.accessors[static_cast<std::size_t>(prim.attributes.at("POSITION"))].count % 24, 0u);
  EXPECT_GT(m.accessors[static_cast<std::size_t>(prim.attributes.at("POSITION"))].count, 24u * 20);
}

TEST(Gltf, BinaryZUpCubicAndCameras) {
  auto motion = walk();
  const auto z_up = skeleton::change_basis(motion, skeleton::y_up_to_z_up());
  GltfCamera camera;
  camera.name = "follow";
  for (int i = 0; i < 5; ++i) {
    camera.times.push_back(0.5 * i);
    // Looking along world +x (kinema: +z forward): a quarter turn about y.
    camera.world_from_camera.push_back(
        {math::Quat(Eigen::AngleAxisd(math::kHalfPi, math::Vec3::UnitY())),
         math::Vec3(-3, 1, 0.1 * i)});
  }
  const auto file = scratch("walk_test.glb");
  ASSERT_TRUE(write_gltf(file, z_up,
                         {.binary = true,
                          .interpolation = GltfInterpolation::kCubicSpline,
                          .up = GltfSourceUp::kZ,
                          .cameras = {camera}})
                  .has_value());
  const auto m = load(file);
  // The Z-up motion under its wrapper lands where the Y-up one is.
  Eigen::Matrix4d wrap = Eigen::Matrix4d::Identity();
  wrap.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(-math::kHalfPi, math::Vec3::UnitX()).toRotationMatrix();
  expect_matches_fk(z_up, m, wrap);
  for (const auto& s : m.animations[0].samplers) {
    const auto& in = m.accessors[static_cast<std::size_t>(s.input)];
    const auto& out = m.accessors[static_cast<std::size_t>(s.output)];
    EXPECT_EQ(s.interpolation, "CUBICSPLINE");
    EXPECT_EQ(out.count, 3 * in.count);
  }
  ASSERT_EQ(m.cameras.size(), 1u);
  // glTF cameras look along −z: the camera node's −z is world +x (before the Z-up wrapper: the
  // camera path is given in the motion's Z-up world, so it is turned with it).
  std::size_t node = 0;
  while (m.nodes[node].camera != 0) ++node;
  const auto world = node_world(m, 2);
  const Eigen::Vector3d forward = -world[node].block<3, 1>(0, 2);
  EXPECT_LT((forward - wrap.topLeftCorner<3, 3>() * Eigen::Vector3d::UnitX()).norm(), 1e-6);
  EXPECT_LT(
      (world[node].block<3, 1>(0, 3) - wrap.topLeftCorner<3, 3>() * Eigen::Vector3d(-3, 1, 0.2))
          .norm(),
      1e-6);
}

TEST(Gltf, RejectsBadCameras) {
  GltfCamera camera;
  camera.times = {0.0, 0.0};
  camera.world_from_camera.resize(2);
  const auto r = format_gltf(walk(), {.cameras = {camera}});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().message, "camera 'camera' has times that do not increase");
  camera.times = {0.0};
  EXPECT_FALSE(format_gltf(walk(), {.cameras = {camera}}).has_value());
}

// Writes the files tests/oracle/gltf_validate.mjs and tests/oracle/blender_gltf.py check, and the
// reference joint positions (glTF world, metres) the Blender import must reproduce.
TEST(GltfOracle, WritesSamples) {
  const fs::path dir = kinema::test::binary_dir() / "oracle" / "gltf";
  fs::create_directories(dir);
  const auto motion = walk();
  ASSERT_TRUE(write_gltf(dir / "walk.gltf", motion).has_value());
  ASSERT_TRUE(write_gltf(dir / "walk_step.glb", motion,
                         {.binary = true, .interpolation = GltfInterpolation::kStep})
                  .has_value());
  const auto z_up = skeleton::change_basis(motion, skeleton::y_up_to_z_up());
  GltfCamera camera;
  for (int i = 0; i < 4; ++i) {
    camera.times.push_back(0.7 * i);
    camera.world_from_camera.push_back(
        {math::Quat(Eigen::AngleAxisd(0.3 * i, math::Vec3::UnitZ())), math::Vec3(4, -2, 1.5)});
  }
  ASSERT_TRUE(write_gltf(dir / "walk_cubic_zup.glb", z_up,
                         {.binary = true,
                          .interpolation = GltfInterpolation::kCubicSpline,
                          .up = GltfSourceUp::kZ,
                          .cameras = {camera}})
                  .has_value());
  // A camera flying the bundled path file, next to the Z-up walk (kinema paths are Z-up).
  const auto spec = read_path_json(kinema::test::source_dir() / "examples/paths/flyby_camera.json");
  ASSERT_TRUE(spec.has_value()) << spec.error().to_string();
  const auto flyby = camera_from_path(*spec, motion.frame_time, "flyby");
  ASSERT_TRUE(flyby.has_value()) << flyby.error().message;
  EXPECT_DOUBLE_EQ(flyby->times.back(), spec->duration);
  ASSERT_TRUE(
      write_gltf(dir / "walk_flyby_zup.gltf", z_up, {.up = GltfSourceUp::kZ, .cameras = {*flyby}})
          .has_value());
  EXPECT_FALSE(camera_from_path(*spec, 0.0).has_value());
  nlohmann::json ref;
  ref["file"] = "walk.gltf";
  std::vector<math::RigidTransform> w(motion.skeleton.joint_count());
  double lo = 1e300, hi = -1e300;
  for (std::size_t f = 0; f < motion.frame_count; f += 1) {
    skeleton::forward_kinematics(motion.skeleton, motion.frame(f), w);
    for (const auto& t : w) {
      lo = std::min(lo, t.translation.y());
      hi = std::max(hi, t.translation.y());
    }
    if (f % 60 != 0) continue;
    nlohmann::json joints;
    for (std::size_t k = 0; k < w.size(); ++k) {
      joints[motion.skeleton.name(skeleton::JointId{static_cast<int>(k)})] = {
          w[k].translation.x(), w[k].translation.y(), w[k].translation.z()};
    }
    ref["samples"].push_back(
        {{"time", static_cast<double>(f) * motion.frame_time}, {"joints", joints}});
  }
  ref["height"] = hi - lo;
  std::ofstream(dir / "walk_fk.json") << ref.dump(1);
}

}  // namespace
}  // namespace kinema::io
