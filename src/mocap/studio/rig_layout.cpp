#include "kinema/mocap/studio/rig_layout.hpp"

#include <fmt/format.h>

#include <cmath>
#include <random>
#include <string>

namespace kinema::mocap {
namespace {

using core::ErrorCode;
using core::make_error;

// A camera of the rig at `eye`: nominal intrinsics spread by the seeded manufacturing tolerances.
Camera place(const CameraSpec& spec, int index, const math::Vec3& eye, const math::Vec3& target,
             std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> k1(std::min(spec.k1_min, spec.k1_max),
                                            std::max(spec.k1_min, spec.k1_max));
  Camera c = nominal_camera(spec);
  c.name = fmt::format("cam{}", index + 1);
  const double f = c.intrinsics.fx * (1.0 + spec.focal_spread * u(rng));
  c.intrinsics.fx = c.intrinsics.fy = f;
  c.intrinsics.cx += spec.principal_spread_px * u(rng);
  c.intrinsics.cy += spec.principal_spread_px * u(rng);
  const double radial = k1(rng);
  c.distortion = BrownConrady{.k1 = radial, .k2 = 0.2 * radial * radial};
  c.cam_from_world = look_at(eye, target, math::Vec3::UnitZ());
  return c;
}

}  // namespace

core::Result<void> CameraSpec::validate() const {
  if (width <= 0 || height <= 0)
    return make_error(
        ErrorCode::kInvalidArgument,
        fmt::format("a {}×{} camera image: both sides must be positive", width, height));
  if (!(horizontal_fov > 0.0 && horizontal_fov < 3.1))
    return make_error(
        ErrorCode::kInvalidArgument,
        fmt::format("a horizontal field of view of {} rad is outside (0, 3.1)", horizontal_fov));
  if (!(fps > 0.0) || !(exposure_s >= 0.0) || !std::isfinite(fps) || !std::isfinite(exposure_s))
    return make_error(ErrorCode::kInvalidArgument,
                      "frame rate and exposure must be finite, the rate positive");
  if (!(focal_spread >= 0.0 && focal_spread < 0.5) || !(principal_spread_px >= 0.0) ||
      !std::isfinite(principal_spread_px) || !std::isfinite(k1_min) || !std::isfinite(k1_max))
    return make_error(ErrorCode::kInvalidArgument,
                      "the manufacturing spreads must be finite, ≥ 0 and the focal spread < 50 %");
  return core::ok();
}

Camera nominal_camera(const CameraSpec& spec) {
  Camera c;
  c.width = spec.width;
  c.height = spec.height;
  const double f = 0.5 * spec.width / std::tan(0.5 * spec.horizontal_fov);
  c.intrinsics = {.fx = f, .fy = f, .cx = 0.5 * (spec.width - 1), .cy = 0.5 * (spec.height - 1)};
  c.distortion = BrownConrady{};
  return c;
}

std::vector<Camera> nominal_rig(std::span<const Camera> rig, const CameraSpec& spec,
                                bool keep_focal_lengths) {
  std::vector<Camera> out;
  out.reserve(rig.size());
  for (const Camera& c : rig) {
    CameraSpec sized = spec;
    sized.width = c.width;
    sized.height = c.height;
    Camera n = nominal_camera(sized);
    if (keep_focal_lengths)
      n.intrinsics = {.fx = c.intrinsics.fx,
                      .fy = c.intrinsics.fy,
                      .cx = 0.5 * (c.width - 1),
                      .cy = 0.5 * (c.height - 1)};
    n.name = c.name;
    out.push_back(std::move(n));
  }
  return out;
}

math::RigidTransform world_from_viewer_camera(const Camera& camera) noexcept {
  const math::RigidTransform world_from_opencv = camera.cam_from_world.inverse();
  return world_from_opencv *
         math::RigidTransform{math::Quat(0.0, 0.0, 0.0, 1.0), math::Vec3::Zero()};
}

double pinhole_vertical_fov(const Camera& camera) noexcept {
  return 2.0 * std::atan(0.5 * camera.height / camera.intrinsics.fy);
}

core::Result<std::vector<Camera>> ring_rig(const RingLayout& layout, const CameraSpec& spec,
                                           std::uint64_t seed) {
  if (auto ok = spec.validate(); !ok) return ok.error();
  if (layout.cameras < 2 || !(layout.radius_m > 0.0) || !(layout.height_m > 0.0))
    return make_error(
        ErrorCode::kInvalidArgument,
        fmt::format(
            "a ring of {} cameras, radius {} m, height {} m: at least 2 cameras, positive sizes",
            layout.cameras, layout.radius_m, layout.height_m));
  std::mt19937_64 rng(seed);
  std::vector<Camera> rig;
  for (int i = 0; i < layout.cameras; ++i) {
    const double a = 2.0 * math::kPi * i / layout.cameras;
    const math::Vec3 eye(layout.radius_m * std::cos(a), layout.radius_m * std::sin(a),
                         layout.height_m + (i % 2 == 1 ? layout.height_step_m : 0.0));
    rig.push_back(place(spec, i, eye, layout.target, rng));
  }
  return rig;
}

core::Result<std::vector<Camera>> ceiling_rig(const CeilingLayout& layout, const CameraSpec& spec,
                                              std::uint64_t seed) {
  if (auto ok = spec.validate(); !ok) return ok.error();
  if (layout.cameras < 2 || !(layout.half_length_m > 0.0) || !(layout.half_width_m > 0.0) ||
      !(layout.height_m > 0.0))
    return make_error(
        ErrorCode::kInvalidArgument,
        fmt::format(
            "{} ceiling cameras in a {} × {} m room at {} m: at least 2 cameras, positive sizes",
            layout.cameras, 2 * layout.half_length_m, 2 * layout.half_width_m, layout.height_m));
  // Walk the rectangle's perimeter from a corner; corners first when there are 4 or 8.
  const double lx = layout.half_length_m;
  const double ly = layout.half_width_m;
  const double perimeter = 4.0 * (lx + ly);
  const auto point_at = [&](double s) {
    s = std::fmod(s, perimeter);
    if (s < 2 * lx) return math::Vec3(-lx + s, -ly, 0.0);
    s -= 2 * lx;
    if (s < 2 * ly) return math::Vec3(lx, -ly + s, 0.0);
    s -= 2 * ly;
    if (s < 2 * lx) return math::Vec3(lx - s, ly, 0.0);
    s -= 2 * lx;
    return math::Vec3(-lx, ly - s, 0.0);
  };
  const double corners[4] = {0.0, 2 * lx, 2 * lx + 2 * ly, 4 * lx + 2 * ly};
  std::mt19937_64 rng(seed);
  std::vector<Camera> rig;
  for (int i = 0; i < layout.cameras; ++i) {
    double s;
    if (layout.cameras % 4 == 0) {
      const int per_edge = layout.cameras / 4;
      const int edge = i % 4;
      const int step = i / 4;
      const double edge_length = edge % 2 == 0 ? 2 * lx : 2 * ly;
      s = corners[edge] + edge_length * step / per_edge;
    } else {
      s = perimeter * i / layout.cameras;
    }
    math::Vec3 eye = point_at(s);
    eye.z() = layout.height_m;
    rig.push_back(place(spec, i, eye, layout.target, rng));
  }
  return rig;
}

core::Result<std::vector<Camera>> rig_from_text(std::string_view text, const CameraSpec& spec,
                                                std::uint64_t seed) {
  const auto bad = [&] {
    return make_error(
        ErrorCode::kInvalidArgument,
        fmt::format(
            "'{}' is not a rig layout: use ring:N, ring:N:RADIUS:HEIGHT, corners:N or ceiling:N",
            text));
  };
  std::vector<std::string> parts;
  std::string part;
  for (char c : text) {
    if (c == ':') {
      parts.push_back(part);
      part.clear();
    } else {
      part += c;
    }
  }
  parts.push_back(part);
  std::vector<double> numbers;
  for (std::size_t i = 1; i < parts.size(); ++i) {
    char* end = nullptr;
    const double v = std::strtod(parts[i].c_str(), &end);
    if (parts[i].empty() || end != parts[i].c_str() + parts[i].size() || !std::isfinite(v))
      return bad();
    numbers.push_back(v);
  }
  if (numbers.empty() || numbers[0] != std::floor(numbers[0]) || numbers[0] < 2 || numbers[0] > 256)
    return bad();
  const int n = static_cast<int>(numbers[0]);
  if (parts[0] == "ring" && (numbers.size() == 1 || numbers.size() == 3)) {
    RingLayout layout{.cameras = n};
    if (numbers.size() == 3) {
      layout.radius_m = numbers[1];
      layout.height_m = numbers[2];
    }
    return ring_rig(layout, spec, seed);
  }
  if ((parts[0] == "corners" || parts[0] == "ceiling") && numbers.size() == 1)
    return ceiling_rig({.cameras = n}, spec, seed);
  return bad();
}

}  // namespace kinema::mocap
