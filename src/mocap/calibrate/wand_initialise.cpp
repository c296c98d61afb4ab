// Steps 2 and 3 of the wand calibration: the first pair from the essential matrix, then every
// other camera by resection against the wand markers the placed cameras triangulate.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "blocks.hpp"
#include "reprojection_cost.hpp"
#include "wand_steps.hpp"

#include "kinema/mocap/calibrate/calibrate.hpp"
#include "kinema/mocap/triangulate/triangulate.hpp"

namespace kinema::mocap::detail {
namespace {

using math::Mat3;
using math::Vec2;
using math::Vec3;

// Linear 8-point estimate on normalised (undistorted) coordinates, projected onto the essential
// manifold (two equal singular values, the third zero).
Mat3 essential_8point(std::span<const Vec2> x1, std::span<const Vec2> x2,
                      std::span<const int> idx) {
  Eigen::MatrixXd A(static_cast<Eigen::Index>(idx.size()), 9);
  for (std::size_t r = 0; r < idx.size(); ++r) {
    const Vec2& a = x1[static_cast<std::size_t>(idx[r])];
    const Vec2& b = x2[static_cast<std::size_t>(idx[r])];
    A.row(static_cast<Eigen::Index>(r)) << b.x() * a.x(), b.x() * a.y(), b.x(), b.y() * a.x(),
        b.y() * a.y(), b.y(), a.x(), a.y(), 1.0;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd e = svd.matrixV().col(8);
  Mat3 E;
  E << e(0), e(1), e(2), e(3), e(4), e(5), e(6), e(7), e(8);
  Eigen::JacobiSVD<Mat3> s(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return s.matrixU() * Eigen::Vector3d(1.0, 1.0, 0.0).asDiagonal() * s.matrixV().transpose();
}

double sampson(const Mat3& E, const Vec2& a, const Vec2& b) {
  const Vec3 x1 = a.homogeneous();
  const Vec3 x2 = b.homogeneous();
  const Vec3 Ex1 = E * x1;
  const Vec3 Etx2 = E.transpose() * x2;
  const double num = x2.dot(Ex1);
  const double den = Ex1.head<2>().squaredNorm() + Etx2.head<2>().squaredNorm();
  return den > 0.0 ? num * num / den : std::numeric_limits<double>::infinity();
}

// Relative pose cam2_from_cam1 (unit baseline) from E, by cheirality over the points.
math::RigidTransform pose_from_essential(const Mat3& E, std::span<const Vec2> x1,
                                         std::span<const Vec2> x2, std::span<const int> inliers) {
  Eigen::JacobiSVD<Mat3> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 U = svd.matrixU();
  Mat3 V = svd.matrixV();
  if (U.determinant() < 0.0) U.col(2) *= -1.0;
  if (V.determinant() < 0.0) V.col(2) *= -1.0;
  Mat3 W;
  W << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Mat3 Rs[2] = {U * W * V.transpose(), U * W.transpose() * V.transpose()};
  const Vec3 ts[2] = {U.col(2), -U.col(2)};
  math::RigidTransform best;
  int best_count = -1;
  for (const Mat3& R : Rs) {
    for (const Vec3& t : ts) {
      int count = 0;
      for (int i : inliers) {
        // Depths s1, s2 with s2 x2 = s1 R x1 + t (least squares).
        const Vec3 a = R * x1[static_cast<std::size_t>(i)].homogeneous();
        const Vec3 b = x2[static_cast<std::size_t>(i)].homogeneous();
        Eigen::Matrix<double, 3, 2> M;
        M.col(0) = a;
        M.col(1) = -b;
        const Eigen::Vector2d s = M.colPivHouseholderQr().solve(-t);
        if (s(0) > 0.0 && s(1) > 0.0) ++count;
      }
      if (count > best_count) {
        best_count = count;
        best = {math::Quat(R).normalized(), t};
      }
    }
  }
  return best;
}

// The pose of camera c from 3-D points it sees (resection), with its intrinsics held.
core::Result<math::RigidTransform> resect(const Camera& c,
                                          std::span<const PointCorrespondence> points) {
  auto P = projection_dlt(points);
  if (!P) return P.error();
  auto d = decompose_projection(*P);
  if (!d) return d.error();
  CameraBlocks b = blocks_of(c);
  b.pose = detail::pose_block(d->cam_from_world);
  ceres::Problem problem;
  for (const auto& p : points) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<detail::ReprojectionCost, 2, 5, 5, 6>(
                                 new detail::ReprojectionCost(p.point_in_world, p.pixel, 0.0)),
                             new ceres::HuberLoss(2.0), b.intrinsics.data(), b.distortion.data(),
                             b.pose.data());
  }
  problem.SetParameterBlockConstant(b.intrinsics.data());
  problem.SetParameterBlockConstant(b.distortion.data());
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(50, false), &problem, &summary);
  if (!summary.IsSolutionUsable())
    return core::numerical_error("a camera's resection did not converge");
  return detail::pose_from_block(b.pose);
}

// The pair of cameras that see the wand together in the most frames (the first such pair in
// rig order).
core::Result<CameraPair> best_connected_pair(const WandSightings& seen, std::size_t n_cameras) {
  std::size_t pi = 0;
  std::size_t pj = 1;
  int most = -1;
  for (std::size_t i = 0; i < n_cameras; ++i)
    for (std::size_t j = i + 1; j < n_cameras; ++j) {
      int common = 0;
      for (const auto& row : seen) common += row[i].found && row[j].found ? 1 : 0;
      if (common > most) {
        most = common;
        pi = i;
        pj = j;
      }
    }
  if (most < 4)
    return core::numerical_error("no two cameras see the wand together in 4 frames or more");
  return CameraPair{.first = pi, .second = pj};
}

// second_from_first with a unit baseline: the essential matrix of the pair's common wand markers
// in seeded RANSAC (8-point samples, Sampson distance below options.ransac.threshold_px at the
// pair's focal length), refitted on the consensus, its pose chosen by cheirality.
core::Result<math::RigidTransform> relative_pose(std::span<const Camera> rig,
                                                 const WandSightings& seen, CameraPair pair,
                                                 const WandOptions& options) {
  const std::size_t pi = pair.first;
  const std::size_t pj = pair.second;
  std::vector<Vec2> x1;
  std::vector<Vec2> x2;
  for (std::size_t f = 0; f < seen.size(); ++f) {
    if (!seen[f][pi].found || !seen[f][pj].found) continue;
    for (int m = 0; m < 3; ++m) {
      const Vec2 a = normalised_or_nan(rig[pi], seen[f][pi].abc[static_cast<std::size_t>(m)]);
      const Vec2 b = normalised_or_nan(rig[pj], seen[f][pj].abc[static_cast<std::size_t>(m)]);
      if (!a.allFinite() || !b.allFinite()) continue;
      x1.push_back(a);
      x2.push_back(b);
    }
  }
  std::mt19937_64 rng(options.ransac.seed);
  const double f_pair = std::sqrt(rig[pi].intrinsics.fx * rig[pj].intrinsics.fx);
  const double threshold = options.ransac.threshold_px / f_pair;
  std::vector<int> all(x1.size());
  std::iota(all.begin(), all.end(), 0);
  std::vector<int> best_inliers;
  for (int trial = 0; trial < options.ransac.trials && x1.size() >= 8; ++trial) {
    std::vector<int> sample = all;
    for (int k = 0; k < 8; ++k) {
      std::uniform_int_distribution<std::size_t> pick(static_cast<std::size_t>(k),
                                                      sample.size() - 1);
      std::swap(sample[static_cast<std::size_t>(k)], sample[pick(rng)]);
    }
    sample.resize(8);
    const Mat3 E = essential_8point(x1, x2, sample);
    std::vector<int> inliers;
    for (int i : all)
      if (sampson(E, x1[static_cast<std::size_t>(i)], x2[static_cast<std::size_t>(i)]) <
          threshold * threshold)
        inliers.push_back(i);
    if (inliers.size() > best_inliers.size()) best_inliers = std::move(inliers);
  }
  if (best_inliers.size() < 12)
    return core::numerical_error(fmt::format(
        "cameras '{}' and '{}': no consistent epipolar geometry from their common wand frames",
        rig[pi].name, rig[pj].name));
  const Mat3 E = essential_8point(x1, x2, best_inliers);
  return pose_from_essential(E, x1, x2, best_inliers);
}

// The scale that makes the pair's median triangulated wand length (end to end) a + b.
core::Result<double> wand_scale(std::span<const Camera> rig, const WandSightings& seen,
                                CameraPair pair, const Wand& wand) {
  const std::size_t pi = pair.first;
  const std::size_t pj = pair.second;
  std::vector<double> lengths;
  for (std::size_t f = 0; f < seen.size(); ++f) {
    if (!seen[f][pi].found || !seen[f][pj].found) continue;
    Vec3 ends[2];
    bool ok = true;
    for (int e = 0; e < 2; ++e) {
      const std::size_t m = e == 0 ? 0 : 2;
      const Observation o[2] = {{static_cast<int>(pi), seen[f][pi].abc[m], 1.0},
                                {static_cast<int>(pj), seen[f][pj].abc[m], 1.0}};
      const TriangulatedPoint t = triangulate(rig, o, {.method = TriangulationMethod::kDlt});
      ok = ok && t.status == TriangulationStatus::kOk;
      ends[e] = t.point_in_world;
    }
    if (ok) lengths.push_back((ends[1] - ends[0]).norm());
  }
  if (lengths.empty()) return core::numerical_error("the first camera pair triangulates no wand");
  std::nth_element(lengths.begin(),
                   lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2),
                   lengths.end());
  return (wand.a + wand.b) / lengths[lengths.size() / 2];
}

