#pragma once
/// @file
/// Speed control along a path: distance–time functions s(t) that say how far along the path
/// (arc length, curve units) an object is at time t (seconds). Combine with ArcLength::parameter_at
/// to place it: u = parameter_at(s(t)).

#include <optional>
#include <variant>

#include "kinema/core/result.hpp"
#include "kinema/curve/track.hpp"

namespace kinema::path {

/// Constant speed: s = L t / T.
struct ConstantSpeed {
  double duration = 1.0;  ///< T, seconds.
};

/// Sinusoidal ease-in/ease-out (the lecture's): s = L (1 − cos(π t / T)) / 2. Zero speed at both
/// ends, peak speed π L / (2T) at the middle.
struct SineEaseInOut {
  double duration = 1.0;
};

/// Constant acceleration from rest over `accelerate`, constant speed, constant deceleration to
/// rest over `decelerate` (a trapezoidal speed profile; ramps may meet in the middle). The cruise
/// speed is L / (T − (accelerate + decelerate)/2).
struct ConstantAccelerationRamps {
  double duration = 1.0;
  double accelerate = 0.25;  ///< seconds, ≥ 0
  double decelerate = 0.25;  ///< seconds, ≥ 0; accelerate + decelerate ≤ duration
};

/// Any scalar keyframe track (curve module) giving the distance directly: s = track(t), either in
/// curve units or as a fraction of the length (`fraction` = true: s = L × track(t)). Clamped to
/// [0, L].
struct KeyedDistance {
  curve::Track track;
  bool fraction = true;
};

using SpeedProfile =
    std::variant<ConstantSpeed, SineEaseInOut, ConstantAccelerationRamps, KeyedDistance>;

/// Checks a profile: positive finite durations, ramps within the duration, a scalar track.
[[nodiscard]] core::Result<void> validate(const SpeedProfile& profile);

/// s(t) for a path of `length`, clamped to [0, length] (t before the start gives 0, after the end
/// the length). Precondition: validate(profile) succeeded.
[[nodiscard]] double distance_at(const SpeedProfile& profile, double t, double length) noexcept;

}  // namespace kinema::path
