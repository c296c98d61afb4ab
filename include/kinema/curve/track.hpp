#pragma once
/// @file
/// Typed animation tracks: keys over time (seconds) for one value type — scalar, 2/3/4-vectors,
/// colours, unit normals, quaternions, rigid transforms and arrays of points — with Blender's
/// per-key interpolation model (fcurve.hpp) applied the way each type needs it:
/// - scalar, vectors, points: one F-curve per component, sharing key times and interpolation;
///   the Hermite family (Catmull-Rom, centripetal, cardinal, Kochanek–Bartels, Hermite) computes
///   tangents over the whole vector (centripetal knots use the vector's chord length);
/// - colour: like a vector, but interpolated in linear light (sRGB-encoded keys decoded on input,
///   values sRGB-encoded on output where asked), alpha never encoded, and clamped to the gamut
///   of the keys;
/// - normal: on the unit sphere — slerp for linear and easing keys (the easing shapes the
///   fraction), a spherical cubic (De Casteljau with slerps, tangents from the neighbours) for
///   bezier and the Hermite family; always unit;
/// - quaternion: true spherical keys — slerp (linear and easing keys), squad, the C¹ rotation
/// spline
///   (bezier and the Hermite family) and the C² rotation spline (spline); sign-aligned keys;
/// - transform: a translation vector track and a quaternion track with the same keys.
/// Values are flat doubles: scalar 1, vecN N, colour 3 or 4, normal 3, quaternion 4 (w, x, y, z),
/// transform 7 (tx, ty, tz, w, x, y, z), points 3 × count (x, y, z per point).
///
/// Description → built model: fill a `TrackDesc`, `Track::build` validates it once; evaluation
/// then never fails and never allocates.

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/curve/easing.hpp"
#include "kinema/curve/fcurve.hpp"

namespace kinema::curve {

/// The value type of a track.
enum class TrackType {
  kScalar,
  kVec2,
  kVec3,
  kVec4,
  kColor,
  kNormal,
  kQuaternion,
  kTransform,
  kPoints
};

/// How colour values enter and leave a colour track.
enum class ColorEncoding {
  kLinear,  ///< Values are linear-light (scene-referred) RGB.
  kSrgb,    ///< Values are sRGB-encoded (IEC 61966-2-1 transfer function; alpha stays linear).
};

/// Colour track options.
struct ColorOptions {
  ColorEncoding key_encoding = ColorEncoding::kLinear;     ///< Encoding of the key values.
  ColorEncoding output_encoding = ColorEncoding::kLinear;  ///< Encoding of evaluated values.
  /// Interpolate the encoded values instead of linear light (what a naive tool does; darker and
  /// more saturated mid-tones). Off by default.
  bool interpolate_encoded = false;
  /// Clamp evaluated components to the range the keys span per component, widened to [0, 1]
  /// when the keys lie inside it (so overshooting easings stay in gamut). On by default.
  bool clamp_to_gamut = true;
};

/// One key of any track. `value` has the track's width; the handle values too (Bézier handles
/// are per component and share the handle time, as one Blender key does over its channels).
struct TrackKey {
  double time = 0.0;
  std::vector<double> value{};
  Interpolation interpolation = Interpolation::kBezier;
  EasingMode easing = EasingMode::kAuto;
  EasingParameters easing_parameters{};
  HandleType left_type = HandleType::kAutoClamped;
  HandleType right_type = HandleType::kAutoClamped;
  double left_handle_time = 0.0;  ///< Free / aligned handles: time (seconds).
  double right_handle_time = 0.0;
  std::vector<double> left_handle_value{};  ///< Free / aligned handles: empty or the width.
  std::vector<double> right_handle_value{};
  double tension = 0.0;              ///< kCardinal, kKochanekBartels.
  double continuity = 0.0;           ///< kKochanekBartels.
  double bias = 0.0;                 ///< kKochanekBartels.
  std::vector<double> tangent_in{};  ///< kHermite: empty (zero) or the width.
  std::vector<double> tangent_out{};
};

/// Editable description of a track.
struct TrackDesc {
  std::string name{};  ///< Target path, e.g. "LeftArm.rotation" (see clip.hpp).
  TrackType type = TrackType::kScalar;
  Extrapolation extrapolation = Extrapolation::kConstant;
  /// How auto handles are computed (fcurve.hpp). Applies to the per-component curves (scalar,
  /// vectors, colour, points, a transform's translation); normal and quaternion tracks, which
  /// interpolate on the sphere without handles, take only kNone.
  AutoSmoothing auto_smoothing = AutoSmoothing::kNone;
  std::vector<TrackKey> keys{};
  ColorOptions color{};  ///< kColor only.
};

/// A validated, immutable track. Cheap to copy (shares its built data).
class Track {
 public:
  /// Validates the description and builds the interpolants. Fails with kInvalidArgument naming
  /// the key when: there are no keys; times are not finite and strictly increasing; a value,
  /// handle or tangent has the wrong width or a non-finite number; a vector width is not fixed by
  /// the type (points: a multiple of 3, the same for every key; colour: 3 or 4); a normal or
  /// quaternion is zero; two consecutive normals are opposite (no shortest arc); an interpolation
  /// does not apply to the type (squad or spline on a non-rotation); repeating extrapolation is
  /// asked of a normal, quaternion or transform track (only constant and linear extrapolation
  /// apply to those; linear continues the end segment's rate); auto smoothing is asked of a normal
  /// or quaternion track.
  [[nodiscard]] static core::Result<Track> build(TrackDesc desc);

