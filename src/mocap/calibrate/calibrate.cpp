#include "kinema/mocap/calibrate/calibrate.hpp"

#include <fmt/format.h>

#include <cmath>
#include <vector>

#include <Eigen/Dense>

#include "blocks.hpp"
#include "refinement.hpp"

namespace kinema::mocap {

using detail::apply_flags_to_initial;
using detail::Blocks;
using detail::camera_from_blocks;
using detail::check_size;
using detail::errors_px;
using detail::nearest_rotation;
using detail::normalising_similarity;
using detail::pose_block;
using detail::pose_from_block;
using detail::refine;
using detail::rms_of;
using math::Mat3;
using math::Vec2;
using math::Vec3;
using Mat34 = Eigen::Matrix<double, 3, 4>;

core::Result<void> CalibrationOptions::validate() const {
  if (max_iterations < 1)
    return core::invalid_argument(
        fmt::format("calibration options: max_iterations {} must be ≥ 1", max_iterations));
  if (!use_initial) return core::ok();
  // The initial camera's image size is not used (the calibration's is): only its lens counts.
  Camera c = initial;
  if (c.width <= 0) c.width = 1;
  if (c.height <= 0) c.height = 1;
  if (auto v = c.validate(); !v) return v.error();
  if (!std::holds_alternative<BrownConrady>(c.distortion))
    return core::invalid_argument("calibration estimates Brown–Conrady lenses only");
  return core::ok();
}

core::Result<Mat34> projection_dlt(std::span<const PointCorrespondence> points) {
  if (points.size() < 6)
    return core::invalid_argument(
        fmt::format("the DLT needs at least 6 points, got {}", points.size()));
  std::vector<Vec3> world;
  std::vector<Vec2> image;
  for (const auto& c : points) {
    if (!c.point_in_world.allFinite() || !c.pixel.allFinite())
      return core::invalid_argument("a correspondence is not finite");
    world.push_back(c.point_in_world);
    image.push_back(c.pixel);
  }
  // Coplanar (or collinear) points leave the DLT a family of solutions.
  Vec3 centroid = Vec3::Zero();
  for (const auto& p : world) centroid += p;
  centroid /= static_cast<double>(world.size());
  Mat3 scatter = Mat3::Zero();
  for (const auto& p : world) scatter += (p - centroid) * (p - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> spread(scatter);
  if (!(spread.eigenvalues()(0) > 1e-12 * spread.eigenvalues()(2)))
    return core::numerical_error(
        "the known points are coplanar (or collinear): the DLT needs points spanning 3-D — use "
        "planar calibration");
  const Eigen::Matrix4d T3 = normalising_similarity<3>(world);
  const Mat3 T2 = normalising_similarity<2>(image);
  Eigen::MatrixXd A(2 * points.size(), 12);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector4d X = T3 * world[i].homogeneous();
    const Vec3 x = T2 * image[i].homogeneous();
    const auto r = static_cast<Eigen::Index>(2 * i);
    A.row(r) << X.transpose() * x.z(), Eigen::RowVector4d::Zero(), -x.x() * X.transpose();
    A.row(r + 1) << Eigen::RowVector4d::Zero(), X.transpose() * x.z(), -x.y() * X.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd p = svd.matrixV().col(11);
  Mat34 Pn;
  Pn << p.segment<4>(0).transpose(), p.segment<4>(4).transpose(), p.segment<4>(8).transpose();
  Mat34 P = T2.inverse() * Pn * T3;
  if (!P.allFinite() || P.norm() == 0.0)
    return core::numerical_error("the DLT produced no finite projection matrix");
  P /= P.norm();
  if (P.leftCols<3>().determinant() < 0.0) P = -P;
  return P;
}

core::Result<DecomposedProjection> decompose_projection(const Mat34& projection) {
  const Mat3 M = projection.leftCols<3>();
  if (!M.allFinite() || !(std::abs(M.determinant()) > 1e-300))
    return core::numerical_error("the projection matrix's 3 × 3 block is singular");
  // RQ from QR: with J the row reversal, (J M)ᵀ = Q' R' gives M = (J R'ᵀ J)(J Q'ᵀ).
  Mat3 J = Mat3::Zero();
  J(0, 2) = J(1, 1) = J(2, 0) = 1.0;
  const Eigen::HouseholderQR<Mat3> qr((J * M).transpose());
  const Mat3 Qp = qr.householderQ();
  const Mat3 Rp = qr.matrixQR().triangularView<Eigen::Upper>();
  Mat3 K = J * Rp.transpose() * J;
  Mat3 R = J * Qp.transpose();
  for (int i = 0; i < 3; ++i) {
    if (K(i, i) < 0.0) {
      K.col(i) *= -1.0;
      R.row(i) *= -1.0;
    }
  }
  double sign = 1.0;
  if (R.determinant() < 0.0) {  // P was given with the opposite overall sign
    R = -R;
    sign = -1.0;
  }
  const Vec3 t = K.inverse() * (sign * projection.col(3));
  const double scale = K(2, 2);
  K /= scale;
  DecomposedProjection out;
  out.intrinsics = {.fx = K(0, 0), .fy = K(1, 1), .cx = K(0, 2), .cy = K(1, 2), .skew = K(0, 1)};
  out.cam_from_world = {math::Quat(nearest_rotation(R)).normalized(), t};
  if (!out.cam_from_world.translation.allFinite())
    return core::numerical_error("the projection matrix does not decompose");
  return out;
}

core::Result<PointCalibration> calibrate_from_points(std::span<const PointCorrespondence> points,
                                                     int width, int height,
                                                     const CalibrationOptions& options,
                                                     std::string name) {
  KINEMA_TRY(check_size(width, height));
  KINEMA_TRY(options.validate());
  auto P = projection_dlt(points);
  if (!P) return P.error();
  auto decomposed = decompose_projection(*P);
  if (!decomposed) return decomposed.error();

  PointCalibration out;
  {
    Camera linear;
    linear.width = width;
    linear.height = height;
    linear.intrinsics = decomposed->intrinsics;
    linear.cam_from_world = decomposed->cam_from_world;
    out.initial_rms_px = rms_of(errors_px(linear, points));
  }
  for (const auto& c : points)
    if (!(decomposed->cam_from_world.apply(c.point_in_world).z() > 0.0))
      return core::numerical_error(
          "a known point lies behind the camera the DLT found: check the correspondences");

  Blocks blocks;
  const Intrinsics& k = decomposed->intrinsics;
  blocks.intrinsics = {k.fx, k.fy, k.cx, k.cy, k.skew};
  const double aspect = apply_flags_to_initial(blocks, options, width, height);
  blocks.poses = {pose_block(decomposed->cam_from_world)};
  const std::vector<std::vector<PointCorrespondence>> views = {{points.begin(), points.end()}};
  auto refined = refine(blocks, views, options.flags, aspect, options.max_iterations);
  if (!refined) return refined.error();

  out.camera = camera_from_blocks(blocks, aspect, width, height, std::move(name));
  out.camera.cam_from_world = pose_from_block(blocks.poses[0]);
  if (auto v = out.camera.validate(); !v)
    return core::numerical_error(
        fmt::format("the refined camera is not valid: {}", v.error().message));
  out.error_px = errors_px(out.camera, points);
  out.rms_px = rms_of(out.error_px);
  out.sigmas = refined->sigmas;
  const auto& ps = refined->pose_sigmas[0];
  out.sigma_rotation_rad = std::sqrt((ps[0] * ps[0] + ps[1] * ps[1] + ps[2] * ps[2]) / 3.0);
  out.sigma_translation_m = std::sqrt((ps[3] * ps[3] + ps[4] * ps[4] + ps[5] * ps[5]) / 3.0);
  out.iterations = refined->iterations;
  out.converged = refined->converged;
  return out;
}

}  // namespace kinema::mocap
