// Inverse kinematics, kinema next to KDL (liborocos-kdl) in the same binary: 6-D targets on the
// UR5 and the Franka Panda (URDFs from ../shared/data/robots_urdf, the KDL chains built from the
// same skeletons), 1,000 seeded random in-limit poses, target = FK(q), solved from the mid-range
// seed; success = position error ≤ 1e-6 m and orientation error ≤ 1e-6 rad. Counters: success
// rate and the median time per solve. Also the analytic two-bone solve (both bend directions).
// Run: build/release/bench/bench_ik
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>

#include "kinema_test/paths.hpp"

#include "kinema/ik/solve.hpp"
#include "kinema/ik/two_bone.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/io/urdf.hpp"
#include "kinema/math/random_rotation.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/pose.hpp"

namespace {

using namespace kinema;
using skeleton::JointId;

KDL::Frame kdl_frame(const math::RigidTransform& t) {
  const auto& q = t.rotation;
  return KDL::Frame(KDL::Rotation::Quaternion(q.x(), q.y(), q.z(), q.w()),
                    KDL::Vector(t.translation.x(), t.translation.y(), t.translation.z()));
}

struct Robot {
  bool ok = false;
  skeleton::Skeleton skeleton;
  JointId root, effector;
  KDL::Chain chain;
  KDL::JntArray lower, upper, seed_kdl;
  std::vector<double> seed;                   // kinema pose
  std::vector<int> chain_positions;           // kinema q index of each KDL joint
  std::vector<int> dofs;                      // kinema DOF index of each KDL joint
  math::RigidTransform world_from_base;       // the chain's base frame (fixed: above the chain)
  std::vector<math::RigidTransform> targets;  // world_from_effector
};

// The chain from `base` (exclusive: its frame is the chain's base) down to `effector`, as a KDL
// chain: per joint a fixed segment with the offset, then one segment per DOF (URDF revolute
// joints; BVH channels, translations first as kinema reads them). Unlimited DOFs get ±2π for
// NR_JL and targets from ±π/2 (as tests/ik/solve_test.cpp samples the CMU limbs).
Robot build(skeleton::Skeleton skeleton_in, const char* base, const char* effector) {
  Robot r;
  r.skeleton = std::move(skeleton_in);
  const auto& s = r.skeleton;
  r.root = s.find(base);
  r.effector = s.find(effector);
  if (!r.root.valid() || !r.effector.valid()) return r;
  std::vector<JointId> path;
  for (JointId j = r.effector; j.valid() && j != r.root; j = s.parent(j)) path.push_back(j);
  std::reverse(path.begin(), path.end());
  r.seed = skeleton::rest_pose(s);
  std::vector<double> lo, hi, sample_lo, sample_hi;
  auto add = [&](JointId j, int dof_in_joint, const math::Vec3& axis, bool rotation) {
    const KDL::Vector a(axis.x(), axis.y(), axis.z());
    r.chain.addSegment(KDL::Segment(KDL::Joint(
        KDL::Vector::Zero(), a, rotation ? KDL::Joint::RotAxis : KDL::Joint::TransAxis)));
    const auto& l = s.dof_limits()[static_cast<std::size_t>(s.dof_begin(j) + dof_in_joint)];
    const bool limited = std::isfinite(l.lower) && std::isfinite(l.upper);
    lo.push_back(limited ? l.lower : -2 * math::kPi);
    hi.push_back(limited ? l.upper : 2 * math::kPi);
    sample_lo.push_back(limited ? l.lower : -0.5 * math::kPi);
    sample_hi.push_back(limited ? l.upper : 0.5 * math::kPi);
    r.chain_positions.push_back(s.position_begin(j) + dof_in_joint);
    r.dofs.push_back(s.dof_begin(j) + dof_in_joint);
    r.seed[static_cast<std::size_t>(r.chain_positions.back())] =
        limited ? 0.5 * (l.lower + l.upper) : 0.0;
  };
  for (const JointId j : path) {
    // kAfterOffset (URDF, BVH): the offset, then the joint.
    r.chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), kdl_frame(s.joint(j).offset)));
    if (const auto* rev = std::get_if<skeleton::RevoluteJoint>(&s.joint(j).articulation)) {
      add(j, 0, rev->axis, true);
    } else if (const auto* c = std::get_if<skeleton::ChannelJoint>(&s.joint(j).articulation)) {
      for (const bool rotations : {false, true}) {
        for (std::size_t i = 0; i < c->channels.size(); ++i) {
          const bool is_rotation = c->channels[i].kind == skeleton::ChannelKind::kRotation;
          if (is_rotation == rotations)
            add(j, static_cast<int>(i), c->channels[i].axis, is_rotation);
        }
      }
    }
  }
  const unsigned n = r.chain.getNrOfJoints();
  r.lower.resize(n);
  r.upper.resize(n);
  r.seed_kdl.resize(n);
  for (unsigned i = 0; i < n; ++i) {
    r.lower(i) = lo[i];
    r.upper(i) = hi[i];
    r.seed_kdl(i) = r.seed[static_cast<std::size_t>(r.chain_positions[i])];
  }
  math::SplitMix64 rng(2026);
  std::vector<math::RigidTransform> world(s.joint_count());
  skeleton::forward_kinematics(s, r.seed, world);
  r.world_from_base = world[r.root.index()];
  for (int k = 0; k < 1000; ++k) {
    std::vector<double> q = r.seed;
    for (unsigned i = 0; i < n; ++i) {
      q[static_cast<std::size_t>(r.chain_positions[i])] = rng.uniform(sample_lo[i], sample_hi[i]);
    }
    skeleton::forward_kinematics(s, q, world);
    // Relative to the chain's base (KDL's chain starts there).
    r.targets.push_back(world[r.root.index()].inverse() * world[r.effector.index()]);
  }
  r.ok = true;
  return r;
}

