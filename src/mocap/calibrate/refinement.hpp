#pragma once
// The single-camera refinement shared by calibration from known points (calibrate.cpp) and
// planar calibration (planar.cpp), internal to mocap/calibrate: Hartley's normalisation, one
// camera's parameter blocks with the views' poses, the Ceres refinement with OpenCV's standard
// deviations, and the small error summaries.
#include <array>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "kinema/core/result.hpp"
#include "kinema/mocap/calibrate/calibrate.hpp"
#include "kinema/mocap/camera/camera.hpp"

namespace kinema::mocap::detail {

// Hartley's normalisation: a similarity taking the points' centroid to the origin and their mean
// distance from it to sqrt(dimension).
template <int N>
Eigen::Matrix<double, N + 1, N + 1> normalising_similarity(
    std::span<const Eigen::Matrix<double, N, 1>> points) {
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

// One camera as Ceres blocks (reprojection_cost.hpp's layout), with one pose per view.
struct Blocks {
  std::array<double, 5> intrinsics{};  // fx fy cx cy skew
  std::array<double, 5> distortion{};  // k1 k2 p1 p2 k3
  std::vector<std::array<double, 6>> poses;
};

struct Refined {
  double rms = 0.0;
  IntrinsicSigmas sigmas{};
  std::vector<std::array<double, 6>> pose_sigmas;
  int iterations = 0;
  bool converged = false;
};

// Refines `blocks` over the views' correspondences (view v uses poses[v]) with the intrinsics
// and distortion the flags leave free (fy = fx / aspect when aspect > 0); fills the sigmas.
// kInvalidArgument when the residuals cannot fix the free parameters, kNumerical when the
// refinement fails or diverges.
core::Result<Refined> refine(Blocks& blocks,
                             std::span<const std::vector<PointCorrespondence>> views,
                             const IntrinsicFlags& flags, double aspect, int max_iterations);

// The camera of the blocks' intrinsics and distortion (cam_from_world the identity).
Camera camera_from_blocks(const Blocks& b, double aspect, int width, int height, std::string name);

// Sets camera's intrinsics (fx fy cx cy skew) and Brown–Conrady distortion (k1 k2 p1 p2 k3) from
// parameter blocks; with a held aspect ratio (aspect > 0) fy is fx / aspect.
void set_lens_from_blocks(const std::array<double, 5>& intrinsics,
                          const std::array<double, 5>& distortion, double aspect, Camera& camera);

// Applies the options to the initial intrinsic and distortion blocks (the initial camera when
// use_initial; the flags' fixed values otherwise) and returns the aspect ratio to hold (0: free).
double apply_flags_to_initial(Blocks& b, const CalibrationOptions& options, int width, int height);

// kInvalidArgument unless width and height are positive.
core::Result<void> check_size(int width, int height);

// Per correspondence, the reprojection error ‖project(camera, point) − pixel‖ (pixels).
std::vector<double> errors_px(const Camera& camera, std::span<const PointCorrespondence> points);

// sqrt(mean of squares); 0 for none.
double rms_of(std::span<const double> errors);

}  // namespace kinema::mocap::detail
