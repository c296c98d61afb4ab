#include "kinema/mocap/calibrate/calibrate.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include <Eigen/Dense>

#include "blocks.hpp"
#include "reprojection_cost.hpp"

#include "kinema/math/axis_angle.hpp"

namespace kinema::mocap {
namespace {

using core::ErrorCode;
using math::Mat3;
using math::Vec2;
using math::Vec3;
using Mat34 = Eigen::Matrix<double, 3, 4>;

core::Error numerical(std::string message) {
  return core::make_error(ErrorCode::kNumerical, std::move(message));
}
core::Error invalid(std::string message) {
  return core::make_error(ErrorCode::kInvalidArgument, std::move(message));
}

// Hartley's normalisation: a similarity taking the points' centroid to the origin and their mean
// distance from it to sqrt(dimension).
template <int N>
Eigen::Matrix<double, N + 1, N + 1> normalising_similarity(
    const std::vector<Eigen::Matrix<double, N, 1>>& points) {
  Eigen::Matrix<double, N, 1> centroid = Eigen::Matrix<double, N, 1>::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  double mean_distance = 0.0;
  for (const auto& p : points) mean_distance += (p - centroid).norm();
  mean_distance /= static_cast<double>(points.size());
  const double s = mean_distance > 0.0 ? std::sqrt(static_cast<double>(N)) / mean_distance : 1.0;
  Eigen::Matrix<double, N + 1, N + 1> T = Eigen::Matrix<double, N + 1, N + 1>::Identity();
  T.template topLeftCorner<N, N>() *= s;
  T.template topRightCorner<N, 1>() = -s * centroid;
  return T;
}

// ---------------------------------------------------------------- refinement (Ceres)

struct Blocks {
  std::array<double, 5> intrinsics{};  // fx fy cx cy skew
  std::array<double, 5> distortion{};  // k1 k2 p1 p2 k3
  std::vector<std::array<double, 6>> poses;
};

using detail::nearest_rotation;
using detail::pose_block;
using detail::pose_from_block;

struct Refined {
  double rms = 0.0;
  IntrinsicSigmas sigmas{};
  std::vector<std::array<double, 6>> pose_sigmas;
  int iterations = 0;
  bool converged = false;
};

// Refines `blocks` over the views' correspondences (view v uses poses[v]); fills sigmas.
core::Result<Refined> refine(Blocks& blocks,
                             const std::vector<std::vector<PointCorrespondence>>& views,
                             const IntrinsicFlags& flags, double aspect, int max_iterations) {
  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  std::size_t residuals = 0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    for (const PointCorrespondence& c : views[v]) {
      auto* cost = new ceres::AutoDiffCostFunction<detail::ReprojectionCost, 2, 5, 5, 6>(
          new detail::ReprojectionCost(c.point_in_world, c.pixel, aspect));
      problem.AddResidualBlock(cost, nullptr, blocks.intrinsics.data(), blocks.distortion.data(),
                               blocks.poses[v].data());
      residuals += 2;
    }
  }
  const std::vector<int> fixed_intrinsics = detail::fixed_intrinsics(flags, aspect > 0.0);
  const std::vector<int> fixed_distortion = detail::fixed_distortion(flags);
  if (!fixed_intrinsics.empty())
    problem.SetManifold(blocks.intrinsics.data(), new ceres::SubsetManifold(5, fixed_intrinsics));
  if (fixed_distortion.size() == 5)
    problem.SetParameterBlockConstant(blocks.distortion.data());
  else if (!fixed_distortion.empty())
    problem.SetManifold(blocks.distortion.data(), new ceres::SubsetManifold(5, fixed_distortion));
  const std::size_t free_parameters =
      (5 - fixed_intrinsics.size()) + (5 - fixed_distortion.size()) + 6 * views.size();
  if (residuals < free_parameters)
    return invalid(
        fmt::format("{} pixel coordinates cannot fix {} free parameters: give more points",
                    residuals, free_parameters));

  ceres::Solver::Options options;
  options.linear_solver_type = views.size() > 1 ? ceres::DENSE_SCHUR : ceres::DENSE_QR;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-15;
  options.gradient_tolerance = 1e-15;
  options.parameter_tolerance = 1e-15;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable())
    return numerical(fmt::format("the calibration refinement failed: {}", summary.message));
  for (double v : blocks.intrinsics)
    if (!std::isfinite(v))
      return numerical("the calibration refinement diverged (non-finite intrinsics)");

