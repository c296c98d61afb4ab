#include "hermite.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace kinema::curve::detail {
namespace {

double distance(std::span<const double> values, std::size_t dimension, std::size_t a,
                std::size_t b) {
  double sum = 0.0;
  for (std::size_t c = 0; c < dimension; ++c) {
    const double d = values[b * dimension + c] - values[a * dimension + c];
    sum += d * d;
  }
  return std::sqrt(sum);
}

// Tangent (value per second) at key k by `rule`, for the segment leaving k (outgoing) or the one
// arriving at k (incoming).
void key_tangent(std::span<const Key> keys, std::span<const double> values, std::size_t dimension,
                 std::size_t k, Interpolation rule, bool outgoing, std::span<double> m) {
  const std::size_t n = keys.size();
  const Key& key = keys[k];
  double tension = 0.0, continuity = 0.0, bias = 0.0;
  if (rule == Interpolation::kCardinal) tension = key.tension;
  if (rule == Interpolation::kKochanekBartels) {
    tension = key.tension;
    continuity = key.continuity;
    bias = key.bias;
  }
  const auto p = [&](std::size_t i, std::size_t c) { return values[i * dimension + c]; };
  if (k == 0 || k + 1 == n) {
    // An end key has one neighbour: the chord slope of its only segment (scaled by the tension).
    const std::size_t a = k == 0 ? 0 : k - 1;
    const double dt = keys[a + 1].time - keys[a].time;
    for (std::size_t c = 0; c < dimension; ++c)
      m[c] = (1.0 - tension) * (p(a + 1, c) - p(a, c)) / dt;
    return;
  }
  const double dt0 = key.time - keys[k - 1].time;
  const double dt1 = keys[k + 1].time - key.time;
  if (rule == Interpolation::kCentripetal) {
    // Barry–Goldman's derivative of the Catmull-Rom curve with knots spaced by the square root of
    // the chord length (Yuksel, Schaefer, Keyser 2011), then converted from the knot parameter to
    // time on the segment in question. A zero chord gets the smallest positive spacing: its
    // difference is exactly zero, so its terms vanish.
    constexpr double kFloor = std::numeric_limits<double>::min();
    const double tau0 = std::max(std::sqrt(distance(values, dimension, k - 1, k)), kFloor);
    const double tau1 = std::max(std::sqrt(distance(values, dimension, k, k + 1)), kFloor);
    const double to_time = outgoing ? tau1 / dt1 : tau0 / dt0;
    for (std::size_t c = 0; c < dimension; ++c) {
      const double d0 = p(k, c) - p(k - 1, c);
      const double d1 = p(k + 1, c) - p(k, c);
      m[c] = (d0 / tau0 - (d0 + d1) / (tau0 + tau1) + d1 / tau1) * to_time;
    }
    return;
  }
  // Kochanek–Bartels (1984) with their correction for unequal key spacing, as slopes in time;
  // tension = continuity = bias = 0 is Catmull-Rom's (p[k+1] - p[k-1]) / (t[k+1] - t[k-1]).
  const double w0 =
      outgoing ? (1.0 + bias) * (1.0 + continuity) : (1.0 + bias) * (1.0 - continuity);
  const double w1 =
      outgoing ? (1.0 - bias) * (1.0 - continuity) : (1.0 - bias) * (1.0 + continuity);
  const double scale = (1.0 - tension) / (dt0 + dt1);
  for (std::size_t c = 0; c < dimension; ++c) {
    m[c] = scale * (w0 * (p(k, c) - p(k - 1, c)) + w1 * (p(k + 1, c) - p(k, c)));
  }
}

}  // namespace

void hermite_segment_tangents(std::span<const Key> keys, std::span<const double> values,
                              std::size_t dimension, std::size_t i,
                              std::span<const double> explicit_out,
                              std::span<const double> explicit_in, std::span<double> out_at_start,
                              std::span<double> in_at_end) {
  const Interpolation rule = keys[i].interpolation;
  if (rule == Interpolation::kHermite) {
    std::copy_n(explicit_out.begin() + static_cast<std::ptrdiff_t>(i * dimension), dimension,
                out_at_start.begin());
    std::copy_n(explicit_in.begin() + static_cast<std::ptrdiff_t>((i + 1) * dimension), dimension,
                in_at_end.begin());
    return;
  }
  key_tangent(keys, values, dimension, i, rule, true, out_at_start);
  key_tangent(keys, values, dimension, i + 1, rule, false, in_at_end);
}

}  // namespace kinema::curve::detail
