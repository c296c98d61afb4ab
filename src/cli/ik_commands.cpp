// `kinema ik two-link`, `kinema ik solve` and `kinema ik workspace`.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "rot_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/core/file.hpp"
#include "kinema/ik/solve.hpp"
#include "kinema/ik/two_link.hpp"
#include "kinema/ik/workspace.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/io/urdf.hpp"
#include "kinema/skeleton/motion.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::cli::detail {
namespace {

using skeleton::JointId;

const char* class_name(ik::TwoLinkClass c) {
  switch (c) {
    case ik::TwoLinkClass::kReachable:
      return "reachable";
    case ik::TwoLinkClass::kBoundary:
      return "boundary";
    case ik::TwoLinkClass::kUnreachable:
      return "unreachable";
  }
  return "unknown";
}

struct TwoLinkOptions {
  double l1 = 0.0;
  double l2 = 0.0;
  std::string target;
};

int run_two_link(const TwoLinkOptions& o, const CommandContext& context) {
  const char* who = "kinema ik two-link: ";
  if (!std::isfinite(o.l1) || !std::isfinite(o.l2) || o.l1 <= 0.0 || o.l2 <= 0.0) {
    return fail(context, who, "--l1 and --l2 must be finite and positive");
  }
  const auto target = parse_numbers(o.target, 2, "--target must be X,Y (two finite numbers)");
  if (!target) return fail(context, who, target.error());
  const ik::TwoLinkResult r =
      ik::solve_two_link(o.l1, o.l2, math::Vec2((*target)[0], (*target)[1]));
  nlohmann::ordered_json doc;
  doc["class"] = class_name(r.classification);
  doc["solutions"] = nlohmann::json::array();
  for (std::size_t k = 0; k < r.count; ++k) {
    doc["solutions"].push_back(
        {{"theta1", r.solutions[k].theta1}, {"theta2", r.solutions[k].theta2}});
  }
  doc["closest"] = {{"theta1", r.closest.theta1},
                    {"theta2", r.closest.theta2},
                    {"x", r.closest_point.x()},
                    {"y", r.closest_point.y()},
                    {"distance", r.closest_distance}};
  context.out << doc.dump() << '\n';
  return kExitOk;
}

// A skeleton and a starting pose from a BVH (its frame) or URDF (limits' mid-range) file.
struct Loaded {
  skeleton::Motion motion;  // for BVH: the file; for URDF: one frame
  bool bvh = false;
};

std::optional<Loaded> load(const std::string& file, int frame, const char* who,
                           const CommandContext& context) {
  const std::string ext = std::filesystem::path(file).extension().string();
  Loaded loaded;
  if (ext == ".bvh") {
    auto motion = io::read_bvh(file);
    if (!motion) {
      fail(context, who, motion.error().to_string());
      return std::nullopt;
    }
    if (motion->frame_count == 0) motion->positions = skeleton::rest_pose(motion->skeleton);
    const std::size_t frames = std::max<std::size_t>(motion->frame_count, 1);
    if (frame < 0 || static_cast<std::size_t>(frame) >= frames) {
      fail(context, who, fmt::format("--frame {} is outside the file's {} frames", frame, frames));
      return std::nullopt;
    }
    const auto n = motion->skeleton.position_count();
    std::vector<double> pose(
        motion->positions.begin() +
            static_cast<std::ptrdiff_t>(n * static_cast<std::size_t>(frame)),
        motion->positions.begin() +
            static_cast<std::ptrdiff_t>(n * (static_cast<std::size_t>(frame) + 1)));
    loaded.motion = std::move(*motion);
    loaded.motion.positions = std::move(pose);
    loaded.motion.frame_count = 1;
    loaded.bvh = true;
    return loaded;
  }
  if (ext == ".urdf") {
    auto robot = io::read_urdf(file);
    if (!robot) {
      fail(context, who, robot.error().to_string());
      return std::nullopt;
    }
    if (frame != 0) {
      fail(context, who, "--frame applies to BVH files only");
      return std::nullopt;
    }
    std::vector<double> pose = skeleton::rest_pose(robot->skeleton);
    // The mid-range of each limited DOF: the seed a robot solver starts from.
    const auto limits = robot->skeleton.dof_limits();
    for (std::size_t k = 0; k < robot->skeleton.joint_count(); ++k) {
      const JointId j{static_cast<std::int32_t>(k)};
      if (robot->skeleton.dof_count(j) != 1 || robot->skeleton.position_count(j) != 1) continue;
      const auto& l = limits[static_cast<std::size_t>(robot->skeleton.dof_begin(j))];
      if (std::isfinite(l.lower) && std::isfinite(l.upper)) {
        pose[static_cast<std::size_t>(robot->skeleton.position_begin(j))] =
            0.5 * (l.lower + l.upper);
      }
    }
    loaded.motion = skeleton::Motion{
        .skeleton = std::move(robot->skeleton), .frame_count = 1, .positions = std::move(pose)};
    return loaded;
  }
  fail(context, who, fmt::format("--skeleton must be a .bvh or .urdf file, got '{}'", file));
  return std::nullopt;
}

std::optional<JointId> joint_named(const skeleton::Skeleton& s, const std::string& name,
                                   const char* option, const char* who,
                                   const CommandContext& context) {
  const JointId j = s.find(name);
  if (!j.valid()) {
    fail(context, who, fmt::format("{} '{}' is not a joint of the skeleton", option, name));
    return std::nullopt;
  }
  return j;
}

struct SolveOptions {
  std::string skeleton;
  int frame = 0;
  std::string effector;
  std::string target;
  std::string orientation;
  std::string root;
  std::string method = "lm";
  std::uint64_t seed = 1;
  std::string output;
};

int run_solve(const SolveOptions& o, const CommandContext& context) {
  const char* who = "kinema ik solve: ";
  const auto method = ik::parse_ik_method(o.method);
  if (!method)
    return fail(
        context, who,
        fmt::format("--method must be dls, sdls, lm, ccd, fabrik, pinv or transpose, got '{}'",
                    o.method));
  const auto target = parse_point(o.target, "--target must be X,Y,Z (three finite numbers)");
  if (!target) return fail(context, who, target.error());
  std::optional<math::Quat> orientation;
  if (!o.orientation.empty()) {
    const auto wxyz =
        parse_numbers(o.orientation, 4, "--orientation must be W,X,Y,Z (four finite numbers)");
    if (!wxyz) return fail(context, who, wxyz.error());
    const math::Quat quat((*wxyz)[0], (*wxyz)[1], (*wxyz)[2], (*wxyz)[3]);
    if (quat.norm() < 1e-9)
      return fail(context, who, "--orientation must not be the zero quaternion");
    orientation = quat.normalized();
  }
  if (!o.output.empty() && std::filesystem::path(o.output).extension() != ".bvh" &&
      std::filesystem::path(o.output).extension() != ".json") {
    return fail(context, who,
                fmt::format("-o must name a .bvh (BVH input) or .json file, got '{}'", o.output));
  }
  auto loaded = load(o.skeleton, o.frame, who, context);
  if (!loaded) return kExitUsage;
  if (!o.output.empty() && std::filesystem::path(o.output).extension() == ".bvh" && !loaded->bvh) {
    return fail(context, who,
                "-o .bvh needs a BVH skeleton; write the pose of a URDF robot as .json");
  }
  const skeleton::Skeleton& s = loaded->motion.skeleton;
  const auto effector = joint_named(s, o.effector, "--effector", who, context);
  if (!effector) return kExitUsage;
  JointId root{};
  if (!o.root.empty()) {
    const auto r = joint_named(s, o.root, "--root", who, context);
    if (!r) return kExitUsage;
    if (!s.is_ancestor(*r, *effector)) {
      return fail(
          context, who,
          fmt::format("--root '{}' is not an ancestor of --effector '{}'", o.root, o.effector));
    }
    root = *r;
  }
  const ik::IkTarget goal{.effector = *effector, .position = *target, .orientation = orientation};
  std::vector<double>& q = loaded->motion.positions;
  const ik::IkResult result =
      ik::solve_ik(s, std::span(&goal, 1), q, {.method = *method, .root = root, .seed = o.seed});
  nlohmann::ordered_json doc;
  doc["status"] = std::string(ik::to_string(result.status));
  doc["iterations"] = result.iterations;
  doc["position_error"] = result.position_error_m;
  doc["orientation_error"] = result.orientation_error_rad;
  doc["q"] = q;
  if (!o.output.empty()) {
    core::Result<void> written = core::ok();
    if (std::filesystem::path(o.output).extension() == ".bvh") {
      written = io::write_bvh(o.output, loaded->motion, {.lossless = true});
    } else {
      nlohmann::ordered_json pose;
      pose["skeleton"] = o.skeleton;
      pose["dofs"] = nlohmann::json::array();
      for (std::size_t d = 0; d < s.dof_count(); ++d)
        pose["dofs"].push_back(s.dof_name(static_cast<int>(d)));
      pose["q"] = q;
      written = core::write_file_atomic(o.output, pose.dump(2) + "\n");
    }
    if (!written) return fail(context, who, written.error().to_string());
  }
  context.out << doc.dump() << '\n';
  return kExitOk;
}

struct WorkspaceCommandOptions {
  std::string skeleton;
  std::string root;
  std::string effector;
  int samples = 20000;
  std::uint64_t seed = 1;
  std::string output;
  bool no_dextrous = false;
};

// An ASCII PLY point cloud: reachable samples grey, dextrous voxel centres red.
std::string point_cloud_ply(const ik::Workspace& w) {
  std::string out = fmt::format(
      "ply\nformat ascii 1.0\ncomment kinema ik workspace: grey = reachable samples, red = "
      "dextrous voxel centres\n"
      "element vertex {}\nproperty double x\nproperty double y\nproperty double z\nproperty uchar "
      "red\n"
      "property uchar green\nproperty uchar blue\nend_header\n",
      w.samples.size() + w.dextrous_voxels.size());
  for (const auto& p : w.samples) out += fmt::format("{} {} {} 160 160 160\n", p.x(), p.y(), p.z());
  for (const auto& p : w.dextrous_voxels)
    out += fmt::format("{} {} {} 220 40 40\n", p.x(), p.y(), p.z());
  return out;
}

int run_workspace(const WorkspaceCommandOptions& o, const CommandContext& context) {
  const char* who = "kinema ik workspace: ";
  if (o.samples < 1 || o.samples > 10'000'000)
    return fail(context, who, "--samples must be in [1, 10000000]");
  if (!o.output.empty() && std::filesystem::path(o.output).extension() != ".ply") {
    return fail(context, who, fmt::format("-o must name a .ply file, got '{}'", o.output));
  }
  auto loaded = load(o.skeleton, 0, who, context);
  if (!loaded) return kExitUsage;
  const skeleton::Skeleton& s = loaded->motion.skeleton;
  const auto root = joint_named(s, o.root, "--root", who, context);
  if (!root) return kExitUsage;
  const auto effector = joint_named(s, o.effector, "--effector", who, context);
  if (!effector) return kExitUsage;
  if (!s.is_ancestor(*root, *effector)) {
    return fail(
        context, who,
        fmt::format("--root '{}' is not an ancestor of --effector '{}'", o.root, o.effector));
  }
  const ik::Workspace w =
      ik::sample_workspace(s, loaded->motion.positions, *root, *effector, math::Vec3::Zero(),
                           {.samples = o.samples, .seed = o.seed, .dextrous = !o.no_dextrous});
  if (!o.output.empty()) {
    if (auto written = core::write_file_atomic(o.output, point_cloud_ply(w)); !written) {
      return fail(context, who, written.error().to_string());
    }
  }
  nlohmann::ordered_json doc;
  doc["samples"] = w.samples.size();
  doc["voxel_size"] = w.voxel_size;
  doc["reachable_voxels"] = w.reachable_voxels.size();
  doc["reachable_volume"] = w.reachable_volume;
  doc["dextrous_orientations"] = w.orientations;
  doc["dextrous_voxels"] = w.dextrous_voxels.size();
  doc["dextrous_volume"] = w.dextrous_volume;
  doc["bounds"] = {{"min", {w.lower.x(), w.lower.y(), w.lower.z()}},
                   {"max", {w.upper.x(), w.upper.y(), w.upper.z()}}};
  doc["max_reach"] = w.max_reach;
  context.out << doc.dump() << '\n';
  return kExitOk;
}

}  // namespace

