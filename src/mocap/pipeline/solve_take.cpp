#include "kinema/mocap/pipeline/solve_take.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "kinema/fit/marker_data.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/osim_from_skeleton.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::mocap {
namespace {

using skeleton::HumanoidRole;
using skeleton::JointId;

// The first `frames` frames of `t`.
MarkerTrajectories first_frames(const MarkerTrajectories& t, std::size_t frames) {
  MarkerTrajectories out = make_trajectories(t.markers, frames, t.frame_rate);
  out.times.assign(t.times.begin(), t.times.begin() + static_cast<std::ptrdiff_t>(frames));
  std::copy(t.positions.begin(),
            t.positions.begin() + static_cast<std::ptrdiff_t>(frames * t.markers.size()),
            out.positions.begin());
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

core::Result<void> SolveOptions::validate() const {
  if (!(calibration_seconds > 0.0) || !std::isfinite(calibration_seconds)) {
    return core::invalid_argument("SolveOptions::calibration_seconds must be positive and finite");
  }
  if (!std::isfinite(floor_height_m)) {
    return core::invalid_argument("SolveOptions::floor_height_m must be finite");
  }
  if (ik_iterations < 1) return core::invalid_argument("SolveOptions::ik_iterations must be ≥ 1");
  if (!(outlier_m >= 0.0) || !std::isfinite(outlier_m)) {
    return core::invalid_argument("SolveOptions::outlier_m must be zero or positive and finite");
  }
  if (!(rest_weight >= 0.0) || !std::isfinite(rest_weight)) {
    return core::invalid_argument("SolveOptions::rest_weight must be zero or positive and finite");
  }
  return calibration.validate();
}

core::Result<SolvedMotion> solve_markers(const MarkerTrajectories& markers,
                                         const skeleton::Skeleton& figure,
                                         const skeleton::MarkerSet& set,
                                         const SolveOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (auto valid = options.validate(); !valid) return valid.error();
  if (auto valid = markers.validate(); !valid) return valid.error();
  if (markers.frame_count() == 0) return core::invalid_argument("the markers have no frame");
  const std::vector<double> rest = skeleton::rest_pose(figure);
  auto roles = skeleton::map_humanoid(figure, skeleton::joint_positions(figure, rest));
  if (!roles) return roles.error();
  auto placed = skeleton::place_markers(set, figure, *roles, rest);
  if (!placed) return placed.error();

  // The subject: the first calibration_seconds.
  const auto calibration_frames = std::clamp<std::size_t>(
      static_cast<std::size_t>(std::lround(options.calibration_seconds * markers.frame_rate)), 1,
      markers.frame_count());
  fit::SkeletonCalibrationOptions calibration_options = options.calibration;
  for (const std::string& j : fit::pelvis_internal_joints(figure, *roles)) {
    calibration_options.locked_joints.push_back(j);
  }
  auto calibration = fit::calibrate_skeleton(
      figure, placed->markers, first_frames(markers, calibration_frames), calibration_options);
  if (!calibration) return calibration.error();

  // The calibrated figure as a model; its markers in the set's order.
  auto model =
      skeleton::osim_model_of(calibration->skeleton, calibration->markers, math::Vec3::UnitZ());
  if (!model) return model.error();
  SolvedMotion out{
      skeleton::Motion{calibration->skeleton, 1.0 / markers.frame_rate, markers.frame_count(), {}},
      calibration->markers,
      *calibration,
      std::nullopt,
      0.0,
      {},
      {},
      0.0,
      0,
      0,
      0.0};

  // Contacts: the markers riding the ankles and toes (heel, ankle, toe markers).
  fit::MarkerIkOptions ik;
  ik.max_iterations = options.ik_iterations;
  // Locked joints stay at rest in the IK too: their coordinates are locked at 0. The model's
  // default pose — where the IK starts its first frame and its restarts — is the calibration's
  // fitted first frame, not the figure's rest pose.
  {
    skeleton::OsimModelDesc desc = model->model.description();
    std::vector<double> first_pose(desc.coordinates.size(), 0.0);
    skeleton::osim_coordinates_of_pose(*model, calibration->skeleton, calibration->poses.front(),
                                       {}, first_pose);
    for (std::size_t c = 0; c < desc.coordinates.size(); ++c) {
      if (!desc.coordinates[c].locked) desc.coordinates[c].default_value = first_pose[c];
    }
    for (const std::string& name : calibration_options.locked_joints) {
      const JointId j = calibration->skeleton.find(name);
      if (!j.valid()) continue;
      for (std::size_t k = 0; k < model->coordinate_count[j.index()]; ++k) {
        desc.coordinates[model->first_coordinate[j.index()] + k].locked = true;
      }
    }
    auto locked = skeleton::OsimModel::build(std::move(desc));
    if (!locked) return locked.error();
    model->model = std::move(*locked);
  }
  // A weak pull of every non-root rotation toward the rest pose: it decides only what the
  // markers leave free (a middle spine joint between the pelvis and chest clusters, the neck
  // chain under the head markers, fingers), as the calibration's priors do for the bones.
  if (options.rest_weight > 0.0) {
    for (std::size_t j = 0; j < calibration->skeleton.joint_count(); ++j) {
      const JointId id{static_cast<std::int32_t>(j)};
      if (!calibration->skeleton.parent(id).valid()) continue;
      for (std::size_t k = 0; k < model->coordinate_count[j]; ++k) {
        const skeleton::OsimCoordinateId c{
            static_cast<std::int32_t>(model->first_coordinate[j] + k)};
        if (model->model.coordinates()[c.index()].motion_type !=
            skeleton::OsimMotionType::kRotational) {
          continue;
        }
        ik.coordinate_tasks.push_back({c, options.rest_weight, 0.0});
      }
    }
  }
  if (options.floor != SolveOptions::Floor::kNone) {
    std::vector<JointId> feet;
    for (const HumanoidRole r : {HumanoidRole::kLeftAnkle, HumanoidRole::kRightAnkle,
                                 HumanoidRole::kLeftToe, HumanoidRole::kRightToe}) {
      if ((*roles)[r].valid()) feet.push_back((*roles)[r]);
    }
    fit::FloorPlane floor{math::Vec3::UnitZ(), 0.0, {}};
    const double radius = 0.5 * set.diameter_m;
    double lowest = std::numeric_limits<double>::infinity();
    const fit::MarkerCorrespondence match = [&] {
      std::vector<std::string> names;
      for (const auto& m : calibration->markers) names.push_back(m.name);
      return fit::match_markers(names, markers.markers);
    }();
    for (std::size_t i = 0; i < calibration->markers.size(); ++i) {
      const skeleton::PlacedMarker& m = calibration->markers[i];
      if (std::find(feet.begin(), feet.end(), m.ride) == feet.end()) continue;
      floor.contacts.push_back({model->body_of_joint[m.ride.index()], m.offset_in_joint});
      out.contact_markers.push_back(m.name);
      if (match.column_of_model[i] < 0) continue;
      for (std::size_t f = 0; f < calibration_frames; ++f) {
        const math::Vec3& p = markers.at(f, static_cast<std::size_t>(match.column_of_model[i]));
        if (p.allFinite()) lowest = std::min(lowest, p.z());
      }
    }
    if (!floor.contacts.empty()) {
      // The plane under the marker balls: contacts (their centres) stay a radius above it.
      out.floor_height_m = options.floor == SolveOptions::Floor::kHeight
                               ? options.floor_height_m
                               : (std::isfinite(lowest) ? lowest - radius : 0.0);
      floor.height = out.floor_height_m + radius;
      out.floor = floor;
      ik.floor = std::move(floor);
    }
  }
  auto take = fit::solve_marker_ik(model->model, markers, ik);
  if (!take) return take.error();
  // Markers the labelling got wrong (or a ghost named) pull the pose away: samples further than
  // outlier_m from where the first solve puts their marker are dropped and the take solved again.
  if (options.outlier_m > 0.0) {
    std::vector<std::string> names;
    for (const auto& m : model->model.markers()) names.push_back(m.name);
    const fit::MarkerCorrespondence match = fit::match_markers(names, markers.markers);
    MarkerTrajectories kept = markers;
    std::size_t dropped = 0;
    const std::size_t n_model = model->model.markers().size();
    for (std::size_t k = 0; k < take->frames.size(); ++k) {
      for (std::size_t m = 0; m < n_model; ++m) {
        if (match.column_of_model[m] < 0) continue;
        math::Vec3& x =
            kept.at(take->frames[k], static_cast<std::size_t>(match.column_of_model[m]));
        if (x.allFinite() &&
            (x - take->model_markers[k * n_model + m]).norm() > options.outlier_m) {
          x = math::Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
          ++dropped;
        }
      }
    }
    out.outliers = dropped;
    if (dropped > 0) {
      take = fit::solve_marker_ik(model->model, kept, ik);
      if (!take) return take.error();
    }
  }
  const std::size_t nq = model->model.coordinates().size();
  const std::size_t np = calibration->skeleton.position_count();
  out.motion.positions.assign(markers.frame_count() * np, 0.0);
  std::vector<double> pose(np);
  for (std::size_t k = 0; k < take->frames.size(); ++k) {
    skeleton::pose_of_osim_coordinates(*model, calibration->skeleton,
                                       std::span<const double>(take->q).subspan(k * nq, nq), pose);
    std::copy(pose.begin(), pose.end(),
              out.motion.positions.begin() + static_cast<std::ptrdiff_t>(take->frames[k] * np));
  }
  double sum_sq = 0.0;
  std::size_t seen = 0;
  for (const auto& r : take->reports) {
    sum_sq += r.total_squared_error;
    seen += r.markers_used;
  }
  out.frames = take->reports;
  out.restarts = take->restarts;
  out.marker_rms_m = seen > 0 ? std::sqrt(sum_sq / static_cast<double>(seen)) : 0.0;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

std::optional<SkeletonEvaluation> evaluate_skeleton(const SolvedMotion& solved,
                                                    const MarkerTrajectories& true_joints) {
  const skeleton::Skeleton& s = solved.motion.skeleton;
  if (true_joints.frame_count() != solved.motion.frame_count) return std::nullopt;
  // Skeleton joint j ↔ truth column, for the humanoid's role joints (the joints a marker set
  // determines; fingers' ends and girdle joints are not).
  auto roles = skeleton::map_humanoid(s, skeleton::joint_positions(s, skeleton::rest_pose(s)));
  if (!roles) return std::nullopt;
  std::vector<int> column(s.joint_count(), -1);
  std::size_t matched = 0;
  for (std::size_t j = 0; j < s.joint_count(); ++j) {
    if (!roles->role_of(JointId{static_cast<std::int32_t>(j)})) continue;
    const auto it = std::find(true_joints.markers.begin(), true_joints.markers.end(),
                              s.name(JointId{static_cast<std::int32_t>(j)}));
    if (it != true_joints.markers.end()) {
      column[j] = static_cast<int>(it - true_joints.markers.begin());
      ++matched;
    }
  }
  if (matched < 3) return std::nullopt;
  SkeletonEvaluation out;
  out.joints = matched;
  std::vector<double> positions;
  std::vector<double> directions;
  std::vector<std::vector<double>> true_lengths(s.joint_count());
  std::vector<math::RigidTransform> world(s.joint_count());
  for (std::size_t f = 0; f < solved.motion.frame_count; ++f) {
    skeleton::forward_kinematics(s, solved.motion.frame(f), world);
    for (std::size_t j = 0; j < s.joint_count(); ++j) {
      if (column[j] < 0) continue;
      const math::Vec3& t = true_joints.at(f, static_cast<std::size_t>(column[j]));
      if (!t.allFinite()) continue;
      positions.push_back((world[j].translation - t).norm());
      // The bone to the nearest compared ancestor (the role skeleton's bone).
      JointId parent = s.parent(JointId{static_cast<std::int32_t>(j)});
      while (parent.valid() && column[parent.index()] < 0) parent = s.parent(parent);
      if (!parent.valid()) continue;
      const math::Vec3& tp = true_joints.at(f, static_cast<std::size_t>(column[parent.index()]));
      const math::Vec3 true_bone = t - tp;
      const math::Vec3 bone = world[j].translation - world[parent.index()].translation;
      if (true_bone.norm() < 1e-3 || bone.norm() < 1e-3) continue;  // a zero-length bone
      directions.push_back(std::atan2(bone.cross(true_bone).norm(), bone.dot(true_bone)));
      true_lengths[j].push_back(true_bone.norm());
    }
  }
  std::vector<double> lengths;
  skeleton::forward_kinematics(s, solved.motion.frame(0), world);  // rigid bones: any frame
  for (std::size_t j = 0; j < s.joint_count(); ++j) {
    if (true_lengths[j].empty()) continue;
    // The fitted length of the same role bone.
    JointId parent = s.parent(JointId{static_cast<std::int32_t>(j)});
    while (parent.valid() && column[parent.index()] < 0) parent = s.parent(parent);
    const double fitted = (world[j].translation - world[parent.index()].translation).norm();
    lengths.push_back(std::abs(fitted - median(true_lengths[j])));
  }
  out.joint_position_m = summarise_errors(positions);
  out.bone_direction_rad = summarise_errors(directions);
  out.bone_length_m = summarise_errors(lengths);
  if (solved.floor) {
    for (const auto& r : solved.frames) {
      out.floor_penetration_m = std::max(out.floor_penetration_m, r.floor_violation);
    }
  }
  return out;
}

}  // namespace kinema::mocap
