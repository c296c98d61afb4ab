#include "kinema/path/frames.hpp"

#include <algorithm>
#include <cmath>

#include "kinema/math/swing_twist.hpp"

namespace kinema::path {
namespace {

using math::Quat;
using math::Vec3;

// The orthonormal frame with forward z and (approximately) up y, as world_from_body.
Quat frame_from_axes(const Vec3& z, const Vec3& up) {
  const Vec3 y = (up - up.dot(z) * z).normalized();
  const Vec3 x = y.cross(z);
  math::Mat3 m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = z;
  return Quat(m).normalized();
}

Vec3 axis(const Quat& q, int i) { return q.toRotationMatrix().col(i); }

// A unit vector perpendicular to z, as close to world +z as possible (+y if z is vertical).
Vec3 default_up(const Vec3& z) {
  const Vec3 world = std::abs(z.z()) < 0.999 ? Vec3::UnitZ() : Vec3::UnitY();
  return (world - world.dot(z) * z).normalized();
}

// Positions, unit tangents and curvatures at the samples (the previous tangent where P′ = 0).
struct Sampled {
  std::vector<double> u;
  std::vector<Vec3> position, tangent, binormal;  // binormal: P′ × P″ (unnormalised)
  std::vector<double> curvature;
  std::vector<std::uint32_t> flags;
};

Sampled sample(const ArcLength& path, std::span<const double> s) {
  Sampled out;
  const std::size_t n = s.size();
  out.u.resize(n);
  out.position.resize(n);
  out.tangent.resize(n);
  out.binormal.resize(n);
  out.curvature.resize(n);
  out.flags.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    out.u[i] = path.parameter_at(s[i]);
    const CurvePoint p = path.curve().evaluate(out.u[i]);
    out.position[i] = p.position;
    const double speed = p.d1.norm();
    out.binormal[i] = p.d1.cross(p.d2);
    if (speed > 0.0) {
      out.tangent[i] = p.d1 / speed;
      out.curvature[i] = out.binormal[i].norm() / (speed * speed * speed);
    } else {
      out.flags[i] |= kFrameNoTangent;
      out.tangent[i] = Vec3::Zero();
    }
  }
  // Fill missing tangents from the neighbours (the next one at the start, else the previous).
  for (std::size_t i = 0; i < n; ++i) {
    if ((out.flags[i] & kFrameNoTangent) == 0) continue;
    std::size_t j = i;
    while (j < n && (out.flags[j] & kFrameNoTangent) != 0) ++j;
    out.tangent[i] = i > 0 ? out.tangent[i - 1] : (j < n ? out.tangent[j] : Vec3::UnitX());
  }
  return out;
}

// Signed angle from a to b about unit axis n (a, b projected perpendicular to n).
double angle_about(const Vec3& a, const Vec3& b, const Vec3& n) {
  const Vec3 pa = a - a.dot(n) * n, pb = b - b.dot(n) * n;
  return std::atan2(pa.cross(pb).dot(n), pa.dot(pb));
}

Vec3 rotate_about(const Vec3& v, const Vec3& n, double angle) {
  return Eigen::AngleAxisd(angle, n) * v;
}

// Flags flips (x axis turned by more than 90°) and isolated jumps between consecutive frames.
void flag_discontinuities(std::vector<PathFrame>& frames, double jump_angle) {
  const std::size_t n = frames.size();
  std::vector<double> step(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    const Vec3 a = axis(frames[i - 1].rotation, 0), b = axis(frames[i].rotation, 0);
    step[i] = std::atan2(a.cross(b).norm(), a.dot(b));
  }
  for (std::size_t i = 1; i < n; ++i) {
    if (step[i] > math::kHalfPi) frames[i].flags |= kFrameFlip;
    const double around = std::max(step[i - 1], i + 1 < n ? step[i + 1] : 0.0);
    if (step[i] > jump_angle && step[i] > 4.0 * around) frames[i].flags |= kFrameCurvatureJump;
  }
}

std::vector<PathFrame> to_frames(const Sampled& d, std::span<const double> s,
                                 const std::vector<Vec3>& up) {
  std::vector<PathFrame> frames(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    PathFrame& f = frames[i];
    f.s = s[i];
    f.u = d.u[i];
    f.position = d.position[i];
    f.curvature = d.curvature[i];
    f.flags = d.flags[i];
    f.rotation = frame_from_axes(d.tangent[i], up[i]);
  }
  return frames;
}

// Double reflection from r0 (⟂ t0) along the samples.
std::vector<Vec3> double_reflection(const Sampled& d, const Vec3& r0) {
  const std::size_t n = d.position.size();
  std::vector<Vec3> r(n);
  if (n == 0) return r;
  r[0] = r0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Vec3 v1 = d.position[i + 1] - d.position[i];
    const double c1 = v1.squaredNorm();
    Vec3 r_left = r[i], t_left = d.tangent[i];
    if (c1 > 0.0) {
      r_left = r[i] - (2.0 / c1) * v1.dot(r[i]) * v1;
      t_left = d.tangent[i] - (2.0 / c1) * v1.dot(d.tangent[i]) * v1;
    }
    const Vec3 v2 = d.tangent[i + 1] - t_left;
    const double c2 = v2.squaredNorm();
    Vec3 next = c2 > 0.0 ? Vec3(r_left - (2.0 / c2) * v2.dot(r_left) * v2) : r_left;
    // Keep it exactly perpendicular and unit against rounding drift.
    next -= next.dot(d.tangent[i + 1]) * d.tangent[i + 1];
    r[i + 1] = next.norm() > 0.0 ? Vec3(next.normalized()) : default_up(d.tangent[i + 1]);
  }
  return r;
}

}  // namespace