  /// Number of doubles a value occupies.
  [[nodiscard]] std::size_t width() const noexcept { return width_; }
  [[nodiscard]] TrackType type() const noexcept { return type_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] Extrapolation extrapolation() const noexcept { return extrapolation_; }
  /// First and last key times (seconds).
  [[nodiscard]] double front_time() const noexcept { return times_.front(); }
  [[nodiscard]] double back_time() const noexcept { return times_.back(); }
  /// Key times (seconds).
  [[nodiscard]] std::span<const double> times() const noexcept { return times_; }
  /// The description it was built from (keys as given, normals and quaternions normalised).
  [[nodiscard]] const TrackDesc& desc() const noexcept;

  /// Value at time t (seconds) into `out` (size ≥ width(); precondition). O(log keys).
  void evaluate(double t, std::span<double> out) const noexcept;
  /// Value at time t starting the key search at `cursor` (updated): O(1) for sequential times.
  void evaluate(double t, std::span<double> out, SegmentCursor& cursor) const noexcept;

  struct Impl;  // defined in src/curve/track_impl.hpp

 private:
  Track() = default;
  std::shared_ptr<const Impl> impl_;
  std::vector<double> times_;
  std::string name_;
  TrackType type_ = TrackType::kScalar;
  Extrapolation extrapolation_ = Extrapolation::kConstant;
  std::size_t width_ = 1;
};

/// The width a type fixes (0 for kColor and kPoints, which take it from the keys).
[[nodiscard]] std::size_t fixed_width(TrackType type) noexcept;
/// "scalar", "vec2", "vec3", "vec4", "color", "normal", "quaternion", "transform", "points".
[[nodiscard]] std::string_view to_string(TrackType type) noexcept;
[[nodiscard]] core::Result<TrackType> parse_track_type(std::string_view name);
/// "linear", "srgb".
[[nodiscard]] std::string_view to_string(ColorEncoding encoding) noexcept;
[[nodiscard]] core::Result<ColorEncoding> parse_color_encoding(std::string_view name);

/// sRGB transfer function (IEC 61966-2-1): encoded → linear light, and back. Values outside
/// [0, 1] are extended by odd symmetry.
[[nodiscard]] double srgb_to_linear(double encoded) noexcept;
[[nodiscard]] double linear_to_srgb(double linear) noexcept;

}  // namespace kinema::curve