// Camera c's wand markers against the points the placed cameras triangulate (DLT, 5 px).
std::vector<PointCorrespondence> resection_points(std::span<const Camera> rig,
                                                  const WandSightings& seen,
                                                  const std::vector<char>& placed, std::size_t c) {
  const std::size_t n_cameras = rig.size();
  std::vector<PointCorrespondence> points;
  for (const auto& row : seen) {
    if (!row[c].found) continue;
    for (std::size_t m = 0; m < 3; ++m) {
      std::vector<Observation> obs;
      for (std::size_t k = 0; k < n_cameras; ++k)
        if (placed[k] && row[k].found) obs.push_back({static_cast<int>(k), row[k].abc[m], 1.0});
      if (obs.size() < 2) continue;
      const TriangulatedPoint t =
          triangulate(rig, obs, {.method = TriangulationMethod::kDlt, .max_reprojection_px = 5.0});
      if (t.status == TriangulationStatus::kOk) points.push_back({t.point_in_world, row[c].abc[m]});
    }
  }
  return points;
}

}  // namespace

core::Result<CameraPair> initialise_pair(std::span<Camera> rig, const WandSightings& seen,
                                         const Wand& wand, const WandOptions& options) {
  auto pair = best_connected_pair(seen, rig.size());
  if (!pair) return pair.error();
  auto second_from_first = relative_pose(rig, seen, *pair, options);
  if (!second_from_first) return second_from_first.error();
  rig[pair->first].cam_from_world = {};
  rig[pair->second].cam_from_world = *second_from_first;
  auto scale = wand_scale(rig, seen, *pair, wand);
  if (!scale) return scale.error();
  rig[pair->second].cam_from_world.translation *= *scale;
  return *pair;
}