Robot load(const char* file, const char* root, const char* effector) {
  const auto dir =
      kinema::test::source_dir().parent_path() / "shared/data/robots_urdf/example-robot-data";
  auto robot = io::read_urdf(dir / file);
  if (!robot) return {};
  return build(std::move(robot->skeleton), root, effector);
}

const Robot& cmu_arm() {
  static const Robot r = [] {
    auto motion = io::read_bvh(kinema::test::source_dir() / "examples/motions/cmu_walk.bvh");
    if (!motion) return Robot{};
    return build(std::move(motion->skeleton), "LeftShoulder", "LeftHand");
  }();
  return r;
}

const Robot& panda() {
  static const Robot r = load("panda_description/urdf/panda.urdf", "panda_link0", "panda_hand_tcp");
  return r;
}
const Robot& ur5() {
  static const Robot r = load("ur_description/urdf/ur5_robot.urdf", "base_link", "tool0");
  return r;
}

// Per-solve timing: mean from the benchmark, median and success as counters.
void report(benchmark::State& state, std::vector<double>& times, int success, int solves) {
  if (times.empty()) return;
  std::nth_element(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(times.size() / 2),
                   times.end());
  state.counters["median_us"] = times[times.size() / 2] * 1e6;
  state.counters["success_pct"] = 100.0 * success / std::max(solves, 1);
}

bool close_enough(const math::RigidTransform& a, const math::RigidTransform& b) {
  return (a.translation - b.translation).norm() <= 1e-6 &&
         a.rotation.angularDistance(b.rotation) <= 1e-6;
}

void BM_Kinema_Lm(benchmark::State& state, const Robot& (*robot)()) {
  const Robot& r = robot();
  if (!r.ok) {
    state.SkipWithError("../shared/data/robots_urdf is absent");
    return;
  }
  const auto& s = r.skeleton;
  ik::IkScratch scratch = ik::make_ik_scratch(s);
  std::vector<double> q(r.seed.size());
  std::vector<math::RigidTransform> world(s.joint_count());
  std::vector<double> times;
  int success = 0;
  int solves = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    const math::RigidTransform t = r.world_from_base * r.targets[k++ % r.targets.size()];
    std::copy(r.seed.begin(), r.seed.end(), q.begin());
    const ik::IkTarget goal{
        .effector = r.effector, .position = t.translation, .orientation = t.rotation};
    const auto start = std::chrono::steady_clock::now();
    // The same DOFs as the KDL chain.
    const ik::IkResult result =
        ik::solve_ik(s, std::span(&goal, 1), q, {.active_dofs = r.dofs}, scratch);
    times.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    benchmark::DoNotOptimize(result);
    skeleton::forward_kinematics(s, q, world);
    success += close_enough(world[r.effector.index()], t) ? 1 : 0;
    ++solves;
  }
  report(state, times, success, solves);
}

