#include "kinema/curve/fcurve.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "hermite.hpp"
#include "names.hpp"
#include "segments.hpp"
#include "smoothing.hpp"

namespace kinema::curve {
namespace {

using math::Vec2;

constexpr std::array<std::string_view, 20> kInterpolationNames{"constant",
                                                               "linear",
                                                               "bezier",
                                                               "sine",
                                                               "quad",
                                                               "cubic",
                                                               "quart",
                                                               "quint",
                                                               "expo",
                                                               "circ",
                                                               "back",
                                                               "bounce",
                                                               "elastic",
                                                               "catmull_rom",
                                                               "centripetal",
                                                               "cardinal",
                                                               "kochanek_bartels",
                                                               "hermite",
                                                               "squad",
                                                               "spline"};
constexpr std::array<std::string_view, 5> kHandleNames{"free", "aligned", "vector", "auto",
                                                       "auto_clamped"};
constexpr std::array<std::string_view, 4> kExtrapolationNames{"constant", "linear", "cyclic",
                                                              "cyclic_offset"};
constexpr std::array<std::string_view, 2> kAutoSmoothingNames{"none", "continuous_acceleration"};

bool is_auto(HandleType h) noexcept {
  return h == HandleType::kAuto || h == HandleType::kAutoClamped;
}

using detail::repeats;

// Auto, vector and aligned handles of key `k` from its neighbours (Blender's handle calculation
// for F-curves: handle lengths measured along time, the 2.5614 smoothing factor, a 5:1 limit on the
// ratio of the neighbouring intervals, and auto-clamped handles kept flat at extrema and inside the
// neighbours' values). With continuous-acceleration smoothing the auto handles are instead a third
// of their interval long in time, without the 5:1 limit (the second pass then sets their
// heights). Returns true when an auto-clamped handle was flattened at an extremum.
bool compute_handles(Key& key, const Key* prev, const Key* next, bool smoothing) {
  bool locked = false;
  const Vec2 p2(key.time, key.value);
  Vec2 p1 = prev != nullptr ? Vec2(prev->time, prev->value) : Vec2::Zero();
  Vec2 p3 = next != nullptr ? Vec2(next->time, next->value) : Vec2::Zero();
  if (prev == nullptr) p1 = next != nullptr ? Vec2(2.0 * p2 - p3) : Vec2(p2 - Vec2(1.0, 0.0));
  if (next == nullptr) p3 = 2.0 * p2 - p1;
  const Vec2 dvec_a = p2 - p1;
  const Vec2 dvec_b = p3 - p2;
  double len_a = dvec_a.x() != 0.0 ? dvec_a.x() : 1.0;
  double len_b = dvec_b.x() != 0.0 ? dvec_b.x() : 1.0;
  Vec2& left = key.left_handle;
  Vec2& right = key.right_handle;
  if (is_auto(key.left_type) || is_auto(key.right_type)) {
    const Vec2 tvec = dvec_b / len_b + dvec_a / len_a;
    // tvec.x() is 2 when both intervals are non-empty: a length of 6 makes each auto handle a
    // third of its interval.
    const double len = smoothing ? 6.0 : tvec.x() * 2.5614;
    if (len != 0.0) {
      bool left_violate = false;
      bool right_violate = false;
      if (!smoothing) {
        len_a = std::min(len_a, 5.0 * len_b);
        len_b = std::min(len_b, 5.0 * len_a);
      }
      // Auto-clamped handles look at the neighbours' values: at an extremum they lie flat,
      // elsewhere they may not pass a neighbour's value.
      const bool clamp = prev != nullptr && next != nullptr;
      const double ydiff1 = clamp ? prev->value - key.value : 0.0;
      const double ydiff2 = clamp ? next->value - key.value : 0.0;
      const bool extremum = (ydiff1 <= 0.0 && ydiff2 <= 0.0) || (ydiff1 >= 0.0 && ydiff2 >= 0.0);
      if (is_auto(key.left_type)) {
        left = p2 - tvec * (len_a / len);
        if (key.left_type == HandleType::kAutoClamped && clamp) {
          if (extremum) {
            left.y() = key.value;  // extremum: flat
            locked = true;
          } else if (ydiff1 <= 0.0 ? prev->value > left.y() : prev->value < left.y()) {
            left.y() = prev->value;  // not beyond the previous key's value
            left_violate = true;
          }
        }
      }
      if (is_auto(key.right_type)) {
        right = p2 + tvec * (len_b / len);
        if (key.right_type == HandleType::kAutoClamped && clamp) {
          if (extremum) {
            right.y() = key.value;
            locked = true;
          } else if (ydiff1 <= 0.0 ? next->value < right.y() : next->value > right.y()) {
            right.y() = next->value;
            right_violate = true;
          }
        }
      }
      if (left_violate || right_violate) {
        // Keep the two handles on one line through the key.
        const double h1_x = left.x() - p2.x();
        const double h2_x = p2.x() - right.x();
        if (left_violate) {
          right.y() = p2.y() + ((p2.y() - left.y()) / h1_x) * h2_x;
        } else {
          left.y() = p2.y() + ((p2.y() - right.y()) / h2_x) * h1_x;
        }
      }
    }
  }
  if (key.left_type == HandleType::kVector) left = p2 - dvec_a / 3.0;
  if (key.right_type == HandleType::kVector) right = p2 + dvec_b / 3.0;
  // An aligned handle keeps its length and points away from the other handle, unless that one is
  // free (then both stay as given, as in Blender). Of two aligned handles the right one leads.
  const auto leads = [](HandleType h) { return h != HandleType::kFree; };
  if (key.left_type == HandleType::kAligned && leads(key.right_type)) {
    const double own = (p2 - left).norm();
    const double other = (right - p2).norm();
    if (other > 1e-12) left = p2 + (p2 - right) * (own / other);
  }
  if (key.right_type == HandleType::kAligned && leads(key.left_type)) {
    const double own = (right - p2).norm();
    const double other = (p2 - left).norm();
    if (other > 1e-12) right = p2 + (p2 - left) * (own / other);
  }
  return locked;
}

// Power-form coefficients of the cubic Bézier with control values p0…p3.
std::array<double, 4> power_form(double p0, double p1, double p2, double p3) noexcept {
  return {p0, 3.0 * (p1 - p0), 3.0 * (p0 - 2.0 * p1 + p2), p3 - p0 + 3.0 * (p1 - p2)};
}

core::Error key_error(std::size_t i, const std::string& what) {
  return core::invalid_argument(fmt::format("key {}: {}", i, what));
}

}  // namespace

core::Result<FCurve> FCurve::build(FCurveDesc desc) {
  if (desc.keys.empty()) {
    return core::invalid_argument("an F-curve needs at least one key");
  }
  for (std::size_t i = 0; i < desc.keys.size(); ++i) {
    const Key& k = desc.keys[i];
    if (!std::isfinite(k.time) || !std::isfinite(k.value))
      return key_error(i, "time and value must be finite");
    if (!k.left_handle.allFinite() || !k.right_handle.allFinite())
      return key_error(i, "handles must be finite");
    if (!std::isfinite(k.tension) || !std::isfinite(k.continuity) || !std::isfinite(k.bias) ||
        !std::isfinite(k.tangent_in) || !std::isfinite(k.tangent_out)) {
      return key_error(i, "tension, continuity, bias and tangents must be finite");
    }
    if (k.interpolation == Interpolation::kSquad || k.interpolation == Interpolation::kSpline) {
      return key_error(i, fmt::format("'{}' interpolates rotations; a scalar curve takes bezier, "
                                      "catmull_rom or another scalar interpolation",
                                      to_string(k.interpolation)));
    }
    if (i > 0 && !(k.time > desc.keys[i - 1].time)) {
      return key_error(i, fmt::format("time {} does not come after the previous key's {}", k.time,
                                      desc.keys[i - 1].time));
    }
  }
  FCurve curve;
  curve.extrapolation_ = desc.extrapolation;
  curve.auto_smoothing_ = desc.auto_smoothing;
  const bool smoothing = desc.auto_smoothing == AutoSmoothing::kContinuousAcceleration;
  curve.keys_ = std::move(desc.keys);
  std::vector<Key>& keys = curve.keys_;
  const std::size_t n = keys.size();
  const bool repeating = repeats(curve.extrapolation_);
  // A repeating curve whose end keys both have auto handles treats the last key as the first one
  // shifted by a cycle: the end keys' neighbours come from the other end (as in Blender).
  const bool cyclic_handles = repeating && n >= 2 && is_auto(keys.front().left_type) &&
                              is_auto(keys.front().right_type) && is_auto(keys.back().left_type) &&
                              is_auto(keys.back().right_type);
  const double shift_time = keys.back().time - keys.front().time;
  const double shift_value = keys.back().value - keys.front().value;
  Key before_first, after_last;
  if (cyclic_handles) {
    before_first = keys[n - 2];
    before_first.time -= shift_time;
    before_first.value -= shift_value;
    after_last = keys[1];
    after_last.time += shift_time;
    after_last.value += shift_value;
  }
  // held[i]: the first pass fixed key i's auto handles flat (the smoothing pass leaves them).
  std::vector<bool> held(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    Key& k = keys[i];
    // Handles stay on their side of the key in time.
    k.left_handle.x() = std::min(k.left_handle.x(), k.time);
    k.right_handle.x() = std::max(k.right_handle.x(), k.time);
    const Key* prev = i > 0 ? &keys[i - 1] : (cyclic_handles ? &before_first : nullptr);
    const Key* next = i + 1 < n ? &keys[i + 1] : (cyclic_handles ? &after_last : nullptr);
    held[i] = compute_handles(k, prev, next, smoothing);
    // Automatic ease in and out: the auto end keys of a held (or non-cyclic repeating) curve get
    // flat handles.
    if ((i == 0 || i + 1 == n) && is_auto(k.left_type) && is_auto(k.right_type) &&
        !cyclic_handles && (curve.extrapolation_ == Extrapolation::kConstant || repeating)) {
      k.left_handle.y() = k.value;
      k.right_handle.y() = k.value;
      held[i] = true;
    }
  }
  // Through a cycle the first and last keys are one point: if either end was held flat at an
  // extremum, both ends are (as in Blender).
  if (cyclic_handles && (held.front() || held.back())) {
    for (Key* k : {&keys.front(), &keys.back()})
      k->left_handle.y() = k->right_handle.y() = k->value;
    held.front() = held.back() = true;
  }
  if (smoothing && n >= 2) {
    detail::smooth_auto_handles(keys, held, cyclic_handles);
  }
  // Hermite-family segments: the tangents become the equivalent Bézier handles (a third of the
  // segment in time), which keeps time linear in the curve parameter.
  std::vector<double> values(n), tangents_in(n), tangents_out(n);
  for (std::size_t i = 0; i < n; ++i) {
    values[i] = keys[i].value;
    tangents_in[i] = keys[i].tangent_in;
    tangents_out[i] = keys[i].tangent_out;
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (!detail::is_hermite_family(keys[i].interpolation)) continue;
    double m0 = 0.0, m1 = 0.0;
    detail::hermite_segment_tangents(keys, values, 1, i, tangents_out, tangents_in, {&m0, 1},
                                     {&m1, 1});
    const double third = (keys[i + 1].time - keys[i].time) / 3.0;
    keys[i].right_handle = Vec2(keys[i].time + third, keys[i].value + m0 * third);
    keys[i + 1].left_handle = Vec2(keys[i + 1].time - third, keys[i + 1].value - m1 * third);
  }
  curve.times_.reserve(n);
  for (const Key& k : keys) curve.times_.push_back(k.time);
  curve.segments_.resize(n - 1);  // n ≥ 1 was checked
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Key& a = keys[i];
    const Key& b = keys[i + 1];
    // Handles longer in time than the segment are shortened along their direction, so that time
    // stays a monotonic function of the curve parameter (no loops).
    const double len = b.time - a.time;
    Vec2 h1 = a.right_handle;
    Vec2 h2 = b.left_handle;
    const Vec2 d1 = Vec2(a.time, a.value) - h1;
    const Vec2 d2 = Vec2(b.time, b.value) - h2;
    const double len1 = std::abs(d1.x());
    const double len2 = std::abs(d2.x());
    if (len1 > len) h1 = Vec2(a.time, a.value) - d1 * (len / len1);
    if (len2 > len) h2 = Vec2(b.time, b.value) - d2 * (len / len2);
    const auto x = power_form(a.time, h1.x(), h2.x(), b.time);
    const auto y = power_form(a.value, h1.y(), h2.y(), b.value);
    curve.segments_[i] = {{x[0], x[1], x[2], x[3]}, {y[0], y[1], y[2], y[3]}};
  }
  return curve;
}

