#pragma once
// A synthetic capture studio for the capture tests: a ring of cameras around a volume, a wand
// waved through it, an L-frame on the floor (seeded, deterministic).
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "kinema_test/draw.hpp"

#include "kinema/mocap/calibrate/wand.hpp"
#include "kinema/mocap/camera/camera.hpp"

namespace kinema::test {

using math::Vec2;
using math::Vec3;
using mocap::BrownConrady;
using mocap::Camera;
using mocap::LFrame;
using mocap::Observation;
using mocap::ObservationFrame;
using mocap::Projection;
using mocap::Wand;

/// n cameras on a 4.5 m ring, 2.2–2.5 m high, aimed at (0, 0, 1); 1280 × 1024, mild distortion.
inline std::vector<Camera> studio(int n) {
  std::vector<Camera> rig;
  for (int i = 0; i < n; ++i) {
    Camera c;
    c.name = "cam" + std::to_string(i + 1);
    c.width = 1280;
    c.height = 1024;
    c.intrinsics = {.fx = 1000.0 + 15.0 * i,
                    .fy = 1000.0 + 15.0 * i,
                    .cx = 640.0 + 3.0 * i,
                    .cy = 512.0 - 2.0 * i};
    c.distortion = BrownConrady{.k1 = -0.08 + 0.01 * (i % 3), .k2 = 0.01};
    const double a = 2.0 * math::kPi * i / n;
    c.cam_from_world =
        mocap::look_at(Vec3(4.5 * std::cos(a), 4.5 * std::sin(a), 2.2 + 0.3 * (i % 2)),
                       Vec3(0.0, 0.0, 1.0), Vec3::UnitZ());
    rig.push_back(c);
  }
  return rig;
}

struct Take {
  std::vector<ObservationFrame> frames;  // unlabelled blobs, camera by camera
  std::vector<ObservationFrame> lframe;  // 200 frames of the static L-frame
  LFrame layout;
};

// A wand (a = 0.12 m, b = 0.24 m) waved through a 2.8 × 2.8 × 1.8 m volume; a stray reflection in
// some views; shuffled blob order; an L-frame on the floor.
inline Take film(const std::vector<Camera>& rig, const Wand& wand, int frames, double noise_px,
                 std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px);
  Take take;
  const auto view = [&](const Camera& c, const Vec3& x, std::vector<Vec2>& out) {
    const Projection p = project(c, x);
    if (!p.in_front || p.pixel.x() < 0 || p.pixel.y() < 0 || p.pixel.x() > c.width - 1 ||
        p.pixel.y() > c.height - 1)
      return;
    out.push_back(p.pixel + kinema::test::draw_vec2(noise, rng));
  };
  for (int f = 0; f < frames; ++f) {
    const Vec3 r = kinema::test::draw_vec3(u, rng);
    const Vec3 a(1.4 * r.x(), 1.4 * r.y(), 1.1 + 0.9 * r.z());
    const Vec3 d = kinema::test::draw_vec3(u, rng).normalized();
    const Vec3 markers[3] = {a, a + wand.a * d, a + (wand.a + wand.b) * d};
    ObservationFrame frame;
    std::vector<Vec2> blobs;
    for (std::size_t c = 0; c < rig.size(); ++c) {
      blobs.clear();
      for (const Vec3& m : markers) view(rig[c], m, blobs);
      if (blobs.size() < 3) blobs.clear();  // a partly hidden wand is not a wand
      if ((f + static_cast<int>(c)) % 7 == 0)
        blobs.push_back(Vec2(100.0 + 10.0 * static_cast<double>(c), 900.0));  // a reflection
      std::shuffle(blobs.begin(), blobs.end(), rng);
      for (const Vec2& b : blobs) frame.push_back({.camera = static_cast<int>(c), .pixel = b});
    }
    take.frames.push_back(std::move(frame));
  }
  take.layout.markers_in_world = {Vec3(0, 0, 0), Vec3(0.3, 0, 0), Vec3(0.6, 0, 0), Vec3(0, 0.4, 0)};
  for (int f = 0; f < 200; ++f) {
    ObservationFrame frame;
    std::vector<Vec2> blobs;
    for (std::size_t c = 0; c < rig.size(); ++c) {
      blobs.clear();
      for (const Vec3& m : take.layout.markers_in_world) view(rig[c], m, blobs);
      for (const Vec2& b : blobs) frame.push_back({.camera = static_cast<int>(c), .pixel = b});
    }
    take.lframe.push_back(std::move(frame));
  }
  return take;
}

/// The rig a user starts from: nominal focal lengths 3 % off, centred principal points, no
/// distortion, no poses.
inline std::vector<Camera> nominal(const std::vector<Camera>& truth) {
  std::vector<Camera> out = truth;
  for (Camera& c : out) {
    c.intrinsics.fx *= 1.03;  // the lens's nominal focal length, 3 % off
    c.intrinsics.fy = c.intrinsics.fx;
    c.intrinsics.cx = 639.5;
    c.intrinsics.cy = 511.5;
    c.distortion = BrownConrady{};
    c.cam_from_world = {};
  }
  return out;
}

}  // namespace kinema::test
