#include "kinema/fit/skeleton_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string_view>
#include <utility>
#include <variant>

#include <Eigen/Cholesky>

#include "kinema/fit/marker_data.hpp"
#include "kinema/ik/solve.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/jacobian.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::fit {
namespace {

using skeleton::JointId;
using skeleton::Skeleton;

JointId joint_id(std::size_t i) { return JointId{static_cast<std::int32_t>(i)}; }

// One matched marker: its placed marker and its trajectory column.
struct Matched {
  std::size_t placed = 0;
  std::size_t column = 0;
};

// The skeleton with joint j's rest offset translation scaled by scales[j].
core::Result<Skeleton> scaled(const Skeleton& base, std::span<const double> scales) {
  skeleton::SkeletonDesc desc = base.description();
  for (std::size_t j = 0; j < desc.joints.size(); ++j)
    desc.joints[j].offset.translation *= scales[j];
  return Skeleton::build(desc);
}

}  // namespace

core::Result<void> SkeletonCalibrationOptions::validate() const {
  const auto bad = [](const char* field, const char* rule) {
    return core::invalid_argument(
        fmt::format("SkeletonCalibrationOptions::{} must be {}", field, rule));
  };
  if (max_frames < 1) return bad("max_frames", "at least 1");
  if (iterations < 1) return bad("iterations", "at least 1");
  if (ik_iterations < 1) return bad("ik_iterations", "at least 1");
  if (!(marker_noise_m > 0.0) || !std::isfinite(marker_noise_m)) {
    return bad("marker_noise_m", "positive and finite");
  }
  if (!(bone_scale_sd > 0.0) || !std::isfinite(bone_scale_sd)) {
    return bad("bone_scale_sd", "positive and finite");
  }
  if (!(marker_offset_sd_m >= 0.0) || !std::isfinite(marker_offset_sd_m)) {
    return bad("marker_offset_sd_m", "zero or positive and finite");
  }
  if (!(pose_prior_sd_rad >= 0.0) || !std::isfinite(pose_prior_sd_rad)) {
    return bad("pose_prior_sd_rad", "zero (off) or positive and finite");
  }
  if (min_markers < 3) return bad("min_markers", "at least 3");
  return {};
}

std::vector<std::string> pelvis_internal_joints(const Skeleton& skeleton,
                                                const skeleton::HumanoidMap& roles) {
  std::vector<std::string> out;
  const JointId pelvis = roles[skeleton::HumanoidRole::kPelvis];
  for (const auto hip : {skeleton::HumanoidRole::kLeftHip, skeleton::HumanoidRole::kRightHip}) {
    const JointId h = roles[hip];
    if (!pelvis.valid() || !h.valid() || !skeleton.is_ancestor(pelvis, h)) continue;
    for (JointId j = skeleton.parent(h); j.valid() && j != pelvis; j = skeleton.parent(j)) {
      out.push_back(skeleton.name(j));
    }
  }
  return out;
}

std::string mirrored_name(const std::string& name) {
  // (std::string::replace rather than operator+: g++ 12 warns falsely on the latter, bug 105329.)
  static const std::array<std::pair<std::string_view, std::string_view>, 3> kWords{
      {{"Left", "Right"}, {"left", "right"}, {"LEFT", "RIGHT"}}};
  std::string out = name;
  for (const auto& [a, b] : kWords) {
    if (const auto at = name.find(a); at != std::string::npos) return out.replace(at, a.size(), b);
    if (const auto at = name.find(b); at != std::string::npos) return out.replace(at, b.size(), a);
  }
  const auto upper = [](char c) { return c >= 'A' && c <= 'Z'; };
  if (name.size() >= 2 && (name[0] == 'L' || name[0] == 'R') && upper(name[1])) {
    out[0] = name[0] == 'L' ? 'R' : 'L';
    return out;
  }
  if (name.size() >= 3 && (name[name.size() - 2] == '_' || name[name.size() - 2] == '.')) {
    char& side = out.back();
    switch (side) {
      case 'l':
        side = 'r';
        return out;
      case 'r':
        side = 'l';
        return out;
      case 'L':
        side = 'R';
        return out;
      case 'R':
        side = 'L';
        return out;
      default:
        break;
    }
  }
  return {};
}

