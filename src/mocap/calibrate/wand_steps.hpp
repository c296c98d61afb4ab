#pragma once
// The five steps of calibrate_wand (wand.cpp), internal to mocap/calibrate, each in the file of
// its concern: finding the wand (wand_detect.cpp), initialising the first pair and adding the
// other cameras (wand_initialise.cpp), the bundle adjustment (wand_adjust.cpp); the L-frame is
// the public align_to_lframe (lframe.cpp).
#include <ceres/ceres.h>

#include <array>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/calibrate/wand.hpp"
#include "kinema/mocap/camera/camera.hpp"

namespace kinema::mocap::detail {

// Undistorted normalised coordinates of a pixel; NaN when the undistortion does not converge.
inline math::Vec2 normalised_or_nan(const Camera& camera, const math::Vec2& pixel) noexcept {
  const Undistorted u = normalized_from_pixel(camera, pixel);
  if (!u.converged) return math::Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  return u.normalized;
}

// Per kept frame (the wand found by min_cameras_per_frame cameras or more), each camera's
// sighting, in rig order.
using WandSightings = std::vector<std::vector<WandSighting>>;

// One camera as Ceres blocks (reprojection_cost.hpp's layout) and back; fy = fx / aspect when
// aspect > 0 (held aspect ratio).
struct CameraBlocks {
  std::array<double, 5> intrinsics{};
  std::array<double, 5> distortion{};
  std::array<double, 6> pose{};
};
CameraBlocks blocks_of(const Camera& camera);
void apply_blocks(const CameraBlocks& blocks, double aspect, Camera& camera);

// The solver settings of the wand's problems: dense QR for one camera's resection, a Schur
// solver for the bundle adjustment (`large`).
ceres::Solver::Options solver_options(int max_iterations, bool large);

// Step 1: the wand in every camera of every frame (find_wand on each camera's blobs); frames
// where fewer than min_cameras_per_frame cameras see it are left out. kNumerical when fewer
// than 10 frames remain. The rig's intrinsics undistort; its poses are not used.
core::Result<WandSightings> find_wand_in_frames(std::span<const Camera> rig,
                                                std::span<const ObservationFrame> frames,
                                                const Wand& wand, const WandOptions& options);

// The cameras placed first: `first` is the gauge (identity pose) and `second` is posed
// relative to it.
struct CameraPair {
  std::size_t first = 0;
  std::size_t second = 1;
};

// Step 2: the best-connected pair (most common wand frames) and its relative pose from the
// 8-point essential matrix in seeded RANSAC (Sampson distance, options.ransac), cheirality
// checked, scaled so that the wand's median triangulated length is a + b. Sets both cameras'
// cam_from_world. kNumerical when no pair shares 4 frames or no consistent geometry is found.
core::Result<CameraPair> initialise_pair(std::span<Camera> rig, const WandSightings& seen,
                                         const Wand& wand, const WandOptions& options);

// Step 3: every other camera, the one with the most wand markers triangulated by the cameras
// placed so far first, by DLT resection refined for its pose (Huber loss). kNumerical naming the
// cameras that never see the wand with two placed ones.
core::Result<void> add_cameras_by_resection(std::span<Camera> rig, const WandSightings& seen,
                                            CameraPair pair);

// A frame's wand in the bundle adjustment: end A and the unit direction towards C.
struct WandBlock {
  std::array<double, 3> a{};
  std::array<double, 3> d{};
  std::size_t row = 0;  // its frame in the sightings
};

struct BundleAdjustment {
  std::vector<WandBlock> wands;   // the frames whose wand both placed ends triangulate
  std::vector<int> observations;  // per camera: wand markers in the problem
  std::vector<int> frames_seen;   // per camera: frames of them
  int iterations = 0;
  bool converged = false;
};

// Step 4: the bundle adjustment (Ceres, Schur) over every camera's intrinsics (as the flags
// allow), distortion and pose and every frame's wand as a point and a unit direction (sphere
// manifold), Huber loss; the pose of `gauge` is held. Writes the adjusted cameras into `rig`.
// kNumerical when the solver fails or leaves an invalid camera.
core::Result<BundleAdjustment> bundle_adjust(std::span<Camera> rig, const WandSightings& seen,
                                             const Wand& wand, const WandOptions& options,
                                             std::size_t gauge);

}  // namespace kinema::mocap::detail
