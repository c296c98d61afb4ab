#include "kinema/path/camera.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "kinema/math/interpolation.hpp"

namespace kinema::path {
namespace {

using math::Quat;
using math::Vec3;

// P at arc length s, continued along the end tangents outside [0, L].
Vec3 point_at(const ArcLength& path, double s) {
  const double length = path.total();
  const double clamped = std::clamp(s, 0.0, length);
  const CurvePoint p = path.curve().evaluate(path.parameter_at(clamped));
  if (s == clamped || !(p.d1.norm() > 0.0)) return p.position;
  return p.position + (s - clamped) * p.d1.normalized();
}

Vec3 any_perpendicular(const Vec3& z) {
  const Vec3 helper = std::abs(z.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return (helper - helper.dot(z) * z).normalized();
}

}  // namespace

core::Result<void> CameraOptions::validate() const {
  const CameraOptions& o = *this;
  if (const auto* object = std::get_if<CoiObject>(&o.target);
      object != nullptr && object->centre.type() != curve::TrackType::kVec3) {
    return core::invalid_argument("a moving centre of interest is a vec3 track");
  }
  if (const auto* b = std::get_if<CoiBarycentre>(&o.target);
      b != nullptr && (b->count == 0 || !(b->spacing > 0.0))) {
    return core::invalid_argument("a barycentre needs a positive count and spacing");
  }
  if (const auto* q = std::get_if<CoiSequence>(&o.target); q != nullptr) {
    if (q->points.empty() || q->switch_times.size() + 1 != q->points.size()) {
      return core::invalid_argument(
          fmt::format("a COI sequence of {} points needs {} switch times, not {}", q->points.size(),
                      q->points.empty() ? 0 : q->points.size() - 1, q->switch_times.size()));
    }
    if (!std::is_sorted(q->switch_times.begin(), q->switch_times.end()) ||
        !(q->transition_s >= 0.0)) {
      return core::invalid_argument("COI switch times must increase and the transition be ≥ 0");
    }
  }
  if (o.focal_length_m && o.focal_length_m->type() != curve::TrackType::kScalar)
    return core::invalid_argument("the focal length is a scalar track");
  if (!o.up.allFinite() || o.up.norm() == 0.0)
    return core::invalid_argument("the up vector must be finite and non-zero");
  if (!(o.max_angular_speed_rad_s > 0.0))
    return core::invalid_argument("the angular speed limit must be positive");
  return core::ok();
}

core::Result<std::vector<CameraFrame>> camera_frames(const ArcLength& path,
                                                     std::span<const double> times,
                                                     const SpeedProfile& speed,
                                                     const CameraOptions& options) {
  if (auto v = validate(speed); !v) return v.error();
  if (auto v = options.validate(); !v) return v.error();
  const double length = path.total();
  std::vector<CameraFrame> out;
  out.reserve(times.size());
  for (std::size_t i = 0; i < times.size(); ++i) {
    CameraFrame c;
    c.t = times[i];
    const double s = distance_at(speed, c.t, length);
    PathFrame& f = c.frame;
    f.s = s;
    f.u = path.parameter_at(s);
    const CurvePoint p = path.curve().evaluate(f.u);
    f.position = p.position;
    const double sp = p.d1.norm();
    f.curvature = sp > 0.0 ? p.d1.cross(p.d2).norm() / (sp * sp * sp) : 0.0;
    Vec3 up = options.up.normalized();
    c.centre_of_interest = std::visit(
        [&](const auto& target) -> Vec3 {
          using T = std::decay_t<decltype(target)>;
          if constexpr (std::is_same_v<T, CoiFixed>) {
            return target.point;
          } else if constexpr (std::is_same_v<T, CoiObject>) {
            double v[3];
            target.centre.evaluate(c.t, v);
            return {v[0], v[1], v[2]};
          } else if constexpr (std::is_same_v<T, CoiLookAhead>) {
            return point_at(path, s + target.distance);
          } else if constexpr (std::is_same_v<T, CoiBarycentre>) {
            Vec3 sum = Vec3::Zero();
            for (std::size_t k = 1; k <= target.count; ++k)
              sum += point_at(path, s + static_cast<double>(k) * target.spacing);
            return sum / static_cast<double>(target.count);
          } else if constexpr (std::is_same_v<T, CoiCurves>) {
            const double fraction = length > 0.0 ? s / length : 0.0;
            if (target.up) up = point_at(*target.up, fraction * target.up->total()) - f.position;
            return point_at(target.coi, fraction * target.coi.total());
          } else {
            std::size_t k = 0;
            while (k < target.switch_times.size() && c.t >= target.switch_times[k]) ++k;
            if (k == 0) return target.points[0];
            const double into = c.t - target.switch_times[k - 1];
            if (target.transition_s <= 0.0 || into >= target.transition_s) return target.points[k];
            const double e = 0.5 * (1.0 - std::cos(math::kPi * into / target.transition_s));
            return Vec3(target.points[k - 1] + e * (target.points[k] - target.points[k - 1]));
          }
        },
        options.target);
    // View direction, with the documented fallbacks.
    Vec3 view = c.centre_of_interest - f.position;
    const double scale = 1.0 + f.position.norm() + c.centre_of_interest.norm();
    if (!(view.norm() > 1e-12 * scale) || !view.allFinite()) {
      f.flags |= kFrameCoiAtCamera;
      view = !out.empty() ? Vec3(out.back().frame.rotation.toRotationMatrix().col(2))
                          : (sp > 0.0 ? Vec3(p.d1 / sp) : Vec3::UnitX());
    }
    const Vec3 z = view.normalized();
    Vec3 y = up - up.dot(z) * z;
    if (!(y.norm() > 1e-9 * std::max(up.norm(), 1e-300)) || !y.allFinite()) {
      f.flags |= kFrameViewAlongUp;
      const Vec3 previous = !out.empty() ? Vec3(out.back().frame.rotation.toRotationMatrix().col(1))
                                         : any_perpendicular(z);
      y = previous - previous.dot(z) * z;
      if (!(y.norm() > 1e-12)) y = any_perpendicular(z);
    }
    y.normalize();
    math::Mat3 m;
    m.col(0) = y.cross(z);
    m.col(1) = y;
    m.col(2) = z;
    Quat q = Quat(m).normalized();
    if (options.tilt_rad != 0.0)
      q = (q * Quat(Eigen::AngleAxisd(options.tilt_rad, Vec3::UnitZ()))).normalized();
    if (!out.empty() && std::isfinite(options.max_angular_speed_rad_s)) {
      const Quat& previous = out.back().frame.rotation;
      const double angle = previous.angularDistance(q);
      const double allowed = options.max_angular_speed_rad_s * std::max(0.0, c.t - out.back().t);
      if (angle > allowed) {
        q = math::slerp(previous, q, allowed / angle);
        f.flags |= kFrameSpeedLimited;
      }
    }
    f.rotation = q;
    if (options.focal_length_m) {
      options.focal_length_m->evaluate(c.t, {&c.focal_length_m, 1});
    }
    c.horizontal_fov_rad = c.focal_length_m > 0.0
                               ? 2.0 * std::atan(options.sensor_width_m / (2.0 * c.focal_length_m))
                               : math::kPi;
    out.push_back(c);
  }
  return out;
}

}  // namespace kinema::path