// KDL: NR_JL (Newton–Raphson with joint limits over the pinv velocity solver) and LMA.
void BM_Kdl(benchmark::State& state, const Robot& (*robot)(), bool lma) {
  const Robot& r = robot();
  if (!r.ok) {
    state.SkipWithError("../shared/data/robots_urdf is absent");
    return;
  }
  KDL::ChainFkSolverPos_recursive fk(r.chain);
  KDL::ChainIkSolverVel_pinv velocity(r.chain);
  KDL::ChainIkSolverPos_NR_JL nr(r.chain, r.lower, r.upper, fk, velocity, 100, 1e-6);
  // Unit weights on all six error rows (KDL's default weighs orientation by 0.01, which stops it
  // at orientation errors ~100× the 1e-6 rad criterion here).
  const Eigen::Matrix<double, 6, 1> weights = Eigen::Matrix<double, 6, 1>::Ones();
  KDL::ChainIkSolverPos_LMA lm(r.chain, weights, 1e-6, 500, 1e-15);
  const unsigned n = r.chain.getNrOfJoints();
  KDL::JntArray out(n);
  std::vector<double> times;
  int success = 0;
  int solves = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    const math::RigidTransform& t = r.targets[k++ % r.targets.size()];
    const KDL::Frame goal = kdl_frame(t);
    const auto start = std::chrono::steady_clock::now();
    const int rc = lma ? lm.CartToJnt(r.seed_kdl, goal, out) : nr.CartToJnt(r.seed_kdl, goal, out);
    times.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    benchmark::DoNotOptimize(rc);
    KDL::Frame reached;
    fk.JntToCart(out, reached);
    bool in_limits = true;
    for (unsigned i = 0; i < n; ++i)
      in_limits = in_limits && out(i) >= r.lower(i) - 1e-12 && out(i) <= r.upper(i) + 1e-12;
    double x, y, z, w;
    reached.M.GetQuaternion(x, y, z, w);
    const math::RigidTransform got{math::Quat(w, x, y, z),
                                   math::Vec3(reached.p.x(), reached.p.y(), reached.p.z())};
    success += in_limits && close_enough(got, t) ? 1 : 0;
    ++solves;
  }
  report(state, times, success, solves);
}

BENCHMARK_CAPTURE(BM_Kinema_Lm, panda, panda)->Iterations(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Kdl, panda_nr_jl, panda, false)
    ->Iterations(1000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Kdl, panda_lma, panda, true)->Iterations(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Kinema_Lm, ur5, ur5)->Iterations(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Kinema_Lm, cmu_left_arm, cmu_arm)
    ->Iterations(1000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Kdl, cmu_left_arm_nr_jl, cmu_arm, false)
    ->Iterations(1000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Kdl, cmu_left_arm_lma, cmu_arm, true)
    ->Iterations(1000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Kdl, ur5_nr_jl, ur5, false)->Iterations(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Kdl, ur5_lma, ur5, true)->Iterations(1000)->Unit(benchmark::kMicrosecond);

// The analytic two-bone limb solve, both bend directions per call (ozz-animation's IKTwoBoneJob
// returns one: 165 ns on this machine class).
void BM_TwoBone(benchmark::State& state) {
  math::SplitMix64 rng(3);
  std::vector<std::array<math::Vec3, 4>> cases;
  for (int k = 0; k < 256; ++k) {
    const math::Vec3 a(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const math::Vec3 b = a + math::random_rotation(rng) * math::Vec3(0.3, 0, 0);
    const math::Vec3 c = b + math::random_rotation(rng) * math::Vec3(0.25, 0, 0);
    const math::Vec3 t = a + math::random_rotation(rng) * math::Vec3(rng.uniform(0.1, 0.6), 0, 0);
    cases.push_back({a, b, c, t});
  }
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& e = cases[k++ & 255];
    benchmark::DoNotOptimize(
        ik::solve_two_bone(e[0], e[1], e[2], e[3], {.pole = math::Vec3::UnitZ()}));
  }
}
BENCHMARK(BM_TwoBone);

}  // namespace

BENCHMARK_MAIN();
