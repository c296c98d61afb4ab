#pragma once
/// @file
/// A scalar animation curve with Blender's keyframe model (an "F-curve"): keys with per-key
/// interpolation to the next key (constant, linear, Bézier, or one of the easing families), Bézier
/// handles of types free / aligned / vector / auto / auto-clamped computed as Blender 3.4 computes
/// them (in either of its auto-handle smoothing modes), and constant, linear or repeating
/// extrapolation. Checked against Blender 3.4 by tests/oracle/blender_fcurve.py.
///
/// Description → built model: fill an `FCurveDesc`, `FCurve::build` validates it once and computes
/// the handles; evaluation then never fails. Times in seconds, values in the property's unit.

#include <span>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/curve/easing.hpp"
#include "kinema/math/types.hpp"

namespace kinema::curve {

/// How a key interpolates towards the next key: Blender's keyframe "Interpolation Mode"
/// (constant, linear, Bézier, the easing families), then the cubic Hermite family, whose segments
/// are cubics in time with tangents from the neighbouring keys:
/// - kCatmullRom: tangent (p[k+1] − p[k−1]) / (t[k+1] − t[k−1]) (the uniform Catmull-Rom spline
///   when keys are evenly spaced);
/// - kCentripetal: Catmull-Rom with knots spaced by √(chord length) (no cusps or self-loops in the
///   value space; Yuksel et al. 2011), mapped linearly onto the keys' times;
/// - kCardinal: Catmull-Rom tangents scaled by (1 − tension);
/// - kKochanekBartels: tension, continuity and bias per key (Kochanek & Bartels 1984, with their
///   correction for unequal key spacing);
/// - kHermite: the key's explicit `tangent_out` and the next key's `tangent_in`.
/// End keys of the family use the chord slope of their one segment (times 1 − tension).
/// kSquad and kSpline are rotation interpolations (quaternion and transform tracks only; see
/// track.hpp): Shoemake's squad, and the C² rotation spline through the keys.
enum class Interpolation {
  kConstant,
  kLinear,
  kBezier,
  kSine,
  kQuad,
  kCubic,
  kQuart,
  kQuint,
  kExpo,
  kCirc,
  kBack,
  kBounce,
  kElastic,
  kCatmullRom,
  kCentripetal,
  kCardinal,
  kKochanekBartels,
  kHermite,
  kSquad,
  kSpline,
};

/// Bézier handle types (Blender's names: FREE, ALIGNED, VECTOR, AUTO, AUTO_CLAMPED).
enum class HandleType { kFree, kAligned, kVector, kAuto, kAutoClamped };

/// What the curve does before the first and after the last key.
enum class Extrapolation {
  kConstant,      ///< Hold the end key's value.
  kLinear,        ///< Continue along the end handle (Bézier keys) or the end segment's slope.
  kCyclic,        ///< Repeat the key range (Blender's Cycles modifier, "Repeat").
  kCyclicOffset,  ///< Repeat, each cycle shifted by last − first value ("Repeat with Offset").
};

/// How auto and auto-clamped handles are computed: Blender's per-curve "Auto Handle Smoothing".
enum class AutoSmoothing {
  /// Each key's handles from its two neighbours alone (Blender's 'NONE'; its only mode before 2.8).
  kNone,
  /// Blender's 'CONT_ACCEL', the default of curves created in Blender 2.8 and later: the handle
  /// heights of each run of keys with free-moving auto handles are solved together (a tridiagonal
  /// system) so that the second derivative is continuous through the run's interior keys, within
  /// the auto-clamped limits. A run ends at any key that is not auto on both sides or whose auto
  /// handles are held flat (an auto-clamped extremum, an end key eased by constant
  /// extrapolation); at a run's end a vector handle, or a free auto handle at an end of the curve,
  /// is solved with it (zero acceleration there), any other end handle stays and sets the
  /// boundary. The auto handles take a third of their interval in time, so time is linear in the
  /// curve parameter and an all-auto run is a C² cubic spline (natural at free ends, periodic when
  /// the curve repeats and every key is auto). See docs/curve.md.
  kContinuousAcceleration,
};

/// One key. Handles are (time, value) points; free and aligned handles are inputs, the others are
/// computed by FCurve::build. An aligned handle is re-pointed away from the other handle, keeping
/// its length, unless the other one is free (then both stay as given, as in Blender); of two
/// aligned handles the right one leads.
struct Key {
  double time = 0.0;
  double value = 0.0;
  Interpolation interpolation = Interpolation::kBezier;
  EasingMode easing = EasingMode::kAuto;
  EasingParameters easing_parameters{};
  HandleType left_type = HandleType::kAutoClamped;
  HandleType right_type = HandleType::kAutoClamped;
  math::Vec2 left_handle = math::Vec2::Zero();
  math::Vec2 right_handle = math::Vec2::Zero();
  double tension = 0.0;  ///< kCardinal, kKochanekBartels: 1 tight … 0 Catmull-Rom … −1 round.
  double continuity = 0.0;   ///< kKochanekBartels: 0 smooth; ±1 corners.
  double bias = 0.0;         ///< kKochanekBartels: +1 overshoot after the key, −1 before.
  double tangent_in = 0.0;   ///< kHermite: slope arriving at the key (value per second).
  double tangent_out = 0.0;  ///< kHermite: slope leaving the key (value per second).
};

/// Editable description of a curve.
struct FCurveDesc {
  std::vector<Key> keys;
  Extrapolation extrapolation = Extrapolation::kConstant;
  AutoSmoothing auto_smoothing = AutoSmoothing::kNone;
};

/// Remembers the segment of the last evaluation, so that sampling at increasing (or slowly
/// changing) times costs O(1) instead of a binary search. One per curve and caller; plain data.
struct SegmentCursor {
  std::size_t segment = 0;
};

/// A validated, immutable curve. For the Hermite family the handles are set to the equivalent
/// Bézier handles (a third of the segment along the tangent), so keys() shows the curve's shape.
class FCurve {
 public:
  /// Validates (at least one key; finite, strictly increasing times; finite values, handles and
  /// parameters; no rotation-only interpolation) and computes the handles. Fails with
  /// kInvalidArgument naming the key.
  [[nodiscard]] static core::Result<FCurve> build(FCurveDesc desc);

