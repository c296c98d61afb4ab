#include "kinema/mocap/triangulate/triangulate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "triangulate_valid.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/core/enum_names.hpp"
#include "kinema/math/random_rotation.hpp"

namespace kinema::mocap {
namespace {

using math::Vec2;
using math::Vec3;

bool rays_parallel(const Vec3& a, const Vec3& b, double angle) noexcept {
  return a.cross(b).norm() < std::sin(angle);
}

// Every pair of rays within `angle` of parallel (or antiparallel): no intersection to find.
bool all_parallel(std::span<const Ray> rays, double angle) noexcept {
  for (std::size_t i = 0; i < rays.size(); ++i) {
    for (std::size_t j = i + 1; j < rays.size(); ++j) {
      if (!rays_parallel(rays[i].direction_in_world, rays[j].direction_in_world, angle))
        return false;
    }
  }
  return true;
}

struct Fit {
  Vec3 point = Vec3::Zero();
  bool ok = false;  // false: parallel rays / degenerate
};

Fit fit_midpoint(std::span<const Ray> rays, std::span<const double> weights) {
  math::Mat3 a = math::Mat3::Zero();
  Vec3 b = Vec3::Zero();
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const Vec3& d = rays[i].direction_in_world;
    const math::Mat3 m = math::Mat3::Identity() - d * d.transpose();
    a += weights[i] * m;
    b += weights[i] * (m * rays[i].origin_in_world);
  }
  const Eigen::LDLT<math::Mat3> ldlt(a);
  Fit fit;
  fit.point = ldlt.solve(b);
  fit.ok = ldlt.info() == Eigen::Success && fit.point.allFinite();
  return fit;
}

Fit fit_dlt(std::span<const Camera> rig, std::span<const Observation> obs,
            std::span<const int> use) {
  Eigen::MatrixXd a(2 * static_cast<Eigen::Index>(use.size()), 4);
  Eigen::Index row = 0;
  for (const int k : use) {
    const Observation& o = obs[static_cast<std::size_t>(k)];
    const Camera& c = rig[static_cast<std::size_t>(o.camera)];
    const Vec2 x = normalized_from_pixel(c, o.pixel).normalized;
    Eigen::Matrix<double, 3, 4> p;
    p.leftCols<3>() = c.cam_from_world.rotation.toRotationMatrix();
    p.col(3) = c.cam_from_world.translation;
    const double w = std::sqrt(std::max(o.weight, 0.0));
    Eigen::Matrix<double, 1, 4> r0 = x.x() * p.row(2) - p.row(0);
    Eigen::Matrix<double, 1, 4> r1 = x.y() * p.row(2) - p.row(1);
    a.row(row++) = w * r0 / std::max(r0.norm(), 1e-300);
    a.row(row++) = w * r1 / std::max(r1.norm(), 1e-300);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  Fit fit;
  if (std::abs(h[3]) < 1e-12 * h.head<3>().norm()) return fit;  // a point at infinity
  fit.point = h.head<3>() / h[3];
  fit.ok = fit.point.allFinite();
  return fit;
}

// Gauss–Newton on Σ w |π(X) − u|² with backtracking; returns the refined point.
Vec3 refine(std::span<const Camera> rig, std::span<const Observation> obs, std::span<const int> use,
            Vec3 x) {
  auto cost = [&](const Vec3& p) {
    double total = 0.0;
    for (const int k : use) {
      const Observation& o = obs[static_cast<std::size_t>(k)];
      const Projection pr = project(rig[static_cast<std::size_t>(o.camera)], p);
      if (!pr.in_front) return std::numeric_limits<double>::infinity();
      total += o.weight * (pr.pixel - o.pixel).squaredNorm();
    }
    return total;
  };
  double current = cost(x);
  for (int iteration = 0; iteration < 30 && std::isfinite(current); ++iteration) {
    math::Mat3 h = math::Mat3::Zero();
    Vec3 g = Vec3::Zero();
    for (const int k : use) {
      const Observation& o = obs[static_cast<std::size_t>(k)];
      Eigen::Matrix<double, 2, 3> j;
      const Projection pr = project(rig[static_cast<std::size_t>(o.camera)], x, &j);
      h += o.weight * j.transpose() * j;
      g += o.weight * j.transpose() * (o.pixel - pr.pixel);
    }
    const Eigen::LDLT<math::Mat3> ldlt(h);
    Vec3 delta = ldlt.solve(g);
    if (ldlt.info() != Eigen::Success || !delta.allFinite()) break;
    bool improved = false;
    for (int halving = 0; halving < 10 && !improved; ++halving) {
      const double trial = cost(x + delta);
      if (trial <= current) {
        x += delta;
        current = trial;
        improved = true;
      } else {
        delta *= 0.5;
      }
    }
    if (!improved || delta.norm() <= 1e-14 * (1.0 + x.norm())) break;
  }
  return x;
}

// Fits the observations `use` with the chosen method; false for parallel rays.
Fit fit_with(std::span<const Camera> rig, std::span<const Observation> obs,
             std::span<const int> use, const TriangulationOptions& options) {
  std::vector<Ray> rays;
  std::vector<double> weights;
  rays.reserve(use.size());
  for (const int k : use) {
    const Observation& o = obs[static_cast<std::size_t>(k)];
    rays.push_back(unproject(rig[static_cast<std::size_t>(o.camera)], o.pixel));
    weights.push_back(o.weight);
  }
  if (all_parallel(rays, options.parallel_angle_rad)) return {};
  if (options.method == TriangulationMethod::kMidpoint) return fit_midpoint(rays, weights);
  Fit fit = fit_dlt(rig, obs, use);
  if (!fit.ok) fit = fit_midpoint(rays, weights);
  if (fit.ok && options.method == TriangulationMethod::kNonlinear)
    fit.point = refine(rig, obs, use, fit.point);
  return fit;
}

int distinct_cameras(std::span<const Observation> obs, std::span<const int> use) {
  std::vector<int> cameras;
  for (const int k : use) cameras.push_back(obs[static_cast<std::size_t>(k)].camera);
  std::sort(cameras.begin(), cameras.end());
  return static_cast<int>(std::unique(cameras.begin(), cameras.end()) - cameras.begin());
}

double reprojection(const Camera& camera, const Observation& o, const Vec3& x,
                    bool* in_front = nullptr) {
  const Projection p = project(camera, x);
  if (in_front) *in_front = p.in_front;
  return p.in_front ? (p.pixel - o.pixel).norm() : std::numeric_limits<double>::infinity();
}

// The largest consensus of RANSAC over pairs of observations from different cameras (inlier:
// reprojection within ransac.threshold_px of the pair's DLT point); `use` itself when no
// consensus reaches min_cameras cameras.
std::vector<int> ransac_consensus(std::span<const Camera> rig, std::span<const Observation> obs,
                                  std::vector<int> use, const TriangulationOptions& options) {
  math::SplitMix64 rng(options.ransac.seed);
  std::vector<int> best;
  for (int trial = 0; trial < options.ransac.trials; ++trial) {
    const int i = use[static_cast<std::size_t>(rng.next() % use.size())];
    const int j = use[static_cast<std::size_t>(rng.next() % use.size())];
    if (i == j ||
        obs[static_cast<std::size_t>(i)].camera == obs[static_cast<std::size_t>(j)].camera)
      continue;
    const int pair[2] = {i, j};
    const Fit fit = fit_with(
        rig, obs, pair,
        {.method = TriangulationMethod::kDlt, .parallel_angle_rad = options.parallel_angle_rad});
    if (!fit.ok) continue;
    std::vector<int> inliers;
    for (const int k : use) {
      const Observation& o = obs[static_cast<std::size_t>(k)];
      if (reprojection(rig[static_cast<std::size_t>(o.camera)], o, fit.point) <=
          options.ransac.threshold_px)
        inliers.push_back(k);
    }
    if (inliers.size() > best.size()) best = std::move(inliers);
  }
  if (distinct_cameras(obs, best) >= options.min_cameras) return best;
  return use;
}

using core::parse_enum;

constexpr std::array kMethods = {TriangulationMethod::kMidpoint, TriangulationMethod::kDlt,
                                 TriangulationMethod::kNonlinear};
constexpr std::array kStatuses = {TriangulationStatus::kOk, TriangulationStatus::kTooFewCameras,
                                  TriangulationStatus::kParallelRays,
                                  TriangulationStatus::kBehindCamera};
constexpr std::array kSelections = {RobustSelection::kGreedy, RobustSelection::kRansac};

}  // namespace

std::string_view to_string(TriangulationMethod method) noexcept {
  switch (method) {
    case TriangulationMethod::kMidpoint:
      return "midpoint";
    case TriangulationMethod::kDlt:
      return "dlt";
    case TriangulationMethod::kNonlinear:
      return "nonlinear";
  }
  return "unknown";
}

core::Result<TriangulationMethod> parse_triangulation_method(std::string_view name) {
  return parse_enum(name, kMethods, "triangulation method");
}

std::string_view to_string(TriangulationStatus status) noexcept {
  switch (status) {
    case TriangulationStatus::kOk:
      return "ok";
    case TriangulationStatus::kTooFewCameras:
      return "too_few_cameras";
    case TriangulationStatus::kParallelRays:
      return "parallel_rays";
    case TriangulationStatus::kBehindCamera:
      return "behind_camera";
  }
  return "unknown";
}

core::Result<TriangulationStatus> parse_triangulation_status(std::string_view name) {
  return parse_enum(name, kStatuses, "triangulation status");
}

std::string_view to_string(RobustSelection selection) noexcept {
  switch (selection) {
    case RobustSelection::kGreedy:
      return "greedy";
    case RobustSelection::kRansac:
      return "ransac";
  }
  return "unknown";
}

core::Result<RobustSelection> parse_robust_selection(std::string_view name) {
  return parse_enum(name, kSelections, "robust selection");
}

core::Result<void> TriangulationOptions::validate() const {
  const auto bad = [](std::string_view field, const std::string& what) {
    return core::invalid_argument(fmt::format("triangulation options: {} {}", field, what));
  };
  if (std::find(kMethods.begin(), kMethods.end(), method) == kMethods.end())
    return bad("method", "is not a TriangulationMethod");
  if (std::find(kSelections.begin(), kSelections.end(), selection) == kSelections.end())
    return bad("selection", "is not a RobustSelection");
  if (min_cameras < 2) return bad("min_cameras", fmt::format("{} must be ≥ 2", min_cameras));
  if (!(max_reprojection_px > 0.0))
    return bad("max_reprojection_px",
               fmt::format("{} must be > 0 pixels (infinite: no rejection)", max_reprojection_px));
  if (!(min_weight >= 0.0) || !std::isfinite(min_weight))
    return bad("min_weight", fmt::format("{} must be finite and ≥ 0", min_weight));
  if (!(parallel_angle_rad >= 0.0) || !(parallel_angle_rad < math::kHalfPi))
    return bad("parallel_angle_rad", fmt::format("{} must be in [0, π/2)", parallel_angle_rad));
  if (!(pixel_sigma_px >= 0.0) || !std::isfinite(pixel_sigma_px))
    return bad("pixel_sigma_px", fmt::format("{} must be finite and ≥ 0", pixel_sigma_px));
  if (selection == RobustSelection::kRansac) KINEMA_TRY(ransac.validate());
  return core::ok();
}

RayPair closest_points(const Ray& a, const Ray& b, double parallel_angle_rad) noexcept {
  RayPair out;
  const Vec3& da = a.direction_in_world;
  const Vec3& db = b.direction_in_world;
  const Vec3 w0 = a.origin_in_world - b.origin_in_world;
  const double dot = da.dot(db);
  const double denominator = da.squaredNorm() * db.squaredNorm() - dot * dot;
  if (rays_parallel(da.normalized(), db.normalized(), parallel_angle_rad) || !(denominator > 0.0)) {
    out.parallel = true;
    out.midpoint = 0.5 * (a.origin_in_world + b.origin_in_world);
    out.gap_m = (w0 - w0.dot(da.normalized()) * da.normalized()).norm();
    return out;
  }
  const double d = da.dot(w0);
  const double e = db.dot(w0);
  out.s = (dot * e - db.squaredNorm() * d) / denominator;
  out.t = (da.squaredNorm() * e - dot * d) / denominator;
  const Vec3 pa = a.origin_in_world + out.s * da;
  const Vec3 pb = b.origin_in_world + out.t * db;
  out.midpoint = 0.5 * (pa + pb);
  out.gap_m = (pa - pb).norm();
  return out;
}

TriangulatedPoint triangulate(std::span<const Camera> rig,
                              std::span<const Observation> observations,
                              const TriangulationOptions& options) {
  const core::Result<void> valid = options.validate();
  KINEMA_ASSERT(valid.has_value(), valid.error().message);
  return detail::triangulate_valid(rig, observations, options);
}

namespace detail {

TriangulatedPoint triangulate_valid(std::span<const Camera> rig,
                                    std::span<const Observation> observations,
                                    const TriangulationOptions& options) {
  for (const Observation& o : observations) {
    KINEMA_ASSERT(o.camera >= 0 && static_cast<std::size_t>(o.camera) < rig.size(),
                  "triangulate: observation camera index out of range");
  }
  TriangulatedPoint out;
  std::vector<int> use;
  for (std::size_t k = 0; k < observations.size(); ++k) {
    const Observation& o = observations[k];
    if (o.pixel.allFinite() && std::isfinite(o.weight) && o.weight > 0.0 &&
        o.weight >= options.min_weight) {
      use.push_back(static_cast<int>(k));
    }
  }
  const int min_cameras = options.min_cameras;
  if (distinct_cameras(observations, use) < min_cameras) return out;

  if (options.selection == RobustSelection::kRansac && use.size() > 2)
    use = ransac_consensus(rig, observations, std::move(use), options);

  // Fit, then drop the worst observation while any exceeds the threshold (greedy).
  Fit fit;
  std::vector<double> errors;
  for (;;) {
    fit = fit_with(rig, observations, use, options);
    if (!fit.ok) {
      out.status = TriangulationStatus::kParallelRays;
      return out;
    }
    errors.clear();
    for (const int k : use) {
      const Observation& o = observations[static_cast<std::size_t>(k)];
      errors.push_back(reprojection(rig[static_cast<std::size_t>(o.camera)], o, fit.point));
    }
    const auto worst = std::max_element(errors.begin(), errors.end());
    if (*worst <= options.max_reprojection_px) break;
    std::vector<int> fewer = use;
    fewer.erase(fewer.begin() + (worst - errors.begin()));
    if (distinct_cameras(observations, fewer) < min_cameras) {
      out.status = TriangulationStatus::kTooFewCameras;
      return out;
    }
    use = std::move(fewer);
  }
  out.point_in_world = fit.point;
  out.used = use;
  out.reprojection_px = errors;
  for (const double e : errors) {
    if (!std::isfinite(e)) {
      out.status = TriangulationStatus::kBehindCamera;
      return out;
    }
  }
  out.mean_reprojection_px =
      std::accumulate(errors.begin(), errors.end(), 0.0) / static_cast<double>(errors.size());
  math::Mat3 h = math::Mat3::Zero();
  for (const int k : use) {
    const Observation& o = observations[static_cast<std::size_t>(k)];
    Eigen::Matrix<double, 2, 3> j;
    (void)project(rig[static_cast<std::size_t>(o.camera)], fit.point, &j);
    h += o.weight * j.transpose() * j;
  }
  const Eigen::LDLT<math::Mat3> ldlt(h);
  if (ldlt.info() == Eigen::Success) {
    out.covariance =
        options.pixel_sigma_px * options.pixel_sigma_px * ldlt.solve(math::Mat3::Identity());
  }
  out.status = TriangulationStatus::kOk;
  return out;
}

}  // namespace detail

Eigen::Matrix<double, 3, 4> projection_matrix(const Camera& camera) noexcept {
  math::Mat3 K;
  const Intrinsics& k = camera.intrinsics;
  K << k.fx, k.skew, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0;
  Eigen::Matrix<double, 3, 4> Rt;
  Rt.leftCols<3>() = camera.cam_from_world.rotation.toRotationMatrix();
  Rt.col(3) = camera.cam_from_world.translation;
  return K * Rt;
}

LinearTriangulation triangulate_linear(std::span<const Eigen::Matrix<double, 3, 4>> projections,
                                       std::span<const Vec2> pixels) noexcept {
  const std::size_t n = std::min(projections.size(), pixels.size());
  if (n < 2) return {};
  // Normal equations of the stacked rows, accumulated as the 6 distinct entries of the symmetric
  // 3 × 3 matrix and the right-hand side; solved by the adjugate (Cramer), no factorisation.
  double x = 0.0, y = 0.0, z = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    double m00 = 0, m01 = 0, m02 = 0, m11 = 0, m12 = 0, m22 = 0, b0 = 0, b1 = 0, b2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double* P = projections[i].data();  // column-major: P(r, c) = P[r + 3c]
      double w = 1.0;
      if (pass == 1) {
        const double depth = P[2] * x + P[5] * y + P[8] * z + P[11];
        if (!(depth > 0.0)) return {};
        w = 1.0 / (depth * depth);
      }
      for (int r = 0; r < 2; ++r) {
        const double c = pixels[i][r];
        const double a0 = c * P[2] - P[r];
        const double a1 = c * P[5] - P[r + 3];
        const double a2 = c * P[8] - P[r + 6];
        const double a3 = c * P[11] - P[r + 9];
        const double wa0 = w * a0, wa1 = w * a1, wa2 = w * a2;
        m00 += wa0 * a0;
        m01 += wa0 * a1;
        m02 += wa0 * a2;
        m11 += wa1 * a1;
        m12 += wa1 * a2;
        m22 += wa2 * a2;
        b0 -= wa0 * a3;
        b1 -= wa1 * a3;
        b2 -= wa2 * a3;
      }
    }
    const double c00 = m11 * m22 - m12 * m12;
    const double c01 = m02 * m12 - m01 * m22;
    const double c02 = m01 * m12 - m02 * m11;
    const double det = m00 * c00 + m01 * c01 + m02 * c02;
    const double scale = m00 * m11 * m22;  // det ≤ the product of the diagonal (Hadamard)
    if (!(std::abs(det) > 1e-12 * scale)) return {};
    const double c11 = m00 * m22 - m02 * m02;
    const double c12 = m01 * m02 - m00 * m12;
    const double c22 = m00 * m11 - m01 * m01;
    const double inv = 1.0 / det;
    x = (c00 * b0 + c01 * b1 + c02 * b2) * inv;
    y = (c01 * b0 + c11 * b1 + c12 * b2) * inv;
    z = (c02 * b0 + c12 * b1 + c22 * b2) * inv;
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return {};
  }
  return {Vec3(x, y, z), true};
}

}  // namespace kinema::mocap
