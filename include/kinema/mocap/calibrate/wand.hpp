#pragma once
/// @file
/// Multi-camera wand calibration, as optical capture systems do it: a wand of three collinear
/// markers A, B, C (|AB| = a, |BC| = b, a ≠ b so that its ends are told apart) is waved through
/// the volume; from each camera's unlabelled blobs per frame (five steps, each a function of
/// src/mocap/calibrate/wand_steps.hpp in the file of its concern):
///  1. find the wand in each view — three blobs collinear after undistortion (initial intrinsics)
///     whose spacing ratio is near a : b (perspective bends it a little; `ratio_tolerance`)
///     (find_wand; wand_detect.cpp);
///  2. initialise the relative pose of the best-connected pair from their common wand frames
///     (8-point essential matrix in seeded RANSAC, cheirality), scaled by the wand length
///     (wand_initialise.cpp);
///  3. add the other cameras one by one, each by a DLT resection (mocap/calibrate/calibrate.hpp)
///     against the wand points triangulated so far, refined for its pose (wand_initialise.cpp);
///  4. bundle-adjust (Ceres) every camera's intrinsics, distortion and pose and every frame's wand
///     (a point and a unit direction: its lengths are exact, fixing the scale) (wand_adjust.cpp);
///  5. optionally set the world frame from an L-frame (or any floor markers) of known layout:
///     its blobs matched across cameras (mocap/triangulate/correspondence.hpp), its markers
///     identified by their distances, and the rigid transform onto the layout
///     (math::fit_rigid_transform, Kabsch) applied (align_to_lframe; lframe.cpp).
/// Until step 5 the world frame is the first camera's (rig order) with the scale of the wand.
///
/// Units: metres, pixels, radians.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/calibrate/calibrate.hpp"
#include "kinema/mocap/camera/camera.hpp"
#include "kinema/mocap/camera/observation.hpp"
#include "kinema/mocap/camera/ransac.hpp"
#include "kinema/mocap/triangulate/correspondence.hpp"

namespace kinema::mocap {

struct Wand {
  double a = 0.0;  ///< |AB| (metres): A is one end, B the middle marker.
  double b = 0.0;  ///< |BC| (metres), C the other end; a and b differ by at least 5 %.
};

struct WandOptions {
  /// Intrinsics each camera may change in the bundle adjustment (Brown–Conrady). By default the
  /// aspect ratio is held, skew 0, k3 0 and tangential distortion 0 — what a wand take determines
  /// well.
  IntrinsicFlags flags{.fix_aspect_ratio = true, .zero_tangential = true, .fix_k3 = true};
  bool refine_intrinsics = true;  ///< false: only poses and wands move.
  /// Wand detection in one view: largest distance (pixels, > 0) of the middle blob from the line
  /// of the ends, and largest relative deviation (> 0) of the spacing ratio from a : b.
  double collinearity_px = 3.0;
  double ratio_tolerance = 0.25;
  /// RANSAC of the essential matrix: trials (8-point samples), inlier threshold (Sampson
  /// distance, pixels at the pair's focal length), seed.
  RansacOptions ransac{.trials = 500, .threshold_px = 2.0, .seed = 1};
  /// Frames where the wand is seen by fewer cameras (≥ 2) are ignored.
  int min_cameras_per_frame = 2;
  int max_iterations = 100;  ///< Of the bundle adjustment (≥ 1).

  /// kInvalidArgument naming the first field out of its range above (RANSAC's included).
  [[nodiscard]] core::Result<void> validate() const;
};

/// An L-frame (or floor markers): its markers' positions in the world frame it defines (metres;
/// e.g. the origin, points along +x and +y on the floor, z up). At least 3, not collinear, with
/// pairwise distinct distance signatures so that each is identified.
struct LFrame {
  std::vector<math::Vec3> markers_in_world{};
};

struct WandCameraReport {
  double rms_px = 0.0;   ///< Over this camera's wand observations after adjustment.
  int observations = 0;  ///< Wand markers it saw (3 per frame it saw the wand in).
  int frames = 0;
};

struct WandCalibration {
  std::vector<Camera> cameras;  ///< The rig: intrinsics, distortion, cam_from_world.
  std::vector<WandCameraReport> per_camera;
  double rms_px = 0.0;  ///< Over all wand observations.
  int frames_used = 0;  ///< Frames with the wand found in ≥ min_cameras_per_frame cameras.
  /// The wand re-measured by triangulating its markers with the final rig (independently of the
  /// adjustment's exact lengths): mean and RMS of |AC| − (a + b), metres.
  double wand_length_mean_error_m = 0.0;
  double wand_length_rms_error_m = 0.0;
  bool lframe_applied = false;
  double lframe_rms_m = 0.0;  ///< RMS residual of the L-frame fit (metres).
  int iterations = 0;
  bool converged = false;
};

/// Finds the wand (A, B, C in order) among one camera's blobs (pixels), or nothing: not found
/// for fewer than 3 or more than 40 blobs or non-positive wand lengths. `camera` supplies the
/// intrinsics for undistortion (its pose is not used). Precondition (KINEMA_ASSERT):
/// options.validate() succeeds. Cost: O(blobs³), no allocation.
struct WandSighting {
  bool found = false;
  std::array<math::Vec2, 3> abc{};  ///< Pixels of A, B, C.
};
[[nodiscard]] WandSighting find_wand(const Camera& camera, std::span<const math::Vec2> blobs,
                                     const Wand& wand, const WandOptions& options = {});

/// Calibrates the rig from a wand take. `initial` gives each camera's name, image size and
/// approximate intrinsics and distortion (a lens's nominal focal length will do); its poses are
/// ignored. `frames[f]` are the unlabelled blobs every camera saw in frame f, their `camera` an
/// index into `initial` (mocap/camera/observation.hpp; weights and labels are ignored).
/// `lframe`/`lframe_frames` (optional:
/// empty markers) set the world frame from frames of the static L-frame (its markers averaged
/// over them: the frame's accuracy grows with their number).
/// Fails with kInvalidArgument (bad wand, options that do not validate, a blob's camera out of
/// range, a lens other than Brown–Conrady) or kNumerical (the wand in fewer than 10 frames, a
/// camera never connected to the others through common wand frames, a degenerate pair, a failed
/// adjustment, an L-frame not found).
[[nodiscard]] core::Result<WandCalibration> calibrate_wand(
    std::span<const Camera> initial, std::span<const ObservationFrame> frames, const Wand& wand,
    const WandOptions& options = {}, const LFrame& lframe = {},
    std::span<const ObservationFrame> lframe_frames = {});

/// Moves a rig so that the static L-frame, seen in `frames`, lands on its layout: its markers are
/// matched across cameras in every frame (correspondence), identified by their distances in the
/// first frame where all are found, averaged over the frames, and fitted
/// (math::fit_rigid_transform: Kabsch 1976). Returns the transform applied
/// (new_world_from_old_world) and the fit's RMS residual. Fails with kInvalidArgument (a layout
/// of fewer than 3 or more than 8 markers, no frames, matching options that do not validate, a
/// blob's camera out of range) or kNumerical (the L-frame not found in any frame).
struct RigAlignment {
  math::RigidTransform new_from_old{};
  double rms_m = 0.0;  ///< RMS residual of the fit (metres).
};
[[nodiscard]] core::Result<RigAlignment> align_to_lframe(
    std::span<Camera> rig, const LFrame& lframe, std::span<const ObservationFrame> frames,
    const CorrespondenceOptions& matching = {.min_rays = 2});

}  // namespace kinema::mocap