  Refined out;
  const double sum_squares = 2.0 * summary.final_cost;
  out.rms = std::sqrt(sum_squares / static_cast<double>(residuals / 2));
  out.iterations = static_cast<int>(summary.iterations.size());
  out.converged = summary.termination_type == ceres::CONVERGENCE;

  // Standard deviations: σ² (JᵀJ)⁻¹, σ² = Σ‖e‖² / (2n − parameters) (OpenCV's definition).
  const double dof = static_cast<double>(residuals) - static_cast<double>(free_parameters);
  const double sigma2 = dof > 0.0 ? sum_squares / dof : 0.0;
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.null_space_rank =
      -1;  // pseudo-inverse: weakly constrained directions stay finite
  covariance_options.num_threads = 1;
  ceres::Covariance covariance(covariance_options);
  std::vector<std::pair<const double*, const double*>> wanted = {
      {blocks.intrinsics.data(), blocks.intrinsics.data()}};
  const bool distortion_free = fixed_distortion.size() < 5;
  if (distortion_free) wanted.emplace_back(blocks.distortion.data(), blocks.distortion.data());
  for (auto& p : blocks.poses) wanted.emplace_back(p.data(), p.data());
  if (covariance.Compute(wanted, &problem)) {
    double ci[25];
    covariance.GetCovarianceBlock(blocks.intrinsics.data(), blocks.intrinsics.data(), ci);
    const auto sd = [&](const double* c, int n, int i) {
      return std::sqrt(std::max(0.0, sigma2 * c[i * n + i]));
    };
    out.sigmas.fx = sd(ci, 5, 0);
    out.sigmas.fy = aspect > 0.0 ? out.sigmas.fx / aspect : sd(ci, 5, 1);
    out.sigmas.cx = sd(ci, 5, 2);
    out.sigmas.cy = sd(ci, 5, 3);
    out.sigmas.skew = sd(ci, 5, 4);
    if (distortion_free) {
      double cd[25];
      covariance.GetCovarianceBlock(blocks.distortion.data(), blocks.distortion.data(), cd);
      out.sigmas.k1 = sd(cd, 5, 0);
      out.sigmas.k2 = sd(cd, 5, 1);
      out.sigmas.p1 = sd(cd, 5, 2);
      out.sigmas.p2 = sd(cd, 5, 3);
      out.sigmas.k3 = sd(cd, 5, 4);
    }
    for (auto& p : blocks.poses) {
      double cp[36];
      covariance.GetCovarianceBlock(p.data(), p.data(), cp);
      std::array<double, 6> s{};
      for (int i = 0; i < 6; ++i) s[static_cast<std::size_t>(i)] = sd(cp, 6, i);
      out.pose_sigmas.push_back(s);
    }
  } else {
    out.pose_sigmas.assign(blocks.poses.size(), std::array<double, 6>{});
  }
  return out;
}

Camera camera_from_blocks(const Blocks& b, double aspect, int width, int height, std::string name) {
  Camera c;
  c.name = std::move(name);
  c.width = width;
  c.height = height;
  const double fy = aspect > 0.0 ? b.intrinsics[0] / aspect : b.intrinsics[1];
  c.intrinsics = {.fx = b.intrinsics[0],
                  .fy = fy,
                  .cx = b.intrinsics[2],
                  .cy = b.intrinsics[3],
                  .skew = b.intrinsics[4]};
  c.distortion = BrownConrady{.k1 = b.distortion[0],
                              .k2 = b.distortion[1],
                              .p1 = b.distortion[2],
                              .p2 = b.distortion[3],
                              .k3 = b.distortion[4]};
  return c;
}

