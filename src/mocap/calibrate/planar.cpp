// Planar calibration (Zhang's method): per-view homographies, the closed-form intrinsics from the
// image of the absolute conic (or OpenCV's focal-only start), each view's pose from its
// homography, then the joint refinement of refinement.hpp.
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/Dense>

#include "blocks.hpp"
#include "refinement.hpp"

#include "kinema/mocap/calibrate/calibrate.hpp"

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

core::Result<Mat3> planar_homography(std::span<const Vec3> points_in_board,
                                     std::span<const Vec2> pixels) {
  if (points_in_board.size() != pixels.size())
    return core::invalid_argument("a view needs one pixel per board point");
  if (points_in_board.size() < 4)
    return core::invalid_argument(
        fmt::format("a homography needs at least 4 points, got {}", points_in_board.size()));
  std::vector<Vec2> board;
  std::vector<Vec2> image(pixels.begin(), pixels.end());
  for (std::size_t i = 0; i < points_in_board.size(); ++i) {
    const Vec3& p = points_in_board[i];
    if (!p.allFinite() || !pixels[i].allFinite())
      return core::invalid_argument("a board point or pixel is not finite");
    if (std::abs(p.z()) > 1e-9)
      return core::invalid_argument(
          "planar calibration needs board points with z = 0 (the board frame)");
    board.push_back(p.head<2>());
  }
  const Mat3 Tb = normalising_similarity<2>(board);
  const Mat3 Ti = normalising_similarity<2>(image);
  Eigen::MatrixXd A(2 * board.size(), 9);
  for (std::size_t i = 0; i < board.size(); ++i) {
    const Vec3 X = Tb * board[i].homogeneous();
    const Vec3 x = Ti * image[i].homogeneous();
    const auto r = static_cast<Eigen::Index>(2 * i);
    A.row(r) << X.transpose() * x.z(), Eigen::RowVector3d::Zero(), -x.x() * X.transpose();
    A.row(r + 1) << Eigen::RowVector3d::Zero(), X.transpose() * x.z(), -x.y() * X.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const auto& s = svd.singularValues();
  if (!(s(7) > 1e-10 * s(0)))
    return core::numerical_error("the view's points are collinear: no homography");
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Mat3 Hn;
  Hn << h.segment<3>(0).transpose(), h.segment<3>(3).transpose(), h.segment<3>(6).transpose();
  Mat3 H = Ti.inverse() * Hn * Tb;
  if (!H.allFinite() || std::abs(H(2, 2)) < 1e-300)
    return core::numerical_error("the view's homography is degenerate");
  H /= H(2, 2);
  // Gauss–Newton on the pixel error over the 8 entries other than H(2,2) = 1.
  for (int iteration = 0; iteration < 10; ++iteration) {
    Eigen::Matrix<double, 8, 8> JtJ = Eigen::Matrix<double, 8, 8>::Zero();
    Eigen::Matrix<double, 8, 1> Jte = Eigen::Matrix<double, 8, 1>::Zero();
    for (std::size_t i = 0; i < board.size(); ++i) {
      const Vec3 X = board[i].homogeneous();
      const Vec3 q = H * X;
      if (std::abs(q.z()) < 1e-12)
        return core::numerical_error("a board point maps to infinity: the view is degenerate");
      const double w = 1.0 / q.z();
      const Vec2 e(q.x() * w - image[i].x(), q.y() * w - image[i].y());
      Eigen::Matrix<double, 2, 8> J = Eigen::Matrix<double, 2, 8>::Zero();
      J.block<1, 3>(0, 0) = X.transpose() * w;
      J.block<1, 3>(1, 3) = X.transpose() * w;
      J.block<1, 2>(0, 6) = -q.x() * w * w * X.head<2>().transpose();
      J.block<1, 2>(1, 6) = -q.y() * w * w * X.head<2>().transpose();
      JtJ += J.transpose() * J;
      Jte += J.transpose() * e;
    }
    const Eigen::Matrix<double, 8, 1> step = JtJ.ldlt().solve(-Jte);
    if (!step.allFinite()) break;
    for (int k = 0; k < 8; ++k) H(k / 3, k % 3) += step(k);
    if (step.norm() < 1e-14 * H.norm()) break;
  }
  return H;
}

namespace {

// Each view's homography (planar_homography), a failure naming its view.
core::Result<std::vector<Mat3>> homographies_of(std::span<const PlanarView> views) {
  std::vector<Mat3> homographies;
  for (std::size_t v = 0; v < views.size(); ++v) {
    auto H = planar_homography(views[v].points_in_board, views[v].pixels);
    if (!H) {
      core::Error e = H.error();
      e.message = fmt::format("view {}: {}", v, e.message);
      return e;
    }
    homographies.push_back(*H);
  }
  return homographies;
}

// One row of Zhang's constraint matrix: v_ij of the homography's columns i and j.
Eigen::Matrix<double, 1, 6> v_row(const Mat3& H, int i, int j) {
  const Vec3 a = H.col(i);
  const Vec3 b = H.col(j);
  Eigen::Matrix<double, 1, 6> r;
  r << a.x() * b.x(), a.x() * b.y() + a.y() * b.x(), a.y() * b.y(), a.z() * b.x() + a.x() * b.z(),
      a.z() * b.y() + a.y() * b.z(), a.z() * b.z();
  return r;
}

// Zhang's closed form for [fx fy cx cy skew] from the image of the absolute conic B = K⁻ᵀ K⁻¹
// (Zhang 2000, appendix B), zero skew imposed by a heavily weighted row B12 = 0. Nothing when B is
// not positive definite or the principal point lands implausibly far outside the image.
std::optional<std::array<double, 5>> zhang_intrinsics(std::span<const Mat3> homographies, int width,
                                                      int height) {
  Eigen::MatrixXd V(2 * homographies.size() + 1, 6);
  for (std::size_t i = 0; i < homographies.size(); ++i) {
    V.row(static_cast<Eigen::Index>(2 * i)) = v_row(homographies[i], 0, 1);
    V.row(static_cast<Eigen::Index>(2 * i + 1)) =
        v_row(homographies[i], 0, 0) - v_row(homographies[i], 1, 1);
  }
  // B12 = 0 (zero skew), weighted far above the constraints. The weight is taken from the
  // constraint rows alone: the last row is not yet written (it was read uninitialised before).
  const double weight = 1e3 * V.topRows(V.rows() - 1).norm();
  V.row(V.rows() - 1) << 0, weight, 0, 0, 0, 0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(V, Eigen::ComputeFullV);
  Eigen::Matrix<double, 6, 1> b = svd.matrixV().col(5);
  if (b(0) < 0.0) b = -b;
  const double B11 = b(0), B12 = b(1), B22 = b(2), B13 = b(3), B23 = b(4), B33 = b(5);
  const double den = B11 * B22 - B12 * B12;
  if (!(den > 0.0 && B11 > 0.0)) return std::nullopt;
  const double v0 = (B12 * B13 - B11 * B23) / den;
  const double lambda = B33 - (B13 * B13 + v0 * (B12 * B13 - B11 * B23)) / B11;
  const double alpha2 = lambda / B11;
  const double beta2 = lambda * B11 / den;
  if (!(alpha2 > 0.0 && beta2 > 0.0)) return std::nullopt;
  const double alpha = std::sqrt(alpha2);
  const double beta = std::sqrt(beta2);
  const double gamma = -B12 * alpha2 * beta / lambda;
  const double u0 = gamma * v0 / beta - B13 * alpha2 / lambda;
  const bool plausible = std::isfinite(alpha) && std::isfinite(beta) && std::isfinite(u0) &&
                         std::isfinite(v0) && u0 > -width && u0 < 2.0 * width && v0 > -height &&
                         v0 < 2.0 * height;
  if (!plausible) return std::nullopt;
  return std::array<double, 5>{alpha, beta, u0, v0, 0.0};
}

// OpenCV's start: the focal lengths alone (equal with the aspect held) by linear least squares
// on the orthogonality and equal-norm constraints, the principal point at the image centre.
core::Result<std::array<double, 5>> focal_only_intrinsics(std::span<const Mat3> homographies,
                                                          int width, int height,
                                                          bool fix_aspect_ratio) {
  const double cx = 0.5 * (width - 1);
  const double cy = 0.5 * (height - 1);
  Mat3 shift = Mat3::Identity();
  shift(0, 2) = -cx;
  shift(1, 2) = -cy;
  Eigen::MatrixXd A(2 * homographies.size(), 2);
  Eigen::VectorXd rhs(2 * homographies.size());
  for (std::size_t i = 0; i < homographies.size(); ++i) {
    const Mat3 H = shift * homographies[i];
    const Vec3 h1 = H.col(0);
    const Vec3 h2 = H.col(1);
    const auto r = static_cast<Eigen::Index>(2 * i);
    A.row(r) << h1.x() * h2.x(), h1.y() * h2.y();
    rhs(r) = -h1.z() * h2.z();
    A.row(r + 1) << h1.x() * h1.x() - h2.x() * h2.x(), h1.y() * h1.y() - h2.y() * h2.y();
    rhs(r + 1) = -(h1.z() * h1.z() - h2.z() * h2.z());
  }
  Eigen::Vector2d ab;
  if (fix_aspect_ratio) {
    const Eigen::VectorXd a = A.col(0) + A.col(1);
    const double x = a.dot(rhs) / a.squaredNorm();
    ab = Eigen::Vector2d(x, x);
  } else {
    ab = A.colPivHouseholderQr().solve(rhs);
  }
  if (!(ab.x() > 0.0) || !(ab.y() > 0.0))
    return core::numerical_error(
        "the views do not determine the focal length (boards parallel to the image?): add tilted "
        "views");
  return std::array<double, 5>{1.0 / std::sqrt(ab.x()), 1.0 / std::sqrt(ab.y()), cx, cy, 0.0};
}

// Each view's pose from its homography, [r1 r2 t] ~ K⁻¹ H (the board in front of the camera),
// appended to blocks.poses; returns each view's correspondences.
core::Result<std::vector<std::vector<PointCorrespondence>>> poses_from_homographies(
    Blocks& blocks, double aspect, std::span<const Mat3> homographies,
    std::span<const PlanarView> views) {
  Mat3 K;
  K << blocks.intrinsics[0], blocks.intrinsics[4], blocks.intrinsics[2], 0.0,
      aspect > 0.0 ? blocks.intrinsics[0] / aspect : blocks.intrinsics[1], blocks.intrinsics[3],
      0.0, 0.0, 1.0;
  const Mat3 K_inv = K.inverse();
  std::vector<std::vector<PointCorrespondence>> correspondences(views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    const Mat3 M = K_inv * homographies[v];
    const double n1 = M.col(0).norm();
    if (!(n1 > 0.0))
      return core::numerical_error(fmt::format("view {}: the board is seen edge-on", v));
    double scale = 1.0 / n1;
    if (M(2, 2) * scale < 0.0) scale = -scale;  // the board in front of the camera
    Mat3 R;
    R.col(0) = M.col(0) * scale;
    R.col(1) = M.col(1) * scale;
    R.col(2) = R.col(0).cross(R.col(1));
    const math::RigidTransform pose{math::Quat(nearest_rotation(R)).normalized(),
                                    Vec3(M.col(2) * scale)};
    blocks.poses.push_back(pose_block(pose));
    for (std::size_t i = 0; i < views[v].pixels.size(); ++i)
      correspondences[v].push_back({views[v].points_in_board[i], views[v].pixels[i]});
  }
  return correspondences;
}

}  // namespace

core::Result<PlanarCalibration> calibrate_planar(std::span<const PlanarView> views, int width,
                                                 int height, const CalibrationOptions& options,
                                                 std::string name) {
  KINEMA_TRY(check_size(width, height));
  KINEMA_TRY(options.validate());
  if (views.size() < 2)
    return core::invalid_argument(
        fmt::format("planar calibration needs at least 2 views, got {}", views.size()));
  auto homographies = homographies_of(views);
  if (!homographies) return homographies.error();
  const IntrinsicFlags& flags = options.flags;

  // Initial intrinsics: the initial camera's, or Zhang's closed form (zero skew imposed) when
  // the principal point is free, else — or when it fails — focal lengths alone with the
  // principal point at the image centre (OpenCV's start).
  Blocks blocks;
  std::optional<std::array<double, 5>> closed_form;
  if (!options.use_initial && !flags.fix_principal_point && views.size() >= 3)
    closed_form = zhang_intrinsics(*homographies, width, height);
  if (closed_form) {
    blocks.intrinsics = *closed_form;
  } else if (!options.use_initial) {
    auto focal = focal_only_intrinsics(*homographies, width, height, flags.fix_aspect_ratio);
    if (!focal) return focal.error();
    blocks.intrinsics = *focal;
  }
  const double aspect = apply_flags_to_initial(blocks, options, width, height);
  auto correspondences = poses_from_homographies(blocks, aspect, *homographies, views);
  if (!correspondences) return correspondences.error();
  auto refined = refine(blocks, *correspondences, flags, aspect, options.max_iterations);
  if (!refined) return refined.error();

  PlanarCalibration out;
  out.camera = camera_from_blocks(blocks, aspect, width, height, std::move(name));
  if (auto v = out.camera.validate(); !v)
    return core::numerical_error(
        fmt::format("the refined camera is not valid: {}", v.error().message));
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    Camera at_view = out.camera;
    at_view.cam_from_world = pose_from_block(blocks.poses[v]);
    out.cam_from_board.push_back(at_view.cam_from_world);
    const auto e = errors_px(at_view, (*correspondences)[v]);
    out.view_rms_px.push_back(rms_of(e));
    for (double x : e) sum += x * x;
    n += e.size();
  }
  out.rms_px = std::sqrt(sum / static_cast<double>(n));
  out.sigmas = refined->sigmas;
  out.iterations = refined->iterations;
  out.converged = refined->converged;
  return out;
}

}  // namespace kinema::mocap