core::Result<void> add_cameras_by_resection(std::span<Camera> rig, const WandSightings& seen,
                                            CameraPair pair) {
  const std::size_t n_cameras = rig.size();
  std::vector<char> placed(n_cameras, 0);
  placed[pair.first] = placed[pair.second] = 1;
  for (std::size_t round = 2; round < n_cameras; ++round) {
    std::size_t best_camera = n_cameras;
    std::vector<PointCorrespondence> best_points;
    for (std::size_t c = 0; c < n_cameras; ++c) {
      if (placed[c]) continue;
      std::vector<PointCorrespondence> points = resection_points(rig, seen, placed, c);
      if (points.size() > best_points.size()) {
        best_points = std::move(points);
        best_camera = c;
      }
    }
    if (best_camera == n_cameras || best_points.size() < 12) {
      std::string missing;
      for (std::size_t c = 0; c < n_cameras; ++c)
        if (!placed[c]) missing += (missing.empty() ? "'" : ", '") + rig[c].name + "'";
      return core::numerical_error(
          fmt::format("camera {} never sees the wand together with two placed cameras", missing));
    }
    auto pose = resect(rig[best_camera], best_points);
    if (!pose) {
      core::Error e = pose.error();
      e.message = fmt::format("camera '{}': {}", rig[best_camera].name, e.message);
      return e;
    }
    rig[best_camera].cam_from_world = *pose;
    placed[best_camera] = 1;
  }
  return core::ok();
}

}  // namespace kinema::mocap::detail
