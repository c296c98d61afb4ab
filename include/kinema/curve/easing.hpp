#pragma once
/// @file
/// Robert Penner's easing equations as Blender's F-curves use them (the keyframe interpolation
/// modes Sine … Elastic). The lecture: "objects ... set as keyframes; the computer interpolates",
/// here with the in/out shaping animators expect. Values follow Blender 3.4 exactly (checked
/// against it by tests/oracle/blender_easing.py), including its later fixes: exponential easing
/// rescaled to reach its end values, and elastic easing that blends its amplitude in when the
/// amplitude is below the change (no jump at the key).
///
/// Units: `time` and `duration` in seconds (any consistent unit works; Blender uses frames),
/// `period` in the same unit as time, values in the unit of the animated property.

#include <string_view>

#include "kinema/core/result.hpp"

namespace kinema::curve {

/// The easing family of a segment.
enum class EasingFunction {
  kSine,
  kQuad,
  kCubic,
  kQuart,
  kQuint,
  kExpo,
  kCirc,
  kBack,
  kBounce,
  kElastic
};

/// Which end the easing acts on. kAuto is Blender's "Automatic Easing": ease in for the
/// standard families and ease out for the "dynamic" ones (back, bounce, elastic).
enum class EasingMode { kAuto, kIn, kOut, kInOut };

/// Per-key parameters, with Blender's defaults.
struct EasingParameters {
  double back = 1.70158;   ///< Overshoot of kBack (Blender's "Back"); 0 gives no overshoot.
  double amplitude = 0.8;  ///< Peak deviation of kElastic; 0 or less than |change| blends in.
  double period = 4.1;     ///< Oscillation period of kElastic (time units); 0 means 0.3 duration.
};

/// kAuto resolved for `function`; other modes are returned unchanged.
[[nodiscard]] EasingMode resolve_easing_mode(EasingFunction function, EasingMode mode) noexcept;

/// The eased value `time` after the start of a segment of length `duration` that goes from `begin`
/// to `begin + change`. Precondition: duration > 0; time is normally in [0, duration] (values
/// outside follow the formulas). Cost: a few flops, one pow/sin for expo/elastic.
[[nodiscard]] double ease(EasingFunction function, EasingMode mode, double time, double begin,
                          double change, double duration, const EasingParameters& parameters = {});

/// Name as in Blender's Python API and kinema's clip files: "sine", "quad", … "elastic".
[[nodiscard]] std::string_view to_string(EasingFunction function) noexcept;
/// "auto", "ease_in", "ease_out", "ease_in_out".
[[nodiscard]] std::string_view to_string(EasingMode mode) noexcept;
/// Parses the names above. Fails with kParse listing the accepted names.
[[nodiscard]] core::Result<EasingFunction> parse_easing_function(std::string_view name);
[[nodiscard]] core::Result<EasingMode> parse_easing_mode(std::string_view name);

}  // namespace kinema::curve