void add_ik_commands(CLI::App& app, const CommandContext& context, std::function<int()>& action) {
  CLI::App* group = app.add_subcommand(
      "ik", "Inverse kinematics: analytic two-link, iterative solves, workspaces (docs/ik.md)");
  group->require_subcommand(1);

  auto two = std::make_shared<TwoLinkOptions>();
  CLI::App* t = group->add_subcommand(
      "two-link",
      "Planar two-link arm: classify the target (reachable: two solutions, boundary: one, "
      "unreachable: none) and print "
      "{\"class\", \"solutions\": [{\"theta1\", \"theta2\"}, ...], \"closest\": {theta1, theta2, "
      "x, y, distance}} "
      "(radians; theta1 from +x, theta2 relative to link 1; the first solution has theta2 > 0).");
  t->add_option("--l1", two->l1, "Length of link 1")->required();
  t->add_option("--l2", two->l2, "Length of link 2")->required();
  t->add_option("--target", two->target, "Target X,Y (same unit as the lengths)")->required();
  t->callback(
      [two, context, &action] { action = [two, context] { return run_two_link(*two, context); }; });

  auto solve = std::make_shared<SolveOptions>();
  CLI::App* s = group->add_subcommand("solve",
                                      "Solve a skeleton (.bvh from --frame, or .urdf from the "
                                      "middle of its limits) for an effector target and print "
                                      "{\"status\", \"iterations\", \"position_error\", "
                                      "\"orientation_error\", \"q\"}. Lengths in the file's units "
                                      "(URDF: metres), rotations in radians.");
  s->add_option("--skeleton", solve->skeleton, "Skeleton file: .bvh or .urdf")->required();
  s->add_option("--frame", solve->frame, "BVH frame giving the start pose")->default_val(0);
  s->add_option("--effector", solve->effector, "Joint (or site, e.g. LeftHand_End, tool0) to move")
      ->required();
  s->add_option("--target", solve->target, "World position X,Y,Z of the effector")->required();
  s->add_option("--orientation", solve->orientation,
                "World orientation W,X,Y,Z of the effector (optional)");
  s->add_option("--root", solve->root,
                "First joint of the chain that may move (default: from the skeleton's root)");
  s->add_option("--method", solve->method, "dls, sdls, lm, ccd, fabrik, pinv or transpose")
      ->default_val("lm");
  s->add_option("--seed", solve->seed, "Seed of the random restarts")->default_val(1);
  s->add_option("-o,--output", solve->output,
                "Write the solved pose: .bvh (BVH input, one frame) or .json (q with DOF names)");
  s->callback([solve, context, &action] {
    action = [solve, context] { return run_solve(*solve, context); };
  });

  auto ws = std::make_shared<WorkspaceCommandOptions>();
  CLI::App* w = group->add_subcommand("workspace",
                                      "Sample the reachable and dextrous workspace of the chain "
                                      "from --root to --effector and print a JSON summary "
                                      "(voxel size, volumes in the file's units cubed, bounds, max "
                                      "reach); -o writes a PLY point cloud.");
  w->add_option("--skeleton", ws->skeleton, "Skeleton file: .bvh or .urdf")->required();
  w->add_option("--root", ws->root, "First joint of the chain")->required();
  w->add_option("--effector", ws->effector, "Last joint (or site) of the chain")->required();
  w->add_option("--samples", ws->samples, "Random poses")->default_val(20000);
  w->add_option("--seed", ws->seed, "Random seed")->default_val(1);
  w->add_flag("--no-dextrous", ws->no_dextrous,
              "Skip the dextrous workspace (six IK solves per reachable voxel)");
  w->add_option("-o,--output", ws->output,
                "PLY point cloud: reachable samples grey, dextrous voxels red");
  w->callback(
      [ws, context, &action] { action = [ws, context] { return run_workspace(*ws, context); }; });
}

}  // namespace kinema::cli::detail
