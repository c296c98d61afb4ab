#include "kinema/fit/functional_joint.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/Eigenvalues>

namespace kinema::fit {
namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// The stacked system A_i = [R_p, −R_c], b_i = t_c − t_p over the common valid frames, as its
// normal equations M = Σ AᵀA, v = Σ Aᵀb (M is 6 × 6 whatever the frame count).
struct Normal {
  Mat6 m = Mat6::Zero();
  Vec6 v = Vec6::Zero();
  std::vector<std::size_t> frames{};
};

core::Result<Normal> normal_equations(const SegmentPoses& parent, const SegmentPoses& child,
                                      const FunctionalJointOptions& options) {
  if (options.min_frames < 3) {
    return core::invalid_argument("FunctionalJointOptions::min_frames must be at least 3");
  }
  if (!(options.rank_tolerance > 0.0 && options.rank_tolerance < 1.0) ||
      !(options.min_conditioning > 0.0 && options.min_conditioning < 1.0)) {
    return core::invalid_argument(
        "FunctionalJointOptions::rank_tolerance and min_conditioning must lie in (0, 1)");
  }
  if (parent.valid.size() != child.valid.size() ||
      parent.world_from_segment.size() != parent.valid.size() ||
      child.world_from_segment.size() != child.valid.size()) {
    return core::invalid_argument(
        fmt::format("the two segments' poses cover different frames ({} and {})",
                    parent.valid.size(), child.valid.size()));
  }
  Normal n;
  for (std::size_t f = 0; f < parent.valid.size(); ++f) {
    if (!parent.valid[f] || !child.valid[f]) continue;
    const math::RigidTransform& p = parent.world_from_segment[f];
    const math::RigidTransform& c = child.world_from_segment[f];
    Eigen::Matrix<double, 3, 6> a;
    a.leftCols<3>() = p.rotation.toRotationMatrix();
    a.rightCols<3>() = -c.rotation.toRotationMatrix();
    n.m.noalias() += a.transpose() * a;
    n.v.noalias() += a.transpose() * (c.translation - p.translation);
    n.frames.push_back(f);
  }
  if (n.frames.size() < options.min_frames) {
    return core::invalid_argument(
        fmt::format("the two segments are seen together in {} frames; at least {} are needed",
                    n.frames.size(), options.min_frames));
  }
  return n;
}

// The minimum-norm least-squares solution of M x = v keeping the eigen-directions whose singular
// value (the square root of M's eigenvalue) is above `tolerance` times the largest, and dropping
// the `drop` smallest ones in any case.
Vec6 solve_dropping(const Eigen::SelfAdjointEigenSolver<Mat6>& eig, const Vec6& v, double tolerance,
                    int drop) {
  const Vec6& lambda = eig.eigenvalues();  // increasing
  const double largest = std::sqrt(std::max(lambda[5], 0.0));
  Vec6 x = Vec6::Zero();
  for (int k = drop; k < 6; ++k) {
    const double sigma = std::sqrt(std::max(lambda[k], 0.0));
    if (sigma <= tolerance * largest) continue;
    const Vec6 u = eig.eigenvectors().col(k);
    x += u * (u.dot(v) / lambda[k]);
  }
  return x;
}

// The normal equations of the two segments and their eigen-decomposition; kNumerical (naming
// `what` the caller looks for) when nothing moved.
struct Decomposed {
  Normal n;
  Eigen::SelfAdjointEigenSolver<Mat6> eig;
};

core::Result<Decomposed> decomposed(const SegmentPoses& parent, const SegmentPoses& child,
                                    const FunctionalJointOptions& options, const char* what) {
  auto n = normal_equations(parent, child, options);
  if (!n) return n.error();
  Decomposed out{std::move(*n), Eigen::SelfAdjointEigenSolver<Mat6>()};
  out.eig.compute(out.n.m);
  if (!(out.eig.eigenvalues()[5] > 0.0)) {
    return core::numerical_error(
        fmt::format("the two segments did not move: no joint {} can be found", what));
  }
  return out;
}

}  // namespace

