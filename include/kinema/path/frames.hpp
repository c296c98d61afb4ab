#pragma once
/// @file
/// Orientation frames along a path: the Frenet frame with the lecture's diagnostics and fix for
/// straight spans, rotation-minimising frames by double reflection, and quality measures.
///
/// Body axes (docs/conventions.md, "Path frames"): +z forward along the path (the lecture's w),
/// +y up (the lecture's v), +x = y × z (for Frenet frames the lecture's u = P′ × P″ direction).
/// `rotation` is world_from_body with columns x, y, z.

#include <cstdint>
#include <span>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/path/arc_length.hpp"

namespace kinema::path {

/// What a frame's diagnostics found (bit flags).
enum FrameFlag : std::uint32_t {
  kFrameStraight = 1u << 0,  ///< Curvature ≈ 0: the Frenet frame is undefined here; interpolated.
  kFrameCurvatureJump =
      1u << 1,                  ///< The frame jumps here (a curvature discontinuity or inflection).
  kFrameFlip = 1u << 2,         ///< The normal turned by more than 90° since the previous sample.
  kFrameNoTangent = 1u << 3,    ///< P′ = 0: the previous tangent was kept.
  kFrameViewAlongUp = 1u << 4,  ///< Camera: the view was parallel to up; the previous up was kept.
  kFrameCoiAtCamera =
      1u << 5,  ///< Camera: the centre of interest was at the camera; the previous view was kept.
  kFrameSpeedLimited = 1u << 6,  ///< Camera: the turn was slowed to the angular speed limit.
};

/// One oriented sample of a path.
struct PathFrame {
  double s = 0.0;  ///< Arc length (curve units).
  double u = 0.0;  ///< Curve parameter.
  math::Vec3 position = math::Vec3::Zero();
  math::Quat rotation = math::Quat::Identity();  ///< world_from_body.
  double curvature = 0.0;  ///< κ = |P′ × P″| / |P′|³ (1 / curve unit).
  std::uint32_t flags = 0;
};

struct FrenetOptions {
  /// Curvature below which the frame counts as undefined, relative to 1 / (path length).
  double straight_curvature = 1e-6;
  /// A jump of the frame's x axis larger than this between consecutive samples is reported
  /// (radians), when the neighbouring samples turn much less.
  double jump_angle = 0.5;
};

/// Frenet frames at the arc lengths `s` (increasing): z = P′, x ∥ P′ × P″, y = z × x. Straight
/// spans (κ below the threshold) get the lecture's fix: the frames at the two ends of the span are
/// interpolated by a rotation about the shared tangent, by arc length (a span at an end of the
/// path copies its one neighbour; a path straight everywhere uses the rotation-minimising frame
/// from world +z as up). Flags mark straight spans, jumps and flips. Cost O(samples).
[[nodiscard]] std::vector<PathFrame> frenet_frames(const ArcLength& path, std::span<const double> s,
                                                   const FrenetOptions& options = {});

struct RmfOptions {
  /// Initial up (body +y) direction, projected perpendicular to the first tangent; zero takes the
  /// first Frenet normal direction where defined, else world +z (or +y if the tangent is vertical).
  math::Vec3 initial_up = math::Vec3::Zero();
  /// For closed paths: spread the twist left between the last and the first frame over the path
  /// (by arc length) so that the frames close.
  bool close_twist = false;
};

/// Rotation-minimising frames at the arc lengths `s` by the double-reflection method (Wang,
/// Jüttler, Zheng & Liu 2008, "Computation of rotation minimizing frames"); fourth-order accurate
/// in the sample spacing. Cost O(samples).
[[nodiscard]] std::vector<PathFrame> rotation_minimising_frames(const ArcLength& path,
                                                                std::span<const double> s,
                                                                const RmfOptions& options = {});

/// Quality of a frame sequence (tests, benchmarks and users compare methods with it).
struct FrameQuality {
  double max_angular_step = 0.0;   ///< Largest rotation between consecutive frames (radians).
  double max_angular_speed = 0.0;  ///< … per unit arc length (radians / curve unit).
  double max_angular_acceleration = 0.0;  ///< Largest change of that rate per unit arc length.
  double twist = 0.0;     ///< Accumulated rotation about the tangent (radians, signed).
  std::size_t flips = 0;  ///< Samples flagged kFrameFlip.
  std::vector<double> flip_positions;  ///< Their arc lengths.
};

[[nodiscard]] FrameQuality measure_frames(std::span<const PathFrame> frames);

}  // namespace kinema::path

namespace kinema::path {

/// Banking: roll each frame about its forward axis into the turn, by the angle a coordinated turn
/// takes, φ = gain · atan(κ v² / g), limited to ±limit and smoothed along the path.
struct BankingOptions {
  double gain = 1.0;  ///< 1: lean into the turn as a banked aircraft; < 0: outwards.
  double limit_rad = math::radians(45.0);  ///< Largest roll (radians, ≥ 0).
  /// Length constant (curve units, ≥ 0) of a zero-phase exponential filter; 0: none.
  double smoothing = 0.0;
  double gravity = 9.81;  ///< g (curve units / s², > 0).

  /// Checks gravity > 0 and limit_rad, smoothing ≥ 0; fails with kInvalidArgument.
  [[nodiscard]] core::Result<void> validate() const;
};

/// Rolls `frames` (of `path`) in place; `speeds` (curve units / s, one per frame) give v. A frame
/// with no defined curvature direction is not rolled. Preconditions: sizes match. The options are
/// used as given; BankingOptions::validate says whether they make sense (readers call it).
void bank_frames(const ArcLength& path, std::span<PathFrame> frames, std::span<const double> speeds,
                 const BankingOptions& options = {});

}  // namespace kinema::path