std::size_t FCurve::segment_of(double t) const noexcept { return detail::segment_of(times_, t); }

double FCurve::evaluate_inside(std::size_t i, double t) const noexcept {
  return times_[i] == t ? keys_[i].value : evaluate_segment(i, t);
}

double FCurve::evaluate_outside(double t) const noexcept {
  if (t == times_.front()) return keys_.front().value;
  if (t == times_.back()) return keys_.back().value;
  if (repeats(extrapolation_) && keys_.size() >= 2 && std::isfinite(t)) {
    // Map t into the key range; with an offset, add one (last − first) per cycle travelled.
    const double first = times_.front();
    const double last = times_.back();
    const auto [inside, cycles] = detail::map_into_cycle(t, first, last);
    const double offset = extrapolation_ == Extrapolation::kCyclicOffset
                              ? cycles * (keys_.back().value - keys_.front().value)
                              : 0.0;
    if (!(inside > first && inside < last)) {
      return (inside <= first ? keys_.front().value : keys_.back().value) + offset;
    }
    return evaluate_inside(segment_of(inside), inside) + offset;
  }
  const bool before = t < times_.front();
  const Key& end = before ? keys_.front() : keys_.back();
  if (extrapolation_ != Extrapolation::kLinear || end.interpolation == Interpolation::kConstant ||
      keys_.size() == 1) {
    return end.value;
  }
  if (end.interpolation == Interpolation::kLinear) {
    const Key& neighbour = before ? keys_[1] : keys_[keys_.size() - 2];
    const double slope = (neighbour.value - end.value) / (neighbour.time - end.time);
    return end.value + slope * (t - end.time);
  }
  const Vec2& handle = before ? end.left_handle : end.right_handle;
  const double dx = end.time - handle.x();
  if (dx == 0.0) return end.value;
  return end.value + (end.value - handle.y()) / dx * (t - end.time);
}