core::Result<SegmentPoses> segment_poses(const mocap::MarkerTrajectories& trajectories,
                                         std::span<const std::size_t> columns,
                                         const SegmentPoseOptions& options) {
  if (auto valid = trajectories.validate(); !valid) return valid.error();
  if (options.min_markers < 3 || !(options.max_rms_m > 0.0)) {
    return core::invalid_argument(
        "SegmentPoseOptions needs min_markers ≥ 3 and a positive max_rms_m");
  }
  if (columns.size() < 3) {
    return core::invalid_argument(fmt::format(
        "a segment needs at least three markers for its pose; {} given", columns.size()));
  }
  std::set<std::size_t> seen;
  for (const std::size_t c : columns) {
    if (c >= trajectories.markers.size() || !seen.insert(c).second) {
      return core::invalid_argument(
          fmt::format("marker column {} is out of range (the take has {}) or repeated", c,
                      trajectories.markers.size()));
    }
  }
  const std::size_t frames = trajectories.frame_count();
  SegmentPoses out;
  out.world_from_segment.assign(frames, math::RigidTransform{});
  out.valid.assign(frames, false);
  bool found = false;
  for (std::size_t f = 0; f < frames && !found; ++f) {
    found = std::all_of(columns.begin(), columns.end(),
                        [&](std::size_t c) { return trajectories.at(f, c).allFinite(); });
    if (found) out.reference_frame = f;
  }
  if (!found) {
    std::string names;
    for (const std::size_t c : columns)
      names += (names.empty() ? "" : ", ") + trajectories.markers[c];
    return core::invalid_argument(fmt::format(
        "no frame sees every marker of the segment ({}) for its reference shape", names));
  }
  math::Vec3 centroid = math::Vec3::Zero();
  for (const std::size_t c : columns) centroid += trajectories.at(out.reference_frame, c);
  centroid /= static_cast<double>(columns.size());
  for (const std::size_t c : columns) {
    out.reference.push_back(trajectories.at(out.reference_frame, c) - centroid);
  }
  std::vector<math::Vec3> in_segment;
  std::vector<math::Vec3> in_world;
  double sum_sq = 0.0;
  std::size_t valid = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    in_segment.clear();
    in_world.clear();
    for (std::size_t k = 0; k < columns.size(); ++k) {
      const math::Vec3& p = trajectories.at(f, columns[k]);
      if (p.allFinite()) {
        in_segment.push_back(out.reference[k]);
        in_world.push_back(p);
      }
    }
    if (in_world.size() < options.min_markers) continue;
    const math::RigidFit fit = math::fit_rigid_transform(in_segment, in_world);
    if (fit.degenerate || !(fit.rms_m <= options.max_rms_m)) continue;
    out.world_from_segment[f] = fit.b_from_a;
    out.valid[f] = true;
    sum_sq += fit.rms_m * fit.rms_m;
    ++valid;
  }
  out.rms_m = valid > 0 ? std::sqrt(sum_sq / static_cast<double>(valid)) : 0.0;
  return out;
}

core::Result<FunctionalJointCentre> score_joint_centre(const SegmentPoses& parent,
                                                       const SegmentPoses& child,
                                                       const FunctionalJointOptions& options) {
  auto solved = decomposed(parent, child, options, "centre");
  if (!solved) return solved.error();
  const Normal* n = &solved->n;
  const Eigen::SelfAdjointEigenSolver<Mat6>& eig = solved->eig;
  const Vec6& lambda = eig.eigenvalues();
  FunctionalJointCentre out;
  out.conditioning = std::sqrt(std::max(lambda[0], 0.0) / lambda[5]);
  out.determined = out.conditioning >= options.min_conditioning;
  const Vec6 x = solve_dropping(eig, n->v, options.rank_tolerance, 0);
  out.in_parent = x.head<3>();
  out.in_child = x.tail<3>();
  double sum_sq = 0.0;
  for (const std::size_t f : n->frames) {
    const math::Vec3 d = parent.world_from_segment[f].apply(out.in_parent) -
                         child.world_from_segment[f].apply(out.in_child);
    sum_sq += d.squaredNorm();
  }
  out.frames = n->frames.size();
  out.rms_m = std::sqrt(sum_sq / static_cast<double>(out.frames));
  return out;
}

core::Result<FunctionalJointAxis> sara_joint_axis(const SegmentPoses& parent,
                                                  const SegmentPoses& child,
                                                  const FunctionalJointOptions& options) {
  auto solved = decomposed(parent, child, options, "axis");
  if (!solved) return solved.error();
  const Normal* n = &solved->n;
  const Eigen::SelfAdjointEigenSolver<Mat6>& eig = solved->eig;
  const Vec6& lambda = eig.eigenvalues();
  FunctionalJointAxis out;
  const Vec6 x = eig.eigenvectors().col(0);
  out.in_parent = x.head<3>().normalized();
  out.in_child = x.tail<3>().normalized();
  int dominant = 0;
  out.in_parent.cwiseAbs().maxCoeff(&dominant);
  if (out.in_parent[dominant] < 0.0) {
    out.in_parent = -out.in_parent;
    out.in_child = -out.in_child;
  }
  out.hinge_ratio = lambda[1] > 0.0 ? std::sqrt(std::max(lambda[0], 0.0) / lambda[1]) : 1.0;
  // A point on the axis: SCoRE without the axis direction (its null direction for a hinge).
  const Vec6 point = solve_dropping(eig, n->v, options.rank_tolerance, 1);
  out.point_in_parent = point.head<3>();
  out.point_in_child = point.tail<3>();
  double sum_sq = 0.0;
  for (const std::size_t f : n->frames) {
    const math::Vec3 ap = parent.world_from_segment[f].rotation * out.in_parent;
    const math::Vec3 ac = child.world_from_segment[f].rotation * out.in_child;
    const double angle = std::atan2(ap.cross(ac).norm(), ap.dot(ac));
    sum_sq += angle * angle;
  }
  out.frames = n->frames.size();
  out.rms_rad = std::sqrt(sum_sq / static_cast<double>(out.frames));
  return out;
}

}  // namespace kinema::fit
