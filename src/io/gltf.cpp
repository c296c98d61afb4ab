#include "kinema/io/gltf.hpp"

#include <fmt/format.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <span>
#include <sstream>

#include <nlohmann/json.hpp>

#include "kinema/core/file.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;
using skeleton::JointId;

constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

// Appends typed arrays to the single buffer as 4-byte aligned buffer views with accessors.
class Buffers {
 public:
  explicit Buffers(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }

  int view(const void* bytes, std::size_t size, int target) {
    auto& data = model_.buffers[0].data;
    while (data.size() % 4 != 0) data.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = data.size();
    v.byteLength = size;
    if (target != 0) v.target = target;
    const auto* p = static_cast<const unsigned char*>(bytes);
    data.insert(data.end(), p, p + size);
    model_.bufferViews.push_back(v);
    return static_cast<int>(model_.bufferViews.size()) - 1;
  }

  // `components` floats per element: 1 scalar, 3 VEC3, 4 VEC4, 16 MAT4.
  int floats(const std::vector<float>& values, int components, bool bounds, int target = 0) {
    const int type = components == 1   ? TINYGLTF_TYPE_SCALAR
                     : components == 3 ? TINYGLTF_TYPE_VEC3
                     : components == 4 ? TINYGLTF_TYPE_VEC4
                                       : TINYGLTF_TYPE_MAT4;
    tinygltf::Accessor a;
    a.bufferView = view(values.data(), values.size() * sizeof(float), target);
    a.componentType = kFloat;
    a.count = values.size() / static_cast<std::size_t>(components);
    a.type = type;
    if (bounds) {
      a.minValues.assign(static_cast<std::size_t>(components), HUGE_VAL);
      a.maxValues.assign(static_cast<std::size_t>(components), -HUGE_VAL);
      for (std::size_t i = 0; i < values.size(); ++i) {
        const std::size_t c = i % static_cast<std::size_t>(components);
        a.minValues[c] = std::min(a.minValues[c], static_cast<double>(values[i]));
        a.maxValues[c] = std::max(a.maxValues[c], static_cast<double>(values[i]));
      }
    }
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  int shorts(const std::vector<std::uint16_t>& values, int type, int target) {
    tinygltf::Accessor a;
    a.bufferView = view(values.data(), values.size() * sizeof(std::uint16_t), target);
    a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    a.type = type;
    a.count = values.size() / (type == TINYGLTF_TYPE_VEC4 ? 4 : 1);
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  int indices(const std::vector<std::uint32_t>& values) {
    tinygltf::Accessor a;
    a.bufferView = view(values.data(), values.size() * sizeof(std::uint32_t),
                        TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    a.type = TINYGLTF_TYPE_SCALAR;
    a.count = values.size();
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size()) - 1;
  }

 private:
  tinygltf::Model& model_;
};

void push(std::vector<float>& out, const math::Vec3& v) {
  for (int i = 0; i < 3; ++i) out.push_back(static_cast<float>(v[i]));
}

void set_trs(tinygltf::Node& node, const math::RigidTransform& t) {
  if (!t.translation.isZero(0.0))
    node.translation = {t.translation.x(), t.translation.y(), t.translation.z()};
  if (!t.rotation.vec().isZero(0.0))
    node.rotation = {t.rotation.x(), t.rotation.y(), t.rotation.z(), t.rotation.w()};
}

// One key track: values per key (3 or 4 floats each), laid out for the interpolation.
std::vector<float> sampler_output(const std::vector<math::Vec4>& keys, int components,
                                  GltfInterpolation interpolation, double dt) {
  std::vector<float> out;
  const std::size_t n = keys.size();
  const auto put = [&](const math::Vec4& v) {
    for (int c = 0; c < components; ++c) out.push_back(static_cast<float>(v[c]));
  };
  if (interpolation != GltfInterpolation::kCubicSpline) {
    for (const auto& k : keys) put(k);
    return out;
  }
  for (std::size_t i = 0; i < n; ++i) {
    math::Vec4 tangent = math::Vec4::Zero();
    if (n > 1) {
      const std::size_t a = i == 0 ? 0 : i - 1;
      const std::size_t b = i + 1 == n ? n - 1 : i + 1;
      tangent = (keys[b] - keys[a]) / (static_cast<double>(b - a) * dt);
    }
    put(tangent);
    put(keys[i]);
    put(tangent);
  }
  return out;
}

// Appends a box from `a` to `b` (world) skinned to joint `joint`.
void add_box(const math::Vec3& a, const math::Vec3& b, double width, std::uint16_t joint,
             std::vector<float>& positions, std::vector<float>& normals,
             std::vector<std::uint16_t>& joints, std::vector<float>& weights,
             std::vector<std::uint32_t>& indices) {
  const math::Vec3 axis = (b - a).normalized();
  math::Vec3 u = axis.unitOrthogonal();
  const math::Vec3 v = axis.cross(u);
  u *= 0.5 * width;
  const math::Vec3 vv = v * (0.5 * width);
  const math::Vec3 corner[8] = {a - u - vv, a + u - vv, a + u + vv, a - u + vv,
                                b - u - vv, b + u - vv, b + u + vv, b - u + vv};
  // Faces as corner quads, counter-clockwise seen from outside.
  static constexpr int kFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                       {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (const auto& face : kFaces) {
    const auto base = static_cast<std::uint32_t>(positions.size() / 3);
    const math::Vec3 normal =
        (corner[face[1]] - corner[face[0]]).cross(corner[face[2]] - corner[face[0]]).normalized();
    for (const int c : face) {
      push(positions, corner[c]);
      push(normals, normal);
      joints.insert(joints.end(), {joint, 0, 0, 0});
      weights.insert(weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
    }
    indices.insert(indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
}

core::Result<void> check_camera(const GltfCamera& c) {
  const auto bad = [&](const std::string& why) {
    return core::invalid_argument(fmt::format("camera '{}' {}", c.name, why));
  };
  if (c.times.size() != c.world_from_camera.size())
    return bad("has a different number of times and transforms");
  if (c.times.empty()) return bad("has no keys");
  for (std::size_t i = 0; i < c.times.size(); ++i) {
    if (!std::isfinite(c.times[i]) || (i > 0 && !(c.times[i] > c.times[i - 1])))
      return bad("has times that do not increase");
    if (!c.world_from_camera[i].translation.allFinite() ||
        !c.world_from_camera[i].rotation.coeffs().allFinite()) {
      return bad("has a non-finite transform");
    }
  }
  if (!(c.yfov > 0 && c.yfov < math::kPi) || !(c.aspect_ratio > 0) || !(c.znear > 0) ||
      !std::isfinite(c.aspect_ratio) || !std::isfinite(c.znear) || !(c.zfar > c.znear) ||
      !std::isfinite(c.zfar)) {
    return bad("needs a field of view in (0, π), a positive aspect ratio and 0 < znear < zfar");
  }
  return core::ok();
}

}  // namespace

core::Result<GltfCamera> camera_from_path(const PathSpec& spec, double frame_time,
                                          std::string name) {
  if (!(frame_time > 0.0) || !std::isfinite(frame_time)) {
    return core::invalid_argument("a camera's frame time must be positive");
  }
  const double keys = std::floor(spec.duration / frame_time + 1e-9) + 1.0;
  if (!(keys < 1e6))
    return core::invalid_argument("the camera path would have over a million keys");
  const auto n = std::max<std::size_t>(2, static_cast<std::size_t>(keys));
  auto frames = sample_frames(spec, n);
  if (!frames) return frames.error();
  GltfCamera camera;
  camera.name = std::move(name);
  for (std::size_t i = 0; i < n; ++i) {
    camera.times.push_back(spec.duration * static_cast<double>(i) / static_cast<double>(n - 1));
    camera.world_from_camera.push_back({(*frames)[i].rotation, (*frames)[i].position});
  }
  return camera;
}

namespace {

// The glTF document under construction: the model and its one buffer.
struct Document {
  tinygltf::Model model;
  Buffers buffers{model};

  Document() {
    model.asset.version = "2.0";
    model.asset.generator = "kinema";
  }
  Document(const Document&) = delete;
  Document& operator=(const Document&) = delete;

  int add_node(tinygltf::Node node) {
    model.nodes.push_back(std::move(node));
    return static_cast<int>(model.nodes.size()) - 1;
  }
};

// What the export refuses before writing anything: bad cameras, more joints than the figure's
// 16-bit joint indices hold, camera times that float32 keys cannot keep apart.
core::Result<void> check_export(const skeleton::Motion& motion, const GltfWriteOptions& options) {
  for (const GltfCamera& c : options.cameras) KINEMA_TRY(check_camera(c));
  if (motion.skeleton.joint_count() > 65535)
    return core::make_error(ErrorCode::kUnsupported, "glTF export handles at most 65535 joints");
  for (const GltfCamera& camera : options.cameras) {
    for (std::size_t i = 1; i < camera.times.size(); ++i) {
      if (!(static_cast<float>(camera.times[i]) > static_cast<float>(camera.times[i - 1]))) {
        return core::invalid_argument(
            fmt::format("camera '{}' has times closer than float precision", camera.name));
      }
    }
  }
  return core::ok();
}

// One node per joint with its rest local transform, children in the skeleton's order.
void add_joint_nodes(Document& doc, const skeleton::Skeleton& s,
                     std::span<const math::RigidTransform> local) {
  for (std::size_t k = 0; k < s.joint_count(); ++k) {
    tinygltf::Node node;
    node.name = s.name(JointId{static_cast<int>(k)});
    set_trs(node, local[k]);
    for (const JointId c : s.children(JointId{static_cast<int>(k)}))
      node.children.push_back(c.value());
    doc.add_node(std::move(node));
  }
}

// A perspective camera and its node per camera; the nodes' indices.
std::vector<int> add_camera_nodes(Document& doc, std::span<const GltfCamera> cameras) {
  std::vector<int> nodes;
  for (const GltfCamera& c : cameras) {
    tinygltf::Camera camera;
    camera.type = "perspective";
    camera.name = c.name;
    camera.perspective.yfov = c.yfov;
    camera.perspective.aspectRatio = c.aspect_ratio;
    camera.perspective.znear = c.znear;
    camera.perspective.zfar = c.zfar;
    doc.model.cameras.push_back(camera);
    tinygltf::Node node;
    node.name = c.name;
    node.camera = static_cast<int>(doc.model.cameras.size()) - 1;
    nodes.push_back(doc.add_node(std::move(node)));
  }
  return nodes;
}

// The skinned box figure along the bones (world = the rest pose's world transforms, before the
// Z-up `wrap`); its node's index, or nullopt when there is no bone to draw.
std::optional<int> add_figure(Document& doc, const skeleton::Skeleton& s,
                              std::span<const math::RigidTransform> world,
                              const math::RigidTransform& wrap) {
  const std::size_t n = s.joint_count();
  math::Vec3 lo = world[0].translation, hi = world[0].translation;
  for (const auto& w : world) {
    lo = lo.cwiseMin(w.translation);
    hi = hi.cwiseMax(w.translation);
  }
  const double height = std::max((hi - lo).maxCoeff(), 1e-6);
  std::vector<float> positions, normals, weights;
  std::vector<std::uint16_t> joints;
  std::vector<std::uint32_t> indices;
  for (std::size_t k = 0; k < n; ++k) {
    const JointId p = s.parent(JointId{static_cast<int>(k)});
    if (!p.valid()) continue;
    const math::Vec3 a = wrap.apply(world[p.index()].translation);
    const math::Vec3 b = wrap.apply(world[k].translation);
    const double length = (b - a).norm();
    if (length < 1e-6 * height) continue;
    add_box(a, b, std::max(0.1 * length, 0.01 * height), static_cast<std::uint16_t>(p.value()),
            positions, normals, joints, weights, indices);
  }
  if (indices.empty()) return std::nullopt;
  Buffers& buffers = doc.buffers;
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] =
      buffers.floats(positions, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
  primitive.attributes["NORMAL"] = buffers.floats(normals, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  primitive.attributes["JOINTS_0"] =
      buffers.shorts(joints, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
  primitive.attributes["WEIGHTS_0"] =
      buffers.floats(weights, 4, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  primitive.indices = buffers.indices(indices);
  tinygltf::Material material;
  material.name = "figure";
  material.pbrMetallicRoughness.baseColorFactor = {0.8, 0.55, 0.3, 1.0};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  doc.model.materials.push_back(material);
  primitive.material = 0;
  tinygltf::Mesh mesh;
  mesh.name = "figure";
  mesh.primitives.push_back(primitive);
  doc.model.meshes.push_back(mesh);
  tinygltf::Skin skin;
  skin.name = "skeleton";
  std::vector<float> inverse_bind;
  for (std::size_t k = 0; k < n; ++k) {
    skin.joints.push_back(static_cast<int>(k));
    const math::Mat4 m = (wrap * world[k]).inverse().matrix();
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r)
        inverse_bind.push_back(static_cast<float>(m(r, c)));  // column-major
    }
  }
  if (s.roots().size() == 1) skin.skeleton = s.roots().front().value();
  skin.inverseBindMatrices = buffers.floats(inverse_bind, 16, false);
  doc.model.skins.push_back(skin);
  tinygltf::Node node;
  node.name = "figure";
  node.mesh = 0;
  node.skin = 0;
  return doc.add_node(std::move(node));
}

// The one animation: a sampler and a channel per animated property.
class AnimationWriter {
 public:
  AnimationWriter(Document& doc, GltfInterpolation interpolation)
      : doc_(doc), interpolation_(interpolation) {
    animation_.name = "motion";
  }

  // Key times (seconds) as the float input accessor.
  int input(const std::vector<float>& times) { return doc_.buffers.floats(times, 1, true); }

  // `keys` (3 or 4 components used) of node's `path` at the times of `input`, dt apart on average.
  void add_track(int node, const char* path, int input, const std::vector<math::Vec4>& keys,
                 int components, double dt) {
    tinygltf::AnimationSampler sampler;
    sampler.input = input;
    sampler.interpolation = std::string(to_string(interpolation_));
    sampler.output = doc_.buffers.floats(sampler_output(keys, components, interpolation_, dt),
                                         components, false);
    animation_.samplers.push_back(sampler);
    tinygltf::AnimationChannel channel;
    channel.sampler = static_cast<int>(animation_.samplers.size()) - 1;
    channel.target_node = node;
    channel.target_path = path;
    animation_.channels.push_back(channel);
  }

  // Adds the animation to the model unless nothing moves.
  void finish() {
    if (!animation_.channels.empty()) doc_.model.animations.push_back(animation_);
  }

 private:
  Document& doc_;
  GltfInterpolation interpolation_;
  tinygltf::Animation animation_;
};

// Every articulated joint's translation and rotation that moves, at the motion's frame times.
void add_joint_animation(AnimationWriter& animation, const skeleton::Motion& motion) {
  if (motion.frame_count == 0) return;
  const skeleton::Skeleton& s = motion.skeleton;
  const std::size_t n = s.joint_count();
  std::vector<float> times;
  for (std::size_t f = 0; f < motion.frame_count; ++f)
    times.push_back(static_cast<float>(static_cast<double>(f) * motion.frame_time));
  const int input = animation.input(times);
  std::vector<std::vector<math::Vec4>> translation(n), rotation(n);
  std::vector<math::RigidTransform> frame_local(n);
  for (std::size_t f = 0; f < motion.frame_count; ++f) {
    skeleton::local_transforms(s, motion.frame(f), frame_local);
    for (std::size_t k = 0; k < n; ++k) {
      const auto& t = frame_local[k].translation;
      math::Quat q = frame_local[k].rotation.normalized();
      if (!rotation[k].empty() &&
          math::Vec4(q.x(), q.y(), q.z(), q.w()).dot(rotation[k].back()) < 0)
        q.coeffs() = -q.coeffs();
      translation[k].emplace_back(t.x(), t.y(), t.z(), 0.0);
      rotation[k].emplace_back(q.x(), q.y(), q.z(), q.w());
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    const JointId j{static_cast<int>(k)};
    if (s.position_count(j) == 0) continue;
    const auto moves = [](const std::vector<math::Vec4>& keys) {
      return std::any_of(keys.begin(), keys.end(), [&](const math::Vec4& v) {
        return (v - keys.front()).cwiseAbs().maxCoeff() > 0.0;
      });
    };
    if (moves(translation[k]))
      animation.add_track(static_cast<int>(k), "translation", input, translation[k], 3,
                          motion.frame_time);
    if (moves(rotation[k]))
      animation.add_track(static_cast<int>(k), "rotation", input, rotation[k], 4,
                          motion.frame_time);
  }
}

// Each camera's first pose on its node and, with more than one key, its animation. kinema looks
// along +z, glTF along −z: the rotation turns half a turn about y.
void add_camera_animation(Document& doc, AnimationWriter& animation,
                          std::span<const GltfCamera> cameras, std::span<const int> nodes) {
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    const GltfCamera& camera = cameras[c];
    std::vector<float> times;
    std::vector<math::Vec4> translation, rotation;
    const math::Quat flip(0, 0, 1, 0);
    for (std::size_t i = 0; i < camera.times.size(); ++i) {
      times.push_back(static_cast<float>(camera.times[i]));
      const auto& w = camera.world_from_camera[i];
      math::Quat q = (w.rotation.normalized() * flip).normalized();
      if (!rotation.empty() && math::Vec4(q.x(), q.y(), q.z(), q.w()).dot(rotation.back()) < 0)
        q.coeffs() = -q.coeffs();
      translation.emplace_back(w.translation.x(), w.translation.y(), w.translation.z(), 0.0);
      rotation.emplace_back(q.x(), q.y(), q.z(), q.w());
    }
    set_trs(doc.model.nodes[static_cast<std::size_t>(nodes[c])],
            {math::Quat(rotation[0][3], rotation[0][0], rotation[0][1], rotation[0][2]),
             translation[0].head<3>()});
    if (times.size() > 1) {
      const int input = animation.input(times);
      const double dt =
          (camera.times.back() - camera.times.front()) / static_cast<double>(times.size() - 1);
      animation.add_track(nodes[c], "translation", input, translation, 3, dt);
      animation.add_track(nodes[c], "rotation", input, rotation, 4, dt);
    }
  }
}

// The .glb, or the .gltf JSON (its buffer pointed at `bin_name`) and the .bin.
core::Result<GltfBytes> serialise(tinygltf::Model& model, bool binary,
                                  const std::string& bin_name) {
  if (model.buffers[0].data.empty()) {
    model.buffers.clear();
  } else if (!binary) {
    model.buffers[0].uri.clear();
  }
  tinygltf::TinyGLTF writer;
  std::ostringstream stream;
  GltfBytes bytes;
  if (binary) {
    if (!writer.WriteGltfSceneToStream(&model, stream, false, true)) {
      return core::make_error(ErrorCode::kIo, "tinygltf could not write the binary glTF");
    }
    bytes.main = stream.str();
    return bytes;
  }
  if (!model.buffers.empty()) {
    const auto& data = model.buffers[0].data;
    bytes.bin.assign(reinterpret_cast<const char*>(data.data()), data.size());
  }
  if (!writer.WriteGltfSceneToStream(&model, stream, true, false)) {
    return core::make_error(ErrorCode::kIo, "tinygltf could not write the glTF JSON");
  }
  // tinygltf embeds buffers written to a stream as data URIs; point the buffer at the .bin instead.
  auto json = nlohmann::json::parse(stream.str(), nullptr, false);
  if (json.is_discarded())
    return core::make_error(ErrorCode::kIo, "tinygltf wrote JSON that does not parse");
  if (json.contains("buffers")) json["buffers"][0]["uri"] = bin_name;
  bytes.main = json.dump(1) + "\n";
  return bytes;
}

}  // namespace

std::string_view to_string(GltfInterpolation interpolation) noexcept {
  switch (interpolation) {
    case GltfInterpolation::kStep:
      return "STEP";
    case GltfInterpolation::kCubicSpline:
      return "CUBICSPLINE";
    default:
      return "LINEAR";
  }
}

core::Result<GltfInterpolation> parse_gltf_interpolation(std::string_view name) {
  for (const GltfInterpolation i :
       {GltfInterpolation::kLinear, GltfInterpolation::kStep, GltfInterpolation::kCubicSpline}) {
    if (to_string(i) == name) return i;
  }
  return core::parse_error(
      fmt::format("unknown glTF interpolation '{}'; use one of LINEAR, STEP, CUBICSPLINE", name));
}

std::string_view to_string(GltfSourceUp up) noexcept { return up == GltfSourceUp::kZ ? "z" : "y"; }

core::Result<GltfSourceUp> parse_gltf_source_up(std::string_view name) {
  if (name == "y") return GltfSourceUp::kY;
  if (name == "z") return GltfSourceUp::kZ;
  return core::parse_error(fmt::format("unknown up axis '{}'; use one of y, z", name));
}

core::Result<GltfBytes> format_gltf(const skeleton::Motion& motion, const GltfWriteOptions& options,
                                    const std::string& bin_name) {
  KINEMA_TRY(check_export(motion, options));
  const skeleton::Skeleton& s = motion.skeleton;
  const std::size_t n = s.joint_count();
  Document doc;
  // The Z-up wrapper: +Z → +Y is −90° about x.
  const bool z_up = options.up == GltfSourceUp::kZ;
  const math::RigidTransform wrap{
      z_up ? math::Quat(std::sqrt(0.5), -std::sqrt(0.5), 0, 0) : math::Quat::Identity(),
      math::Vec3::Zero()};
  const std::vector<double> rest = skeleton::rest_pose(s);
  std::vector<math::RigidTransform> local(n), world(n);
  skeleton::local_transforms(s, rest, local);
  skeleton::local_to_world(s, local, world);
  add_joint_nodes(doc, s, local);
  std::vector<int> top;  // nodes under the wrapper (or at the scene root)
  for (const JointId r : s.roots()) top.push_back(r.value());
  const std::vector<int> camera_nodes = add_camera_nodes(doc, options.cameras);
  top.insert(top.end(), camera_nodes.begin(), camera_nodes.end());
  std::vector<int> scene_roots;
  if (z_up) {
    tinygltf::Node node;
    node.name = "z_up_to_y_up";
    set_trs(node, wrap);
    node.children = top;
    scene_roots.push_back(doc.add_node(std::move(node)));
  } else {
    scene_roots = top;
  }
  if (options.figure && n > 0) {
    if (const auto figure = add_figure(doc, s, world, wrap)) scene_roots.push_back(*figure);
  }
  AnimationWriter animation(doc, options.interpolation);
  add_joint_animation(animation, motion);
  add_camera_animation(doc, animation, options.cameras, camera_nodes);
  animation.finish();
  tinygltf::Scene scene;
  scene.name = "kinema";
  scene.nodes = scene_roots;
  doc.model.scenes.push_back(scene);
  doc.model.defaultScene = 0;
  return serialise(doc.model, options.binary, bin_name);
}

core::Result<void> write_gltf(const std::filesystem::path& file, const skeleton::Motion& motion,
                              const GltfWriteOptions& options) {
  const std::filesystem::path bin = std::filesystem::path(file).replace_extension(".bin");
  auto bytes = format_gltf(motion, options, bin.filename().string());
  if (!bytes) return bytes.error();
  if (!options.binary && !bytes->bin.empty()) KINEMA_TRY(core::write_file_atomic(bin, bytes->bin));
  return core::write_file_atomic(file, bytes->main);
}

}  // namespace kinema::io