double FCurve::evaluate(double t) const noexcept {
  if (!(t > times_.front() && t < times_.back())) return evaluate_outside(t);
  return evaluate_inside(segment_of(t), t);
}

double FCurve::evaluate(double t, SegmentCursor& cursor) const noexcept {
  if (!(t > times_.front() && t < times_.back())) return evaluate_outside(t);
  return evaluate_inside(detail::segment_of(times_, t, cursor), t);
}

void FCurve::evaluate(std::span<const double> times, std::span<double> out) const noexcept {
  SegmentCursor cursor;
  const std::size_t n = std::min(times.size(), out.size());
  for (std::size_t i = 0; i < n; ++i) out[i] = evaluate(times[i], cursor);
}

double FCurve::evaluate_segment(std::size_t i, double t) const noexcept {
  const Key& a = keys_[i];
  const Key& b = keys_[i + 1];
  switch (a.interpolation) {
    case Interpolation::kConstant:
      return a.value;
    case Interpolation::kLinear:
      return a.value + (b.value - a.value) * (t - a.time) / (b.time - a.time);
    case Interpolation::kBezier: {
      // Solve time(u) = t (monotonic on [0, 1]) by Newton steps guarded by bisection, from the
      // linear guess; then the value cubic at u.
      const Segment& s = segments_[i];
      const Cubic& x = s.time;
      double lo = 0.0, hi = 1.0;
      double u = (t - a.time) / (b.time - a.time);
      for (int iteration = 0; iteration < 50; ++iteration) {
        const double f = ((x.c3 * u + x.c2) * u + x.c1) * u + x.c0 - t;
        if (f == 0.0) break;
        if (f < 0.0)
          lo = u;
        else
          hi = u;
        const double df = (3.0 * x.c3 * u + 2.0 * x.c2) * u + x.c1;
        double next = df > 0.0 ? u - f / df : 0.5 * (lo + hi);
        if (!(next >= lo && next <= hi)) next = 0.5 * (lo + hi);
        const bool done = std::abs(next - u) <= 1e-15;
        u = next;
        if (done) break;
      }
      const Cubic& y = s.value;
      return ((y.c3 * u + y.c2) * u + y.c1) * u + y.c0;
    }
    case Interpolation::kCatmullRom:
    case Interpolation::kCentripetal:
    case Interpolation::kCardinal:
    case Interpolation::kKochanekBartels:
    case Interpolation::kHermite: {
      const double u = (t - a.time) / (b.time - a.time);
      const Cubic& y = segments_[i].value;
      return ((y.c3 * u + y.c2) * u + y.c1) * u + y.c0;
    }
    case Interpolation::kSquad:
    case Interpolation::kSpline:
      return a.value;  // rejected by build()
    default: {
      const auto function = static_cast<EasingFunction>(static_cast<int>(a.interpolation) -
                                                        static_cast<int>(Interpolation::kSine));
      return ease(function, a.easing, t - a.time, a.value, b.value - a.value, b.time - a.time,
                  a.easing_parameters);
    }
  }
}

