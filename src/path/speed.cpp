#include "kinema/path/speed.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "kinema/math/types.hpp"

namespace kinema::path {
namespace {

bool positive(double x) { return x > 0.0 && std::isfinite(x); }

// Trapezoid with acceleration a over [0, ta], cruise v, deceleration over [T − td, T]; fraction
// of the way at time t.
double ramps_fraction(const ConstantAccelerationRamps& r, double t) {
  const double T = r.duration, ta = r.accelerate, td = r.decelerate;
  const double v = 1.0 / (T - 0.5 * (ta + td));  // cruise speed for unit length
  if (t <= ta) return ta > 0.0 ? 0.5 * v * t * t / ta : v * t;
  const double after_ramp = 0.5 * v * ta;
  if (t <= T - td) return after_ramp + v * (t - ta);
  const double left = T - t;  // time to the end
  return td > 0.0 ? 1.0 - 0.5 * v * left * left / td : 1.0 - v * left;
}

}  // namespace

core::Result<void> validate(const SpeedProfile& profile) {
  return std::visit(
      [](const auto& p) -> core::Result<void> {
        using P = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<P, KeyedDistance>) {
          if (p.track.type() != curve::TrackType::kScalar) {
            return core::invalid_argument(fmt::format("a distance track is scalar, not {}",
                                                      curve::to_string(p.track.type())));
          }
          return core::ok();
        } else {
          if (!positive(p.duration))
            return core::invalid_argument(
                fmt::format("duration {} s must be positive", p.duration));
          if constexpr (std::is_same_v<P, ConstantAccelerationRamps>) {
            if (!(p.accelerate >= 0.0) || !(p.decelerate >= 0.0) ||
                p.accelerate + p.decelerate > p.duration) {
              return core::invalid_argument(fmt::format("ramps of {} s and {} s do not fit in {} s",
                                                        p.accelerate, p.decelerate, p.duration));
            }
          }
          return core::ok();
        }
      },
      profile);
}

double distance_at(const SpeedProfile& profile, double t, double length) noexcept {
  const double fraction = std::visit(
      [t, length](const auto& p) -> double {
        using P = std::decay_t<decltype(p)>;
        if constexpr (std::is_same_v<P, KeyedDistance>) {
          double v = 0.0;
          p.track.evaluate(t, {&v, 1});
          return p.fraction ? v : (length > 0.0 ? v / length : 0.0);
        } else {
          const double x = std::clamp(t, 0.0, p.duration);
          if constexpr (std::is_same_v<P, ConstantSpeed>) return x / p.duration;
          if constexpr (std::is_same_v<P, SineEaseInOut>)
            return 0.5 * (1.0 - std::cos(math::kPi * x / p.duration));
          if constexpr (std::is_same_v<P, ConstantAccelerationRamps>) return ramps_fraction(p, x);
        }
      },
      profile);
  return std::clamp(fraction, 0.0, 1.0) * length;
}

}  // namespace kinema::path