// Initial intrinsics/distortion blocks and the aspect ratio to hold (0: free), from the options.
void apply_flags_to_initial(Blocks& b, const CalibrationOptions& options, int width, int height,
                            double* aspect) {
  const IntrinsicFlags& f = options.flags;
  if (options.use_initial) {
    const Intrinsics& k = options.initial.intrinsics;
    b.intrinsics = {k.fx, k.fy, k.cx, k.cy, k.skew};
    if (const auto* d = std::get_if<BrownConrady>(&options.initial.distortion))
      b.distortion = {d->k1, d->k2, d->p1, d->p2, d->k3};
  }
  *aspect = 0.0;
  if (f.fix_aspect_ratio) {
    if (options.use_initial) {
      *aspect = options.initial.intrinsics.fx / options.initial.intrinsics.fy;
    } else {
      const double mean = 0.5 * (b.intrinsics[0] + b.intrinsics[1]);
      b.intrinsics[0] = b.intrinsics[1] = mean;
      *aspect = 1.0;
    }
  }
  if (f.fix_principal_point && !options.use_initial) {
    b.intrinsics[2] = 0.5 * (width - 1);
    b.intrinsics[3] = 0.5 * (height - 1);
  }
  if (!f.estimate_skew) b.intrinsics[4] = 0.0;
  if (f.zero_tangential) b.distortion[2] = b.distortion[3] = 0.0;
  if (!options.use_initial) {
    if (f.fix_k1) b.distortion[0] = 0.0;
    if (f.fix_k2) b.distortion[1] = 0.0;
    if (f.fix_k3) b.distortion[4] = 0.0;
  }
}

core::Result<void> check_size(int width, int height) {
  if (width <= 0 || height <= 0)
    return invalid(fmt::format("the image size {}x{} is not positive", width, height));
  return core::ok();
}

core::Result<void> check_initial(const CalibrationOptions& options) {
  if (options.max_iterations < 1) return invalid("max_iterations must be at least 1");
  if (!options.use_initial) return core::ok();
  Camera c = options.initial;
  if (c.width <= 0) c.width = 1;
  if (c.height <= 0) c.height = 1;
  if (auto v = c.validate(); !v) return v.error();
  if (!std::holds_alternative<BrownConrady>(c.distortion))
    return invalid("calibration estimates Brown–Conrady lenses only");
  return core::ok();
}

std::vector<double> errors_px(const Camera& camera, std::span<const PointCorrespondence> points) {
  std::vector<double> out;
  out.reserve(points.size());
  for (const auto& c : points)
    out.push_back((project(camera, c.point_in_world).pixel - c.pixel).norm());
  return out;
}

double rms_of(const std::vector<double>& e) {
  double s = 0.0;
  for (double x : e) s += x * x;
  return e.empty() ? 0.0 : std::sqrt(s / static_cast<double>(e.size()));
}

}  // namespace

// ---------------------------------------------------------------- known points

