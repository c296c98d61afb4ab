// Forward kinematics and Jacobians, kinema next to KDL (liborocos-kdl) in the same binary, on the
// bundled 31-joint CMU skeleton (examples/motions/cmu_walk.bvh) and a 7-DOF revolute arm; and BVH
// parsing throughput. Run: build/release/bench/bench_skeleton
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl/treefksolverpos_recursive.hpp>

#include "kinema_test/paths.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/math/random_rotation.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/jacobian.hpp"
#include "kinema/skeleton/pose.hpp"

namespace {

using namespace kinema;

const skeleton::Motion& cmu() {
  static const skeleton::Motion motion = [] {
    auto m = io::read_bvh(kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh");
    if (!m) std::abort();
    return std::move(*m);
  }();
  return motion;
}

KDL::Frame kdl_frame(const math::RigidTransform& t) {
  const auto& q = t.rotation;
  return KDL::Frame(KDL::Rotation::Quaternion(q.x(), q.y(), q.z(), q.w()),
                    KDL::Vector(t.translation.x(), t.translation.y(), t.translation.z()));
}

// The same skeleton as a KDL tree: per joint a fixed segment carrying the offset, then one
// segment per channel (KDL joints have one DOF). Returns the tree and, per kinema joint, the name
// of its last KDL segment; q_map[i] = kinema q index of KDL joint i.
struct KdlTree {
  KDL::Tree tree{"world"};
  std::vector<std::string> tip;
  std::vector<int> q_map;
};

KdlTree kdl_tree(const skeleton::Skeleton& s) {
  KdlTree out;
  for (std::size_t k = 0; k < s.joint_count(); ++k) {
    const skeleton::JointId j{static_cast<int>(k)};
    const std::string parent = s.parent(j).valid() ? out.tip[s.parent(j).index()] : "world";
    std::string last = s.name(j) + "/offset";
    out.tree.addSegment(
        KDL::Segment(last, KDL::Joint(KDL::Joint::None), kdl_frame(s.joint(j).offset)), parent);
    if (const auto* c = std::get_if<skeleton::ChannelJoint>(&s.joint(j).articulation)) {
      // Translations first, then rotations in order (kinema's BVH semantics).
      std::vector<int> order;
      for (int i = 0; i < static_cast<int>(c->channels.size()); ++i) {
        if (c->channels[static_cast<std::size_t>(i)].kind == skeleton::ChannelKind::kTranslation)
          order.push_back(i);
      }
      for (int i = 0; i < static_cast<int>(c->channels.size()); ++i) {
        if (c->channels[static_cast<std::size_t>(i)].kind == skeleton::ChannelKind::kRotation)
          order.push_back(i);
      }
      for (const int i : order) {
        const auto& ch = c->channels[static_cast<std::size_t>(i)];
        const KDL::Vector axis(ch.axis.x(), ch.axis.y(), ch.axis.z());
        const auto type = ch.kind == skeleton::ChannelKind::kRotation ? KDL::Joint::RotAxis
                                                                      : KDL::Joint::TransAxis;
        const std::string name = s.name(j) + "/" + std::to_string(i);
        out.tree.addSegment(KDL::Segment(name, KDL::Joint(name, KDL::Vector::Zero(), axis, type)),
                            last);
        out.q_map.push_back(s.position_begin(j) + i);
        last = name;
      }
    }
    out.tip.push_back(last);
  }
  return out;
}

void BM_Fk31_Kinema_LocalToWorld(benchmark::State& state) {
  const auto& m = cmu();
  std::vector<math::RigidTransform> local(m.skeleton.joint_count()), world(local.size());
  skeleton::local_transforms(m.skeleton, m.frame(100), local);
  for (auto _ : state) {
    skeleton::local_to_world(m.skeleton, local, world);
    benchmark::DoNotOptimize(world.data());
    benchmark::ClobberMemory();
  }
  state.counters["joints"] = static_cast<double>(world.size());
}
BENCHMARK(BM_Fk31_Kinema_LocalToWorld);

// The 31 joints alone (the End Sites removed), the skeleton ozz-animation's figure is for.
void BM_Fk31_Kinema_LocalToWorld_NoSites(benchmark::State& state) {
  const auto& m = cmu();
  skeleton::SkeletonDesc desc;
  for (const auto& j : m.skeleton.description().joints) {
    if (!j.is_site) desc.joints.push_back(j);
  }
  const auto s = skeleton::Skeleton::build(desc);
  if (!s) std::abort();
  std::vector<math::RigidTransform> local(s->joint_count()), world(local.size());
  skeleton::local_transforms(*s, m.frame(100), local);
  for (auto _ : state) {
    skeleton::local_to_world(*s, local, world);
    benchmark::DoNotOptimize(world.data());
    benchmark::ClobberMemory();
  }
  state.counters["joints"] = static_cast<double>(world.size());
}
BENCHMARK(BM_Fk31_Kinema_LocalToWorld_NoSites);

void BM_Fk31_Kinema_FromPose(benchmark::State& state) {
  const auto& m = cmu();
  std::vector<math::RigidTransform> world(m.skeleton.joint_count());
  const auto q = m.frame(100);
  for (auto _ : state) {
    skeleton::forward_kinematics(m.skeleton, q, world);
    benchmark::DoNotOptimize(world.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Fk31_Kinema_FromPose);

void BM_Fk31_Kinema_MatrixStack(benchmark::State& state) {
  const auto& m = cmu();
  std::vector<math::Mat4> world(m.skeleton.joint_count());
  const auto q = m.frame(100);
  for (auto _ : state) {
    skeleton::forward_kinematics_stack(m.skeleton, q, world);
    benchmark::DoNotOptimize(world.data());
  }
}
BENCHMARK(BM_Fk31_Kinema_MatrixStack);

void BM_Fk31_Kdl_TreeAllSegments(benchmark::State& state) {
  const auto& m = cmu();
  const KdlTree t = kdl_tree(m.skeleton);
  KDL::TreeFkSolverPos_recursive solver(t.tree);
  KDL::JntArray q(t.tree.getNrOfJoints());
  // KDL numbers tree joints in its own (map) order: fill each by the segment's q_nr.
  const auto& segments = t.tree.getSegments();
  std::size_t n = 0;
  for (const auto& [name, element] : segments) {
    const auto& seg = GetTreeElementSegment(element);
    if (seg.getJoint().getType() == KDL::Joint::None) continue;
    const auto slash = name.rfind('/');
    const auto joint = m.skeleton.find(name.substr(0, slash));
    const int channel = std::stoi(name.substr(slash + 1));
    q(GetTreeElementQNr(element)) =
        m.frame(100)[static_cast<std::size_t>(m.skeleton.position_begin(joint) + channel)];
    ++n;
  }
  if (n != m.skeleton.position_count()) std::abort();
  std::vector<KDL::Frame> out(t.tip.size());
  for (auto _ : state) {
    for (std::size_t k = 0; k < t.tip.size(); ++k) solver.JntToCart(q, out[k], t.tip[k]);
    benchmark::DoNotOptimize(out.data());
  }
  // Same answer as kinema (checked once, outside the timing).
  std::vector<math::RigidTransform> world(m.skeleton.joint_count());
  skeleton::forward_kinematics(m.skeleton, m.frame(100), world);
  double worst = 0;
  for (std::size_t k = 0; k < world.size(); ++k) {
    worst = std::max(
        worst,
        (math::Vec3(out[k].p.x(), out[k].p.y(), out[k].p.z()) - world[k].translation).norm());
  }
  state.counters["max_position_difference"] = worst;
}
BENCHMARK(BM_Fk31_Kdl_TreeAllSegments);

// A 7-DOF revolute arm with alternating ±90° link twists (the shape of a Panda or an iiwa).
skeleton::Skeleton arm7() {
  skeleton::SkeletonDesc d;
  d.joints.push_back({.name = "base"});
  const double lengths[] = {0.333, 0.0, 0.316, 0.0825, 0.384, 0.0, 0.088, 0.107};
  for (int i = 0; i < 7; ++i) {
    skeleton::JointDesc j;
    j.name = std::string("link").append(std::to_string(i + 1));
    j.parent = i == 0 ? std::string("base") : std::string("link").append(std::to_string(i));
    j.offset.translation = math::Vec3(i % 3 == 2 ? 0.0825 : 0.0, i % 2 == 0 ? -lengths[i] : 0.0,
                                      i % 2 == 1 ? lengths[i] : 0.0);
    j.offset.rotation =
        Eigen::AngleAxisd(i % 2 == 0 ? -math::kHalfPi : math::kHalfPi, math::Vec3::UnitX()) *
        math::Quat::Identity();
    j.articulation = skeleton::RevoluteJoint{math::Vec3::UnitZ()};
    d.joints.push_back(j);
  }
  skeleton::JointDesc tool{.name = "tool", .parent = "link7", .is_site = true};
  tool.offset.translation = math::Vec3(0, 0, 0.107);
  d.joints.push_back(tool);
  auto s = skeleton::Skeleton::build(d);
  if (!s) std::abort();
  return *s;
}

KDL::Chain kdl_chain(const skeleton::Skeleton& s) {
  KDL::Chain chain;
  for (std::size_t k = 0; k < s.joint_count(); ++k) {
    const skeleton::JointId j{static_cast<int>(k)};
    const bool revolute = std::holds_alternative<skeleton::RevoluteJoint>(s.joint(j).articulation);
    // The offset of joint k, then its rotation; KDL puts a segment's joint before its tip frame,
    // so each revolute joint becomes a fixed offset segment and a rotating one.
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), kdl_frame(s.joint(j).offset)));
    if (revolute) {
      const auto& a = std::get<skeleton::RevoluteJoint>(s.joint(j).articulation).axis;
      chain.addSegment(KDL::Segment(
          KDL::Joint(KDL::Vector::Zero(), KDL::Vector(a.x(), a.y(), a.z()), KDL::Joint::RotAxis)));
    }
  }
  return chain;
}

std::vector<double> arm_pose() {
  math::SplitMix64 rng(7);
  std::vector<double> q(7);
  for (auto& x : q) x = rng.uniform(-1.5, 1.5);
  return q;
}

void BM_Jacobian7_Kinema(benchmark::State& state) {
  const skeleton::Skeleton s = arm7();
  const auto q = arm_pose();
  std::vector<math::RigidTransform> world(s.joint_count());
  skeleton::Jacobian J(6, 7);
  const skeleton::JointId tool = s.find("tool");
  for (auto _ : state) {
    skeleton::forward_kinematics(s, q, world);
    skeleton::jacobian(s, q, world, tool, math::Vec3::Zero(), J);
    benchmark::DoNotOptimize(J.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Jacobian7_Kinema);

void BM_Jacobian7_Kdl(benchmark::State& state) {
  const skeleton::Skeleton s = arm7();
  const KDL::Chain chain = kdl_chain(s);
  KDL::ChainJntToJacSolver solver(chain);
  const auto qv = arm_pose();
  KDL::JntArray q(7);
  for (unsigned i = 0; i < 7; ++i) q(i) = qv[i];
  KDL::Jacobian J(7);
  for (auto _ : state) {
    solver.JntToJac(q, J);
    benchmark::DoNotOptimize(J.data.data());
    benchmark::ClobberMemory();
  }
  // Same Jacobian (KDL: [v; ω] of the tip, reference point at the tip, base frame).
  std::vector<math::RigidTransform> world(s.joint_count());
  skeleton::Jacobian ours(6, 7);
  skeleton::forward_kinematics(s, qv, world);
  skeleton::jacobian(s, qv, world, s.find("tool"), math::Vec3::Zero(), ours);
  state.counters["max_difference"] = (ours - J.data).cwiseAbs().maxCoeff();
}
BENCHMARK(BM_Jacobian7_Kdl);

void BM_Fk7_Kinema(benchmark::State& state) {
  const skeleton::Skeleton s = arm7();
  const auto q = arm_pose();
  std::vector<math::RigidTransform> world(s.joint_count());
  for (auto _ : state) {
    skeleton::forward_kinematics(s, q, world);
    benchmark::DoNotOptimize(world.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Fk7_Kinema);

void BM_Fk7_Kdl(benchmark::State& state) {
  const KDL::Chain chain = kdl_chain(arm7());
  KDL::ChainFkSolverPos_recursive solver(chain);
  const auto qv = arm_pose();
  KDL::JntArray q(7);
  for (unsigned i = 0; i < 7; ++i) q(i) = qv[i];
  KDL::Frame tip;
  for (auto _ : state) {
    solver.JntToCart(q, tip);
    benchmark::DoNotOptimize(tip.p.data);
  }
}
BENCHMARK(BM_Fk7_Kdl);

// BVH: the bundled file's motion section repeated to about 8 MB.
void BM_BvhParse(benchmark::State& state) {
  auto text =
      core::read_file(kinema::test::source_dir().string() + "/examples/motions/cmu_walk.bvh");
  if (!text) std::abort();
  const std::size_t motion_at = text->find("Frame Time:");
  const std::size_t data_at = text->find('\n', motion_at) + 1;
  const std::string header = text->substr(0, text->find("Frames:"));
  const std::string frames = text->substr(data_at);
  const std::size_t lines =
      static_cast<std::size_t>(std::count(frames.begin(), frames.end(), '\n'));
  std::string big = header;
  std::size_t repeat = 8'000'000 / frames.size() + 1;
  big.append("Frames: ")
      .append(std::to_string(lines * repeat))
      .append("\r\nFrame Time: .0083333\r\n");
  for (std::size_t i = 0; i < repeat; ++i) big += frames;
  for (auto _ : state) {
    auto m = io::parse_bvh(big);
    if (!m) std::abort();
    benchmark::DoNotOptimize(m->positions.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(big.size() - header.size()));
}
BENCHMARK(BM_BvhParse)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