core::Result<SkeletonCalibration> calibrate_skeleton(
    const Skeleton& skeleton, std::span<const skeleton::PlacedMarker> markers,
    const mocap::MarkerTrajectories& trajectories, const SkeletonCalibrationOptions& options) {
  if (auto valid = options.validate(); !valid) return valid.error();
  if (auto valid = trajectories.validate(); !valid) return valid.error();
  const std::size_t n_joints = skeleton.joint_count();
  std::vector<std::string> names;
  for (const auto& m : markers) {
    if (!m.ride.valid() || m.ride.index() >= n_joints) {
      return core::invalid_argument(
          fmt::format("marker '{}' rides on a joint the skeleton does not have", m.name));
    }
    names.push_back(m.name);
  }
  const MarkerCorrespondence match = match_markers(names, trajectories.markers);
  std::vector<Matched> matched;
  for (std::size_t i = 0; i < markers.size(); ++i) {
    if (match.column_of_model[i] >= 0) {
      matched.push_back({i, static_cast<std::size_t>(match.column_of_model[i])});
    }
  }
  if (matched.size() < 6) {
    return core::invalid_argument(fmt::format(
        "only {} of the {} placed markers are named in the trajectories; at least 6 are needed",
        matched.size(), markers.size()));
  }
  // The frames: those seeing enough matched markers, evenly spaced.
  std::vector<std::size_t> usable;
  for (std::size_t f = 0; f < trajectories.frame_count(); ++f) {
    std::size_t seen = 0;
    for (const Matched& m : matched) seen += trajectories.at(f, m.column).allFinite() ? 1 : 0;
    if (seen >= options.min_markers) usable.push_back(f);
  }
  if (usable.empty()) {
    return core::invalid_argument(fmt::format("no frame sees {} of the {} matched markers",
                                              options.min_markers, matched.size()));
  }
  SkeletonCalibration out{skeleton,      {markers.begin(), markers.end()}, {}, 1.0, {}, {}, 0.0,
                          matched.size()};
  const std::size_t n_frames = std::min(options.max_frames, usable.size());
  for (std::size_t k = 0; k < n_frames; ++k) {
    out.frames.push_back(usable[k * usable.size() / n_frames]);
  }

  // Scale groups: one per joint with a bone (not a root), mirrored pairs sharing one.
  std::vector<int> group(n_joints, -1);
  int n_groups = 0;
  for (std::size_t j = 0; j < n_joints; ++j) {
    if (!skeleton.parent(joint_id(j)).valid() || group[j] >= 0 ||
        skeleton.joint(joint_id(j)).offset.translation.norm() == 0.0) {
      continue;
    }
    group[j] = n_groups;
    if (options.symmetric) {
      const std::string mirror = mirrored_name(skeleton.name(joint_id(j)));
      const JointId other = mirror.empty() ? JointId{} : skeleton.find(mirror);
      if (other.valid() && group[other.index()] < 0 &&
          skeleton.joint(other).offset.translation.norm() > 0.0) {
        group[other.index()] = n_groups;
      }
    }
    ++n_groups;
  }
  if (n_groups == 0) {
    return core::invalid_argument("the skeleton has no bone to calibrate");
  }
  std::vector<double> group_scale(static_cast<std::size_t>(n_groups), 1.0);
  double common = 1.0;
  std::vector<double> bone_scale(n_joints, 1.0);
  const auto update_bones = [&] {
    for (std::size_t j = 0; j < n_joints; ++j) {
      bone_scale[j] = group[j] >= 0 ? group_scale[static_cast<std::size_t>(group[j])] : 1.0;
    }
  };

  // First pose: the rest pose, its root moved onto the first frame's markers.
  std::vector<std::vector<double>> poses(n_frames, skeleton::rest_pose(skeleton));
  {
    std::vector<math::RigidTransform> world(n_joints);
    skeleton::forward_kinematics(skeleton, poses[0], world);
    std::vector<math::Vec3> at_rest;
    std::vector<math::Vec3> measured;
    for (const Matched& m : matched) {
      const math::Vec3& x = trajectories.at(out.frames[0], m.column);
      if (!x.allFinite()) continue;
      at_rest.push_back(
          world[markers[m.placed].ride.index()].apply(markers[m.placed].offset_in_joint));
      measured.push_back(x);
    }
    const math::RigidFit fit = math::fit_rigid_transform(at_rest, measured);
    const JointId root = joint_id(0);
    const auto root_values = std::span<const double>(poses[0]).subspan(
        static_cast<std::size_t>(skeleton.position_begin(root)),
        static_cast<std::size_t>(skeleton.position_count(root)));
    const math::RigidTransform local = skeleton::local_transform(skeleton, root, root_values);
    std::vector<double> values(root_values.size());
    auto set =
        skeleton::joint_values_from_local_transform(skeleton, root, fit.b_from_a * local, values);
    if (fit.degenerate || !set) {
      return core::numerical_error(
          "the skeleton's root cannot be placed on the first frame's markers (degenerate markers "
          "or a root that cannot move freely)");
    }
    std::copy(values.begin(), values.end(), poses[0].begin() + skeleton.position_begin(root));
  }

  // Each marker's placement, and the part of it that grows with its segment: a marker placed
  // along a bone (a fraction of the way from one joint to the next) sits further out on a longer
  // bone, so the prior's mean is o0 + (s − 1) (o0 · u) u with u the segment's direction in the
  // riding joint's frame (toward its longest child) and s that child bone's scale; the part off
  // the bone (skin depth) stays.
  std::vector<math::Vec3> placed0;
  std::vector<math::Vec3> along0(markers.size(), math::Vec3::Zero());
  std::vector<int> segment_group(markers.size(), -1);
  for (std::size_t i = 0; i < markers.size(); ++i) {
    placed0.push_back(markers[i].offset_in_joint);
    double longest = 0.0;
    for (const JointId c : skeleton.children(markers[i].ride)) {
      const math::Vec3& t = skeleton.joint(c).offset.translation;
      if (group[c.index()] >= 0 && t.norm() > longest) {
        longest = t.norm();
        const math::Vec3 u = t / t.norm();
        along0[i] = markers[i].offset_in_joint.dot(u) * u;
        segment_group[i] = group[c.index()];
      }
    }
  }
  // The prior's mean for marker i at group scales `scales`.
  const auto prior_mean = [&](std::size_t i, const std::vector<double>& scales) {
    const int gi = segment_group[i];
    return gi < 0
               ? placed0[i]
               : math::Vec3(placed0[i] + (scales[static_cast<std::size_t>(gi)] - 1.0) * along0[i]);
  };
  Skeleton current = skeleton;
  ik::IkScratch scratch = ik::make_ik_scratch(current);
  ik::IkOptions ik_options;
  ik_options.method = ik::IkMethod::kLevenbergMarquardt;
  ik_options.max_iterations = options.ik_iterations;
  ik_options.iterations_per_attempt = options.ik_iterations;
  ik_options.max_restarts = 0;
  ik_options.position_tolerance_m = 1e-7;
  // Locked joints keep their rest values: the IK moves every other DOF.
  std::vector<int> locked_dofs;
  std::vector<int> active_dofs;
  {
    std::vector<bool> locked(static_cast<std::size_t>(skeleton.dof_count()), false);
    for (const std::string& name : options.locked_joints) {
      const JointId j = skeleton.find(name);
      if (!j.valid()) {
        return core::invalid_argument(
            fmt::format("the locked joint '{}' is not in the skeleton", name));
      }
      for (int d = 0; d < skeleton.dof_count(j); ++d) {
        locked[static_cast<std::size_t>(skeleton.dof_begin(j) + d)] = true;
      }
    }
    for (int d = 0; d < static_cast<int>(skeleton.dof_count()); ++d) {
      (locked[static_cast<std::size_t>(d)] ? locked_dofs : active_dofs).push_back(d);
    }
  }
  if (!locked_dofs.empty()) ik_options.active_dofs = active_dofs;
  std::vector<ik::IkTarget> targets;
  const auto solve_frames = [&] {
    for (std::size_t k = 0; k < n_frames; ++k) {
      if (k > 0) poses[k] = poses[k - 1];  // warm start from the previous frame used
      targets.clear();
      for (const Matched& m : matched) {
        const math::Vec3& x = trajectories.at(out.frames[k], m.column);
        if (!x.allFinite()) continue;
        ik::IkTarget t;
        t.effector = out.markers[m.placed].ride;
        t.point_in_effector = out.markers[m.placed].offset_in_joint;
        t.position = x;
        targets.push_back(t);
      }
      (void)ik::solve_ik(current, targets, poses[k], ik_options, scratch);
    }
  };
  solve_frames();

  // The joint solve: Levenberg–Marquardt over every frame's pose increment (the skeleton's DOFs)
  // and the global unknowns — the common scale, the group scales, the marker offsets. The normal
  // equations are block-arrow shaped (frames couple only through the globals), so each step
  // eliminates the frames by their Schur complement.
  const bool free_markers = options.marker_offset_sd_m > 0.0;
  const auto n_dof = static_cast<Eigen::Index>(skeleton.dof_count());
  const auto n_scale = static_cast<Eigen::Index>(1 + n_groups);  // common, then groups
  const Eigen::Index n_global =
      n_scale + (free_markers ? 3 * static_cast<Eigen::Index>(matched.size()) : 0);
  const double inv_noise = 1.0 / options.marker_noise_m;
  const double inv_scale_sd = 1.0 / options.bone_scale_sd;
  const double inv_offset_sd = free_markers ? 1.0 / options.marker_offset_sd_m : 0.0;
  std::vector<math::RigidTransform> world(n_joints);
  std::vector<math::Vec3> g(n_joints);
  skeleton::Jacobian jac(6, n_dof);
  Eigen::MatrixXd j_glob(3, n_global);
  std::vector<Eigen::MatrixXd> h_ff(n_frames, Eigen::MatrixXd(n_dof, n_dof));
  std::vector<Eigen::MatrixXd> h_fg(n_frames, Eigen::MatrixXd(n_dof, n_global));
  std::vector<Eigen::VectorXd> b_f(n_frames, Eigen::VectorXd(n_dof));
  Eigen::MatrixXd h_gg(n_global, n_global);
  Eigen::VectorXd b_g(n_global);

  // A weak prior holds every scalar rotation DOF near the rest pose, so that motion the markers do
  // not see (a girdle joint such as CMU's LHipJoint, fingers, toes) stays at rest instead of
  // drifting along with noise; the root and translations are free.
  const std::vector<double> rest = skeleton::rest_pose(skeleton);
  struct PriorDof {
    Eigen::Index dof;
    std::size_t position;
  };
  std::vector<PriorDof> prior_dofs;
  for (std::size_t j = 0; j < n_joints; ++j) {
    const JointId id = joint_id(j);
    if (options.pose_prior_sd_rad == 0.0 || !skeleton.parent(id).valid()) continue;
    const skeleton::Articulation& a = skeleton.joint(id).articulation;
    std::vector<bool> rotation;
    if (const auto* c = std::get_if<skeleton::ChannelJoint>(&a)) {
      for (const auto& ch : c->channels)
        rotation.push_back(ch.kind == skeleton::ChannelKind::kRotation);
    } else if (std::holds_alternative<skeleton::RevoluteJoint>(a)) {
      rotation.push_back(true);
    }
    for (std::size_t d = 0; d < rotation.size(); ++d) {
      if (rotation[d]) {
        prior_dofs.push_back({skeleton.dof_begin(id) + static_cast<Eigen::Index>(d),
                              static_cast<std::size_t>(skeleton.position_begin(id)) + d});
      }
    }
  }
  const double inv_pose_sd =
      options.pose_prior_sd_rad > 0.0 ? 1.0 / options.pose_prior_sd_rad : 0.0;

  // The objective at the current state (data and priors), for the LM's acceptance test.
  const auto objective = [&](const Skeleton& figure, const std::vector<std::vector<double>>& q,
                             const std::vector<skeleton::PlacedMarker>& placed,
                             const std::vector<double>& scales, double common_scale) {
    double sum = 0.0;
    for (std::size_t k = 0; k < n_frames; ++k) {
      skeleton::forward_kinematics(figure, q[k], world);
      for (const Matched& m : matched) {
        const math::Vec3& x = trajectories.at(out.frames[k], m.column);
        if (!x.allFinite()) continue;
        const skeleton::PlacedMarker& pm = placed[m.placed];
        sum += (inv_noise * (x - world[pm.ride.index()].apply(pm.offset_in_joint))).squaredNorm();
      }
    }
    for (std::size_t k = 0; k < n_frames; ++k) {
      for (const PriorDof& d : prior_dofs) {
        sum += std::pow(inv_pose_sd * (q[k][d.position] - rest[d.position]), 2);
      }
    }
    for (const double sc : scales) sum += std::pow(inv_scale_sd * (sc - common_scale), 2);
    for (const Matched& m : matched) {
      sum += (inv_offset_sd * (placed[m.placed].offset_in_joint - prior_mean(m.placed, scales)))
                 .squaredNorm();
    }
    return sum;
  };

  double lambda = 1e-3;
  double cost = objective(current, poses, out.markers, group_scale, common);
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    h_gg.setZero();
    b_g.setZero();
    for (std::size_t k = 0; k < n_frames; ++k) {
      h_ff[k].setZero();
      h_fg[k].setZero();
      b_f[k].setZero();
      skeleton::forward_kinematics(current, poses[k], world);
      for (std::size_t j = 0; j < n_joints; ++j) {
        const skeleton::JointDesc& jd = skeleton.joint(joint_id(j));  // the unscaled offsets
        const JointId parent = skeleton.parent(joint_id(j));
        if (jd.placement == skeleton::ArticulationPlacement::kAfterOffset) {
          const math::Quat r =
              parent.valid() ? world[parent.index()].rotation : math::Quat::Identity();
          g[j] = r * jd.offset.translation;
        } else {
          g[j] = world[j].rotation * (jd.offset.rotation.conjugate() * jd.offset.translation);
        }
      }
      for (std::size_t i = 0; i < matched.size(); ++i) {
        const Matched& m = matched[i];
        const math::Vec3& x = trajectories.at(out.frames[k], m.column);
        if (!x.allFinite()) continue;
        const skeleton::PlacedMarker& pm = out.markers[m.placed];
        const math::RigidTransform& w_ride = world[pm.ride.index()];
        const math::Vec3 r = inv_noise * (x - w_ride.apply(pm.offset_in_joint));
        skeleton::jacobian(current, poses[k], world, pm.ride, pm.offset_in_joint, jac);
        const Eigen::MatrixXd j_pose = inv_noise * jac.topRows(3);
        j_glob.setZero();
        for (JointId j = pm.ride; j.valid(); j = skeleton.parent(j)) {
          if (group[j.index()] >= 0) {
            j_glob.col(1 + group[j.index()]) += inv_noise * g[j.index()];
          }
        }
        if (free_markers) {
          j_glob.block<3, 3>(0, n_scale + 3 * static_cast<Eigen::Index>(i)) =
              inv_noise * w_ride.rotation.toRotationMatrix();
        }
        h_ff[k].noalias() += j_pose.transpose() * j_pose;
        h_fg[k].noalias() += j_pose.transpose() * j_glob;
        b_f[k].noalias() += j_pose.transpose() * r;
        h_gg.noalias() += j_glob.transpose() * j_glob;
        b_g.noalias() += j_glob.transpose() * r;
      }
      for (const PriorDof& d : prior_dofs) {
        h_ff[k](d.dof, d.dof) += inv_pose_sd * inv_pose_sd;
        b_f[k](d.dof) -= inv_pose_sd * inv_pose_sd * (poses[k][d.position] - rest[d.position]);
      }
      // Locked DOFs do not move: their rows and columns become the identity's, their step 0.
      for (const int d : locked_dofs) {
        h_ff[k].row(d).setZero();
        h_ff[k].col(d).setZero();
        h_ff[k](d, d) = 1.0;
        h_fg[k].row(d).setZero();
        b_f[k](d) = 0.0;
      }
    }
    // Priors: each group's scale near the common one; each marker near its placement.
    for (int k = 0; k < n_groups; ++k) {
      const Eigen::Index c = 1 + k;
      const double r = -inv_scale_sd * (group_scale[static_cast<std::size_t>(k)] - common);
      const double w = inv_scale_sd * inv_scale_sd;
      h_gg(c, c) += w;
      h_gg(0, 0) += w;
      h_gg(c, 0) -= w;
      h_gg(0, c) -= w;
      b_g(c) += inv_scale_sd * r;
      b_g(0) -= inv_scale_sd * r;
    }
    if (free_markers) {
      for (std::size_t i = 0; i < matched.size(); ++i) {
        // Residual (mean − o)/σ: ∂/∂o = −I/σ, ∂/∂s = along/σ (Gauss–Newton: H += JᵀJ, b −= Jᵀr).
        const std::size_t pi = matched[i].placed;
        const math::Vec3 r =
            inv_offset_sd * (prior_mean(pi, group_scale) - out.markers[pi].offset_in_joint);
        Eigen::Matrix<double, 3, Eigen::Dynamic> j_prior =
            Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, n_global);
        j_prior.block<3, 3>(0, n_scale + 3 * static_cast<Eigen::Index>(i)) =
            inv_offset_sd * Eigen::Matrix3d::Identity();
        if (segment_group[pi] >= 0)
          j_prior.col(1 + segment_group[pi]) = -inv_offset_sd * along0[pi];
        h_gg.noalias() += j_prior.transpose() * j_prior;
        b_g.noalias() += j_prior.transpose() * r;
      }
    }
    // Damped steps until one lowers the objective (or the damping gives up).
    bool accepted = false;
    for (int attempt = 0; attempt < 10 && !accepted; ++attempt) {
      Eigen::MatrixXd schur = h_gg;
      Eigen::VectorXd rhs = b_g;
      schur.diagonal() += lambda * h_gg.diagonal() + Eigen::VectorXd::Constant(n_global, 1e-9);
      std::vector<Eigen::LDLT<Eigen::MatrixXd>> frame_solvers;
      frame_solvers.reserve(n_frames);
      for (std::size_t k = 0; k < n_frames; ++k) {
        Eigen::MatrixXd damped = h_ff[k];
        damped.diagonal() += lambda * h_ff[k].diagonal() + Eigen::VectorXd::Constant(n_dof, 1e-9);
        frame_solvers.emplace_back(damped);
        const Eigen::MatrixXd hinv_fg = frame_solvers.back().solve(h_fg[k]);
        schur.noalias() -= h_fg[k].transpose() * hinv_fg;
        rhs.noalias() -= hinv_fg.transpose() * b_f[k];
      }
      const Eigen::VectorXd d_glob = schur.ldlt().solve(rhs);
      if (!d_glob.allFinite()) {
        lambda *= 10.0;
        continue;
      }
      // The candidate state.
      std::vector<std::vector<double>> next_poses = poses;
      std::vector<double> step(static_cast<std::size_t>(n_dof));
      for (std::size_t k = 0; k < n_frames; ++k) {
        const Eigen::VectorXd d = frame_solvers[k].solve(b_f[k] - h_fg[k] * d_glob);
        for (Eigen::Index c = 0; c < n_dof; ++c) step[static_cast<std::size_t>(c)] = d[c];
        skeleton::integrate(current, poses[k], step, 1.0, next_poses[k]);
      }
      const double next_common = common + d_glob(0);
      std::vector<double> next_scales = group_scale;
      for (int k = 0; k < n_groups; ++k) next_scales[static_cast<std::size_t>(k)] += d_glob(1 + k);
      std::vector<skeleton::PlacedMarker> next_markers = out.markers;
      if (free_markers) {
        for (std::size_t i = 0; i < matched.size(); ++i) {
          next_markers[matched[i].placed].offset_in_joint +=
              d_glob.segment<3>(n_scale + 3 * static_cast<Eigen::Index>(i));
        }
      }
      std::vector<double> next_bones(n_joints, 1.0);
      for (std::size_t j = 0; j < n_joints; ++j) {
        if (group[j] >= 0) next_bones[j] = next_scales[static_cast<std::size_t>(group[j])];
      }
      auto next_figure = scaled(skeleton, next_bones);
      if (!next_figure) return next_figure.error();
      const double next_cost =
          objective(*next_figure, next_poses, next_markers, next_scales, next_common);
      if (next_cost < cost) {
        accepted = true;
        const bool converged = cost - next_cost < 1e-9 * cost;
        cost = next_cost;
        poses = std::move(next_poses);
        common = next_common;
        group_scale = std::move(next_scales);
        out.markers = std::move(next_markers);
        current = std::move(*next_figure);
        lambda = std::max(lambda / 3.0, 1e-9);
        if (converged) iteration = options.iterations;
      } else {
        lambda *= 4.0;
      }
    }
    if (!accepted) break;
  }
  update_bones();

  // The residual at the end.
  double sum_sq = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < n_frames; ++k) {
    skeleton::forward_kinematics(current, poses[k], world);
    for (const Matched& m : matched) {
      const math::Vec3& x = trajectories.at(out.frames[k], m.column);
      if (!x.allFinite()) continue;
      const skeleton::PlacedMarker& pm = out.markers[m.placed];
      sum_sq += (x - world[pm.ride.index()].apply(pm.offset_in_joint)).squaredNorm();
      ++n;
    }
  }
  out.rms_m = std::sqrt(sum_sq / static_cast<double>(std::max<std::size_t>(n, 1)));
  out.skeleton = std::move(current);
  out.bone_scales = bone_scale;
  out.common_scale = common;
  out.poses = std::move(poses);
  return out;
}

}  // namespace kinema::fit
