#include "refinement.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <utility>

#include "blocks.hpp"
#include "reprojection_cost.hpp"

namespace kinema::mocap::detail {

core::Result<Refined> refine(Blocks& blocks,
                             std::span<const std::vector<PointCorrespondence>> views,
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
    return core::invalid_argument(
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
    return core::numerical_error(
        fmt::format("the calibration refinement failed: {}", summary.message));
  for (double v : blocks.intrinsics)
    if (!std::isfinite(v))
      return core::numerical_error("the calibration refinement diverged (non-finite intrinsics)");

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

void set_lens_from_blocks(const std::array<double, 5>& intrinsics,
                          const std::array<double, 5>& distortion, double aspect, Camera& camera) {
  camera.intrinsics = {.fx = intrinsics[0],
                       .fy = aspect > 0.0 ? intrinsics[0] / aspect : intrinsics[1],
                       .cx = intrinsics[2],
                       .cy = intrinsics[3],
                       .skew = intrinsics[4]};
  camera.distortion = BrownConrady{.k1 = distortion[0],
                                   .k2 = distortion[1],
                                   .p1 = distortion[2],
                                   .p2 = distortion[3],
                                   .k3 = distortion[4]};
}

Camera camera_from_blocks(const Blocks& b, double aspect, int width, int height, std::string name) {
  Camera c;
  c.name = std::move(name);
  c.width = width;
  c.height = height;
  set_lens_from_blocks(b.intrinsics, b.distortion, aspect, c);
  return c;
}

double apply_flags_to_initial(Blocks& b, const CalibrationOptions& options, int width, int height) {
  const IntrinsicFlags& f = options.flags;
  if (options.use_initial) {
    const Intrinsics& k = options.initial.intrinsics;
    b.intrinsics = {k.fx, k.fy, k.cx, k.cy, k.skew};
    if (const auto* d = std::get_if<BrownConrady>(&options.initial.distortion))
      b.distortion = {d->k1, d->k2, d->p1, d->p2, d->k3};
  }
  double aspect = 0.0;
  if (f.fix_aspect_ratio) {
    if (options.use_initial) {
      aspect = options.initial.intrinsics.fx / options.initial.intrinsics.fy;
    } else {
      const double mean = 0.5 * (b.intrinsics[0] + b.intrinsics[1]);
      b.intrinsics[0] = b.intrinsics[1] = mean;
      aspect = 1.0;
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
  return aspect;
}

core::Result<void> check_size(int width, int height) {
  if (width <= 0 || height <= 0)
    return core::invalid_argument(
        fmt::format("the image size {}x{} is not positive", width, height));
  return core::ok();
}

std::vector<double> errors_px(const Camera& camera, std::span<const PointCorrespondence> points) {
  std::vector<double> out;
  out.reserve(points.size());
  for (const auto& c : points)
    out.push_back((project(camera, c.point_in_world).pixel - c.pixel).norm());
  return out;
}

double rms_of(std::span<const double> e) {
  double s = 0.0;
  for (double x : e) s += x * x;
  return e.empty() ? 0.0 : std::sqrt(s / static_cast<double>(e.size()));
}

}  // namespace kinema::mocap::detail