std::vector<PathFrame> frenet_frames(const ArcLength& path, std::span<const double> s,
                                     const FrenetOptions& options) {
  const Sampled d = sample(path, s);
  const std::size_t n = s.size();
  const double threshold = options.straight_curvature / std::max(path.total(), 1e-300);
  std::vector<Vec3> x(n, Vec3::Zero());
  std::vector<bool> defined(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    if (d.curvature[i] > threshold && (d.flags[i] & kFrameNoTangent) == 0) {
      x[i] = d.binormal[i].normalized();
      defined[i] = true;
    }
  }
  std::vector<std::uint32_t> flags = d.flags;
  const bool any = std::find(defined.begin(), defined.end(), true) != defined.end();
  if (!any) {
    // Straight everywhere: no Frenet frame at all; carry a rotation-minimising one from world up.
    const std::vector<Vec3> r =
        double_reflection(d, n > 0 ? default_up(d.tangent[0]) : Vec3::UnitZ());
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = r[i].cross(d.tangent[i]);
      flags[i] |= kFrameStraight;
    }
  } else {
    // The lecture's fix for straight spans: rotate about the shared tangent from one end frame to
    // the other, by arc length.
    for (std::size_t i = 0; i < n;) {
      if (defined[i]) {
        ++i;
        continue;
      }
      std::size_t end = i;
      while (end < n && !defined[end]) ++end;
      const bool has_left = i > 0, has_right = end < n;
      for (std::size_t k = i; k < end; ++k) {
        Vec3 v;
        if (has_left && has_right) {
          const std::size_t a = i - 1, b = end;
          const double f = s[b] > s[a] ? (s[k] - s[a]) / (s[b] - s[a]) : 0.0;
          v = rotate_about(x[a], d.tangent[a], f * angle_about(x[a], x[b], d.tangent[a]));
        } else {
          v = has_left ? x[i - 1] : x[end];
        }
        v -= v.dot(d.tangent[k]) * d.tangent[k];
        x[k] = v.norm() > 0.0 ? Vec3(v.normalized()) : default_up(d.tangent[k]).cross(d.tangent[k]);
        flags[k] |= kFrameStraight;
      }
      i = end;
    }
  }
  std::vector<Vec3> up(n);
  for (std::size_t i = 0; i < n; ++i) up[i] = d.tangent[i].cross(x[i]);  // y = z × x
  Sampled with_flags = d;
  with_flags.flags = flags;
  std::vector<PathFrame> frames = to_frames(with_flags, s, up);
  flag_discontinuities(frames, options.jump_angle);
  return frames;
}

