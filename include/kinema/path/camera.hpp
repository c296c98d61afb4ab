#pragma once
/// @file
/// Centre-of-interest cameras along a path (the lecture's w = COI − POS, u = w × up, v = u × w;
/// stored right-handed as body +z = view, +y = up, docs/conventions.md "Path frames").

#include <limits>
#include <optional>
#include <span>
#include <variant>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/curve/track.hpp"
#include "kinema/path/frames.hpp"
#include "kinema/path/speed.hpp"

namespace kinema::path {

/// (a) A fixed point.
struct CoiFixed {
  math::Vec3 point = math::Vec3::Zero();
};
/// (b) A moving object's centre: a vec3 keyframe track over time.
struct CoiObject {
  curve::Track centre;
};
/// (c) The point `distance` further along the path, P(s + δs) (past the end: along the end
/// tangent).
struct CoiLookAhead {
  double distance = 1.0;
};
/// (d) The barycentre of the next `count` path points P(s + k·spacing), k = 1 … count.
struct CoiBarycentre {
  std::size_t count = 8;
  double spacing = 0.25;
};
/// (e) A separate COI curve C and optionally an up curve U, both taken at the camera's fraction of
/// the path length (up = U − P).
struct CoiCurves {
  ArcLength coi;
  std::optional<ArcLength> up{};
};
/// (f) Fixed COIs in turn: points[k] from switch_times[k−1] (or the start); each switch eases
/// (sine in-out) from the previous COI over `transition_s` seconds.
struct CoiSequence {
  std::vector<math::Vec3> points{};
  std::vector<double> switch_times{};  ///< points.size() − 1 increasing times (seconds)
  double transition_s = 1.0;           ///< ≥ 0.
};

using CoiTarget =
    std::variant<CoiFixed, CoiObject, CoiLookAhead, CoiBarycentre, CoiCurves, CoiSequence>;

struct CameraOptions {
  CoiTarget target = CoiFixed{};
  math::Vec3 up = math::Vec3::UnitZ();  ///< World up by default, or any user up vector.
  double tilt_rad = 0.0;                ///< Roll about the view axis after aiming (radians).
  /// Largest turn rate (rad/s, > 0); the camera lags behind its aim where it would turn faster
  /// (tames the fly-near effect). Infinity: no limit.
  double max_angular_speed_rad_s = std::numeric_limits<double>::infinity();
  std::optional<curve::Track> focal_length_m{};  ///< Scalar track (metres); 0.050 when absent.
  double sensor_width_m = 0.036;                 ///< Metres (full frame), for the field of view.

  /// Checks the options: a vec3 object track, a positive barycentre count and spacing, a sequence
  /// with one switch time fewer than points, increasing, and a transition ≥ 0, a scalar focal
  /// length track, a finite non-zero up and a positive angular speed limit. Fails with
  /// kInvalidArgument saying which.
  [[nodiscard]] core::Result<void> validate() const;
};

struct CameraFrame {
  double t = 0.0;  ///< Seconds.
  PathFrame frame;
  math::Vec3 centre_of_interest = math::Vec3::Zero();
  double focal_length_m = 0.05;     ///< Metres.
  double horizontal_fov_rad = 0.0;  ///< Radians: 2 atan(sensor_width / (2 focal_length)).
};

/// Camera frames at `times` (increasing, seconds): the camera moves along `path` by `speed`
/// (arc length s(t)) and looks at the centre of interest. Degenerate cases never give NaN: a view
/// parallel to up keeps the previous frame's up (the first frame takes any perpendicular), a COI
/// at the camera keeps the previous view (the first frame looks along the path); both are flagged.
/// Fails (kInvalidArgument) on a bad speed profile (validate(speed)) or options
/// (options.validate()).
[[nodiscard]] core::Result<std::vector<CameraFrame>> camera_frames(const ArcLength& path,
                                                                   std::span<const double> times,
                                                                   const SpeedProfile& speed,
                                                                   const CameraOptions& options);

}  // namespace kinema::path