std::string_view to_string(Interpolation interpolation) noexcept {
  return kInterpolationNames[static_cast<std::size_t>(interpolation)];
}
std::string_view to_string(HandleType type) noexcept {
  return kHandleNames[static_cast<std::size_t>(type)];
}
std::string_view to_string(Extrapolation extrapolation) noexcept {
  return kExtrapolationNames[static_cast<std::size_t>(extrapolation)];
}
std::string_view to_string(AutoSmoothing smoothing) noexcept {
  return kAutoSmoothingNames[static_cast<std::size_t>(smoothing)];
}

using detail::parse_name;

core::Result<Interpolation> parse_interpolation(std::string_view name) {
  return parse_name<Interpolation>(name, kInterpolationNames, "interpolation");
}
core::Result<HandleType> parse_handle_type(std::string_view name) {
  return parse_name<HandleType>(name, kHandleNames, "handle type");
}
core::Result<Extrapolation> parse_extrapolation(std::string_view name) {
  return parse_name<Extrapolation>(name, kExtrapolationNames, "extrapolation");
}
core::Result<AutoSmoothing> parse_auto_smoothing(std::string_view name) {
  return parse_name<AutoSmoothing>(name, kAutoSmoothingNames, "auto_smoothing");
}

}  // namespace kinema::curve