std::vector<PathFrame> rotation_minimising_frames(const ArcLength& path, std::span<const double> s,
                                                  const RmfOptions& options) {
  const Sampled d = sample(path, s);
  const std::size_t n = s.size();
  if (n == 0) return {};
  const Vec3& t0 = d.tangent[0];
  Vec3 r0 = options.initial_up - options.initial_up.dot(t0) * t0;
  if (!(r0.norm() > 1e-12)) {
    const double threshold = 1e-6 / std::max(path.total(), 1e-300);
    r0 = d.curvature[0] > threshold ? Vec3(t0.cross(d.binormal[0].normalized())) : default_up(t0);
  }
  std::vector<Vec3> r = double_reflection(d, r0.normalized());
  if (options.close_twist && n > 1 && s.back() > s.front()) {
    const double left_over = angle_about(r.back(), r.front(), d.tangent.back());
    for (std::size_t i = 0; i < n; ++i) {
      r[i] =
          rotate_about(r[i], d.tangent[i], left_over * (s[i] - s.front()) / (s.back() - s.front()));
    }
  }
  std::vector<PathFrame> frames = to_frames(d, s, r);
  flag_discontinuities(frames, FrenetOptions{}.jump_angle);
  return frames;
}

FrameQuality measure_frames(std::span<const PathFrame> frames) {
  FrameQuality q;
  double previous_rate = 0.0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if ((frames[i].flags & kFrameFlip) != 0) {
      ++q.flips;
      q.flip_positions.push_back(frames[i].s);
    }
    if (i == 0) continue;
    const Quat& a = frames[i - 1].rotation;
    const Quat& b = frames[i].rotation;
    const double step = a.angularDistance(b);
    const double ds = frames[i].s - frames[i - 1].s;
    q.max_angular_step = std::max(q.max_angular_step, step);
    if (ds > 0.0) {
      const double rate = step / ds;
      q.max_angular_speed = std::max(q.max_angular_speed, rate);
      if (i >= 2)
        q.max_angular_acceleration =
            std::max(q.max_angular_acceleration, std::abs(rate - previous_rate) / ds);
      previous_rate = rate;
    }
    // Twist: the part of the relative rotation about the body's forward axis.
    q.twist += math::twist_angle(a.conjugate() * b, Vec3::UnitZ());
  }
  return q;
}

}  // namespace kinema::path

namespace kinema::path {

core::Result<void> BankingOptions::validate() const {
  if (!(gravity > 0.0) || !(limit_rad >= 0.0) || !(smoothing >= 0.0))
    return core::invalid_argument("gravity must be positive, limit and smoothing ≥ 0");
  return core::ok();
}

void bank_frames(const ArcLength& path, std::span<PathFrame> frames, std::span<const double> speeds,
                 const BankingOptions& options) {
  const std::size_t n = std::min(frames.size(), speeds.size());
  std::vector<double> roll(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const CurvePoint p = path.curve().evaluate(frames[i].u);
    const double speed = p.d1.norm();
    if (!(speed > 0.0)) continue;
    const math::Vec3 t = p.d1 / speed;
    const math::Vec3 normal = p.d2 - p.d2.dot(t) * t;  // towards the centre of curvature
    if (!(normal.norm() > 1e-12 * p.d2.norm()) || normal.norm() == 0.0) continue;
    const double angle = std::min(options.limit_rad, std::atan(frames[i].curvature * speeds[i] *
                                                               speeds[i] / options.gravity));
    // Lean the body's up (y) towards the centre: a roll about +z turns y towards −x.
    const double side = normal.dot(axis(frames[i].rotation, 0));
    roll[i] = std::clamp(-options.gain * std::copysign(angle, side), -options.limit_rad,
                         options.limit_rad);
  }
  if (options.smoothing > 0.0 && n > 1) {
    // Forward then backward exponential filter over arc length: smooth without lag.
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t k = 1; k < n; ++k) {
        const std::size_t i = pass == 0 ? k : n - 1 - k;
        const std::size_t j = pass == 0 ? k - 1 : n - k;
        const double a = 1.0 - std::exp(-std::abs(frames[i].s - frames[j].s) / options.smoothing);
        roll[i] = roll[j] + a * (roll[i] - roll[j]);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    frames[i].rotation =
        (frames[i].rotation * math::Quat(Eigen::AngleAxisd(roll[i], math::Vec3::UnitZ())))
            .normalized();
  }
}

}  // namespace kinema::path