core::Result<Mat34> projection_dlt(std::span<const PointCorrespondence> points) {
  if (points.size() < 6)
    return invalid(fmt::format("the DLT needs at least 6 points, got {}", points.size()));
  std::vector<Vec3> world;
  std::vector<Vec2> image;
  for (const auto& c : points) {
    if (!c.point_in_world.allFinite() || !c.pixel.allFinite())
      return invalid("a correspondence is not finite");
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
    return numerical(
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
    return numerical("the DLT produced no finite projection matrix");
  P /= P.norm();
  if (P.leftCols<3>().determinant() < 0.0) P = -P;
  return P;
}

core::Result<DecomposedProjection> decompose_projection(const Mat34& projection) {
  const Mat3 M = projection.leftCols<3>();
  if (!M.allFinite() || !(std::abs(M.determinant()) > 1e-300))
    return numerical("the projection matrix's 3 × 3 block is singular");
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
    return numerical("the projection matrix does not decompose");
  return out;
}

core::Result<PointCalibration> calibrate_from_points(std::span<const PointCorrespondence> points,
                                                     int width, int height,
                                                     const CalibrationOptions& options,
                                                     std::string name) {
  if (auto s = check_size(width, height); !s) return s.error();
  if (auto s = check_initial(options); !s) return s.error();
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
      return numerical(
          "a known point lies behind the camera the DLT found: check the correspondences");

  Blocks blocks;
  const Intrinsics& k = decomposed->intrinsics;
  blocks.intrinsics = {k.fx, k.fy, k.cx, k.cy, k.skew};
  double aspect = 0.0;
  apply_flags_to_initial(blocks, options, width, height, &aspect);
  blocks.poses = {pose_block(decomposed->cam_from_world)};
  const std::vector<std::vector<PointCorrespondence>> views = {{points.begin(), points.end()}};
  auto refined = refine(blocks, views, options.flags, aspect, options.max_iterations);
  if (!refined) return refined.error();

  out.camera = camera_from_blocks(blocks, aspect, width, height, std::move(name));
  out.camera.cam_from_world = pose_from_block(blocks.poses[0]);
  if (auto v = out.camera.validate(); !v)
    return numerical(fmt::format("the refined camera is not valid: {}", v.error().message));
  out.error_px = errors_px(out.camera, points);
  out.rms_px = rms_of(out.error_px);
  out.sigmas = refined->sigmas;
  const auto& ps = refined->pose_sigmas[0];
  out.sigma_rotation = std::sqrt((ps[0] * ps[0] + ps[1] * ps[1] + ps[2] * ps[2]) / 3.0);
  out.sigma_translation = std::sqrt((ps[3] * ps[3] + ps[4] * ps[4] + ps[5] * ps[5]) / 3.0);
  out.iterations = refined->iterations;
  out.converged = refined->converged;
  return out;
}

// ---------------------------------------------------------------- planar (Zhang)

core::Result<Mat3> planar_homography(std::span<const Vec3> points_in_board,
                                     std::span<const Vec2> pixels) {
  if (points_in_board.size() != pixels.size())
    return invalid("a view needs one pixel per board point");
  if (points_in_board.size() < 4)
    return invalid(
        fmt::format("a homography needs at least 4 points, got {}", points_in_board.size()));
  std::vector<Vec2> board;
  std::vector<Vec2> image(pixels.begin(), pixels.end());
  for (std::size_t i = 0; i < points_in_board.size(); ++i) {
    const Vec3& p = points_in_board[i];
    if (!p.allFinite() || !pixels[i].allFinite())
      return invalid("a board point or pixel is not finite");
    if (std::abs(p.z()) > 1e-9)
      return invalid("planar calibration needs board points with z = 0 (the board frame)");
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
  if (!(s(7) > 1e-10 * s(0))) return numerical("the view's points are collinear: no homography");
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Mat3 Hn;
  Hn << h.segment<3>(0).transpose(), h.segment<3>(3).transpose(), h.segment<3>(6).transpose();
  Mat3 H = Ti.inverse() * Hn * Tb;
  if (!H.allFinite() || std::abs(H(2, 2)) < 1e-300)
    return numerical("the view's homography is degenerate");
  H /= H(2, 2);
  // Gauss–Newton on the pixel error over the 8 entries other than H(2,2) = 1.
  for (int iteration = 0; iteration < 10; ++iteration) {
    Eigen::Matrix<double, 8, 8> JtJ = Eigen::Matrix<double, 8, 8>::Zero();
    Eigen::Matrix<double, 8, 1> Jte = Eigen::Matrix<double, 8, 1>::Zero();
    for (std::size_t i = 0; i < board.size(); ++i) {
      const Vec3 X = board[i].homogeneous();
      const Vec3 q = H * X;
      if (std::abs(q.z()) < 1e-12)
        return numerical("a board point maps to infinity: the view is degenerate");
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

core::Result<PlanarCalibration> calibrate_planar(std::span<const PlanarView> views, int width,
                                                 int height, const CalibrationOptions& options,
                                                 std::string name) {
  if (auto s = check_size(width, height); !s) return s.error();
  if (auto s = check_initial(options); !s) return s.error();
  if (views.size() < 2)
    return invalid(fmt::format("planar calibration needs at least 2 views, got {}", views.size()));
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
  const IntrinsicFlags& flags = options.flags;

  // Initial intrinsics: Zhang's closed form (zero skew imposed) when the principal point is free,
  // else focal lengths alone with the principal point at the image centre (OpenCV's start).
  Blocks blocks;
  const auto v_row = [](const Mat3& H, int i, int j) {
    const Vec3 a = H.col(i);
    const Vec3 b = H.col(j);
    Eigen::Matrix<double, 1, 6> r;
    r << a.x() * b.x(), a.x() * b.y() + a.y() * b.x(), a.y() * b.y(), a.z() * b.x() + a.x() * b.z(),
        a.z() * b.y() + a.y() * b.z(), a.z() * b.z();
    return r;
  };
  bool have_intrinsics = false;
  if (options.use_initial) {
    have_intrinsics = true;
  } else if (!flags.fix_principal_point && views.size() >= 3) {
    Eigen::MatrixXd V(2 * homographies.size() + 1, 6);
    for (std::size_t i = 0; i < homographies.size(); ++i) {
      V.row(static_cast<Eigen::Index>(2 * i)) = v_row(homographies[i], 0, 1);
      V.row(static_cast<Eigen::Index>(2 * i + 1)) =
          v_row(homographies[i], 0, 0) - v_row(homographies[i], 1, 1);
    }
    V.row(V.rows() - 1) << 0, 1e3 * V.norm(), 0, 0, 0, 0;  // B12 = 0: zero skew
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(V, Eigen::ComputeFullV);
    Eigen::Matrix<double, 6, 1> b = svd.matrixV().col(5);
    if (b(0) < 0.0) b = -b;
    const double B11 = b(0), B12 = b(1), B22 = b(2), B13 = b(3), B23 = b(4), B33 = b(5);
    const double den = B11 * B22 - B12 * B12;
    if (den > 0.0 && B11 > 0.0) {
      const double v0 = (B12 * B13 - B11 * B23) / den;
      const double lambda = B33 - (B13 * B13 + v0 * (B12 * B13 - B11 * B23)) / B11;
      const double alpha2 = lambda / B11;
      const double beta2 = lambda * B11 / den;
      if (alpha2 > 0.0 && beta2 > 0.0) {
        const double alpha = std::sqrt(alpha2);
        const double beta = std::sqrt(beta2);
        const double gamma = -B12 * alpha2 * beta / lambda;
        const double u0 = gamma * v0 / beta - B13 * alpha2 / lambda;
        blocks.intrinsics = {alpha, beta, u0, v0, 0.0};
        have_intrinsics = std::isfinite(alpha) && std::isfinite(beta) && std::isfinite(u0) &&
                          std::isfinite(v0) && u0 > -width && u0 < 2.0 * width && v0 > -height &&
                          v0 < 2.0 * height;
      }
    }
  }
  if (!have_intrinsics) {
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
    if (flags.fix_aspect_ratio) {
      const Eigen::VectorXd a = A.col(0) + A.col(1);
      const double x = a.dot(rhs) / a.squaredNorm();
      ab = Eigen::Vector2d(x, x);
    } else {
      ab = A.colPivHouseholderQr().solve(rhs);
    }
    if (!(ab.x() > 0.0) || !(ab.y() > 0.0))
      return numerical(
          "the views do not determine the focal length (boards parallel to the image?): add tilted "
          "views");
    blocks.intrinsics = {1.0 / std::sqrt(ab.x()), 1.0 / std::sqrt(ab.y()), cx, cy, 0.0};
  }
  double aspect = 0.0;
  apply_flags_to_initial(blocks, options, width, height, &aspect);

  // Each view's pose from its homography: [r1 r2 t] ~ K⁻¹ H.
  Mat3 K;
  K << blocks.intrinsics[0], blocks.intrinsics[4], blocks.intrinsics[2], 0.0,
      aspect > 0.0 ? blocks.intrinsics[0] / aspect : blocks.intrinsics[1], blocks.intrinsics[3],
      0.0, 0.0, 1.0;
  const Mat3 K_inv = K.inverse();
  std::vector<std::vector<PointCorrespondence>> correspondences(views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    const Mat3 M = K_inv * homographies[v];
    const double n1 = M.col(0).norm();
    if (!(n1 > 0.0)) return numerical(fmt::format("view {}: the board is seen edge-on", v));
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
  auto refined = refine(blocks, correspondences, flags, aspect, options.max_iterations);
  if (!refined) return refined.error();

  PlanarCalibration out;
  out.camera = camera_from_blocks(blocks, aspect, width, height, std::move(name));
  if (auto v = out.camera.validate(); !v)
    return numerical(fmt::format("the refined camera is not valid: {}", v.error().message));
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    Camera at_view = out.camera;
    at_view.cam_from_world = pose_from_block(blocks.poses[v]);
    out.cam_from_board.push_back(at_view.cam_from_world);
    const auto e = errors_px(at_view, correspondences[v]);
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