  /// Value at time t (seconds). O(log keys) (binary search).
  [[nodiscard]] double evaluate(double t) const noexcept;
  /// Value at time t, starting the segment search at `cursor` (updated): O(1) for sequential
  /// sampling. Same result as evaluate(t).
  [[nodiscard]] double evaluate(double t, SegmentCursor& cursor) const noexcept;
  /// Values at many times into `out` (same size; precondition), sequentially with one cursor.
  /// No allocation.
  void evaluate(std::span<const double> times, std::span<double> out) const noexcept;

  /// The keys with their final handles.
  [[nodiscard]] std::span<const Key> keys() const noexcept { return keys_; }
  [[nodiscard]] Extrapolation extrapolation() const noexcept { return extrapolation_; }
  [[nodiscard]] AutoSmoothing auto_smoothing() const noexcept { return auto_smoothing_; }

 private:
  // Per segment: the Bézier time and value cubics in power form, c0 + c1 u + c2 u² + c3 u³
  // (after the handle shortening), prepared once at build time.
  struct Cubic {
    double c0, c1, c2, c3;
  };
  struct Segment {
    Cubic time;
    Cubic value;
  };

  FCurve() = default;
  [[nodiscard]] std::size_t segment_of(double t) const noexcept;  // t strictly inside the key range
  [[nodiscard]] double evaluate_inside(std::size_t segment, double t) const noexcept;
  [[nodiscard]] double evaluate_outside(double t) const noexcept;  // also t at the end keys
  [[nodiscard]] double evaluate_segment(std::size_t i, double t) const noexcept;

  std::vector<Key> keys_;
  std::vector<double> times_;      // keys_[i].time, contiguous for the search
  std::vector<Segment> segments_;  // one per key interval (used by Bézier segments)
  Extrapolation extrapolation_ = Extrapolation::kConstant;
  AutoSmoothing auto_smoothing_ = AutoSmoothing::kNone;
};

/// Names as in Blender's Python API, lower case: "constant", "linear", "bezier", "sine", …, then
/// "catmull_rom", "centripetal", "cardinal", "kochanek_bartels", "hermite", "squad", "spline".
[[nodiscard]] std::string_view to_string(Interpolation interpolation) noexcept;
[[nodiscard]] core::Result<Interpolation> parse_interpolation(std::string_view name);
/// "free", "aligned", "vector", "auto", "auto_clamped".
[[nodiscard]] std::string_view to_string(HandleType type) noexcept;
[[nodiscard]] core::Result<HandleType> parse_handle_type(std::string_view name);
/// "constant", "linear", "cyclic", "cyclic_offset".
[[nodiscard]] std::string_view to_string(Extrapolation extrapolation) noexcept;
[[nodiscard]] core::Result<Extrapolation> parse_extrapolation(std::string_view name);
/// "none", "continuous_acceleration".
[[nodiscard]] std::string_view to_string(AutoSmoothing smoothing) noexcept;
[[nodiscard]] core::Result<AutoSmoothing> parse_auto_smoothing(std::string_view name);

}  // namespace kinema::curve
