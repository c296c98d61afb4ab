#include "kinema/mocap/studio/simulate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "draw.hpp"
#include "segment.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"

namespace kinema::mocap {
namespace {

using core::ErrorCode;
using core::make_error;
using math::Vec2;
using math::Vec3;

// Smooth soft-tissue motion: per marker and axis three sinusoids of 0.5–3 Hz with random phases,
// scaled so that the per-axis RMS is `rms`.
struct Jitter {
  std::vector<std::array<double, 9>> frequency, phase;
  double amplitude = 0.0;
  Jitter(std::size_t markers, double rms, std::mt19937_64& rng)
      : frequency(markers), phase(markers) {
    std::uniform_real_distribution<double> f(0.5, 3.0), p(0.0, 2.0 * math::kPi);
    for (std::size_t m = 0; m < markers; ++m)
      for (int k = 0; k < 9; ++k) {
        frequency[m][k] = f(rng);
        phase[m][k] = p(rng);
      }
    amplitude = rms * std::sqrt(2.0 / 3.0);
  }
  [[nodiscard]] Vec3 at(std::size_t m, double t) const {
    Vec3 d = Vec3::Zero();
    if (amplitude == 0.0) return d;
    for (int axis = 0; axis < 3; ++axis)
      for (int k = 0; k < 3; ++k) {
        const int i = 3 * axis + k;
        d[axis] += amplitude * std::sin(2.0 * math::kPi * frequency[m][i] * t + phase[m][i]);
      }
    return d;
  }
};

double mean_focal(const Camera& c) { return 0.5 * (c.intrinsics.fx + c.intrinsics.fy); }

// Unlabelled observations of `cameras` (names in rig order), no frames yet.
TakeObservations unlabelled_observations_of(std::span<const Camera> cameras) {
  TakeObservations out;
  for (const Camera& c : cameras) out.cameras.push_back(c.name);
  return out;
}

}  // namespace

core::Result<skeleton::Motion> select_frames(const skeleton::Motion& motion, std::size_t first,
                                             std::size_t end) {
  if (!(first < end && end <= motion.frame_count))
    return make_error(ErrorCode::kInvalidArgument,
                      fmt::format("frames {} to {} (excluded) are not within the motion's {}",
                                  first, end, motion.frame_count));
  skeleton::Motion out = motion;
  const std::size_t n = motion.skeleton.position_count();
  out.positions.assign(motion.positions.begin() + static_cast<std::ptrdiff_t>(first * n),
                       motion.positions.begin() + static_cast<std::ptrdiff_t>(end * n));
  out.frame_count = end - first;
  return out;
}

core::Result<void> StageOptions::validate() const {
  if (length_scale < 0.0 || !std::isfinite(length_scale))
    return make_error(
        ErrorCode::kInvalidArgument,
        fmt::format("a length scale of {} metres per unit: it must be positive", length_scale));
  return core::ok();
}

core::Result<void> SimulateOptions::validate() const {
  if (!(noise_px >= 0.0) || !std::isfinite(noise_px))
    return make_error(ErrorCode::kInvalidArgument,
                      "the centroid noise must be a finite number of pixels ≥ 0");
  if (!(skin_jitter_m >= 0.0 && skin_jitter_m < 0.1))
    return make_error(ErrorCode::kInvalidArgument, "the skin jitter must be 0 … 0.1 m");
  return core::ok();
}

core::Result<StagedMotion> stage_motion(const skeleton::Motion& motion,
                                        const StageOptions& options) {
  if (motion.frame_count == 0)
    return make_error(ErrorCode::kInvalidArgument, "the motion has no frames to film");
  KINEMA_TRY(options.validate());
  const skeleton::Skeleton& sk = motion.skeleton;
  std::vector<math::RigidTransform> world(sk.joint_count());
  skeleton::forward_kinematics(sk, motion.frame(0), world);
  const int up = options.y_up ? 1 : 2;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& w : world) {
    lo = std::min(lo, w.translation[up]);
    hi = std::max(hi, w.translation[up]);
  }
  const double height = hi - lo;
  double scale = options.length_scale;
  if (scale == 0.0) {
    // Candidate units, most likely first; the figure must come out 0.8–2.6 m tall (children to
    // tall adults, with some crouching allowed).
    for (double unit : {1.0, 0.01, 0.001, 0.056444, 0.0254}) {
      if (height * unit >= 0.8 && height * unit <= 2.6) {
        scale = unit;
        break;
      }
    }
    if (scale == 0.0)
      return make_error(
          ErrorCode::kInvalidArgument,
          fmt::format(
              "the figure is {:.4g} file units tall in its first frame; no usual unit makes that "
              "a person: give the length scale (metres per unit)",
              height));
  }
  StagedMotion staged;
  staged.length_scale = scale;
  auto scaled = skeleton::scale_lengths(motion, scale);
  if (!scaled) return scaled.error();
  staged.motion =
      options.y_up ? skeleton::change_basis(*scaled, skeleton::y_up_to_z_up()) : std::move(*scaled);
  if (options.centre) {
    const skeleton::Skeleton& s2 = staged.motion.skeleton;
    // The body's root: the first joint that branches (a ground root such as Bandai Namco's
    // joint_Root stays at the origin while the hips walk away).
    skeleton::JointId body(0);
    for (auto c = s2.children(body); c.size() == 1; c = s2.children(body)) body = c.front();
    Vec3 mean = Vec3::Zero();
    for (std::size_t f = 0; f < staged.motion.frame_count; ++f) {
      skeleton::forward_kinematics(s2, staged.motion.frame(f), world);
      mean += world[body.index()].translation;
    }
    mean /= static_cast<double>(staged.motion.frame_count);
    // Lowest point over the first frame onto the floor (z = 0): feet on the ground.
    skeleton::forward_kinematics(s2, staged.motion.frame(0), world);
    double floor = std::numeric_limits<double>::infinity();
    for (const auto& w : world) floor = std::min(floor, w.translation.z());
    staged.shift = Vec3(-mean.x(), -mean.y(), -floor);
    skeleton::SkeletonDesc desc = s2.description();
    for (auto& joint : desc.joints)
      if (joint.parent.empty()) joint.offset.translation += staged.shift;
    auto rebuilt = skeleton::Skeleton::build(desc);
    if (!rebuilt) return rebuilt.error();
    staged.motion.skeleton = std::move(*rebuilt);
  }
  return staged;
}

core::Result<Take> simulate_take(const skeleton::Motion& motion,
                                 const skeleton::PlacedMarkerSet& markers,
                                 std::span<const Camera> cameras, const SimulateOptions& options) {
  if (motion.frame_count == 0)
    return make_error(ErrorCode::kInvalidArgument, "the motion has no frames to film");
  KINEMA_TRY(options.validate());
  for (const Camera& c : cameras)
    if (auto valid = c.validate(); !valid)
      return make_error(ErrorCode::kInvalidArgument,
                        fmt::format("camera {}: {}", c.name, valid.error().message));
  const skeleton::Skeleton& sk = motion.skeleton;
  const std::size_t joints = sk.joint_count();
  const std::size_t m_count = markers.markers.size();
  Take take;
  take.cameras.assign(cameras.begin(), cameras.end());
  take.frame_time = motion.frame_time;
  take.frame_count = motion.frame_count;
  take.marker_diameter_m = markers.diameter_m;
  for (const auto& m : markers.markers) take.marker_names.push_back(m.name);
  for (std::size_t j = 0; j < joints; ++j)
    take.joint_names.push_back(
        sk.name(skeleton::JointId(static_cast<skeleton::JointId::rep_type>(j))));
  take.markers_in_world.resize(motion.frame_count * m_count);
  take.joints_in_world.resize(motion.frame_count * joints);
  take.views.resize(motion.frame_count * cameras.size() * m_count);

  std::mt19937_64 rng(options.seed);
  const Jitter jitter(m_count, options.skin_jitter_m, rng);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Vec3> centres(cameras.size());
  for (std::size_t c = 0; c < cameras.size(); ++c) centres[c] = center_in_world(cameras[c]);
  const double ball = 0.5 * markers.diameter_m;
  std::vector<math::RigidTransform> world(joints);
  for (std::size_t f = 0; f < motion.frame_count; ++f) {
    skeleton::forward_kinematics(sk, motion.frame(f), world);
    for (std::size_t j = 0; j < joints; ++j)
      take.joints_in_world[f * joints + j] = world[j].translation;
    const double t = static_cast<double>(f) * motion.frame_time;
    for (std::size_t m = 0; m < m_count; ++m) {
      const skeleton::PlacedMarker& pm = markers.markers[m];
      take.markers_in_world[f * m_count + m] =
          world[pm.ride.index()].apply(pm.offset_in_joint) + jitter.at(m, t);
    }
    for (std::size_t c = 0; c < cameras.size(); ++c) {
      const Camera& cam = cameras[c];
      for (std::size_t m = 0; m < m_count; ++m) {
        const Vec3& x = take.markers_in_world[f * m_count + m];
        MarkerView& v = take.views[(f * cameras.size() + c) * m_count + m];
        const Vec3 in_cam = cam.cam_from_world.apply(x);
        const Projection p = project(cam, x);
        v.pixel = p.pixel;
        v.observed = p.pixel + options.noise_px * detail::draw_vec2(noise, rng);
        if (in_cam.z() < 0.1) {
          v.visibility = Visibility::kBehind;
          continue;
        }
        v.radius_px = mean_focal(cam) * ball / in_cam.z();
        const double margin = v.radius_px + 0.5;
        if (!p.pixel.allFinite() || p.pixel.x() < margin - 0.5 || p.pixel.y() < margin - 0.5 ||
            p.pixel.x() > cam.width - 0.5 - margin || p.pixel.y() > cam.height - 0.5 - margin) {
          v.visibility = Visibility::kOutside;
          continue;
        }
        // The line of sight, from the camera to the near side of the ball.
        const Vec3 to_marker = x - centres[c];
        const Vec3 end = x - ball * to_marker.normalized();
        bool hidden = false;
        for (const skeleton::BodyCapsule& capsule : markers.capsules) {
          const Vec3& a = world[capsule.joint.index()].translation;
          const Vec3& b = world[capsule.child.index()].translation;
          if (detail::segment_distance(centres[c], end, a, b) < capsule.radius_m) {
            hidden = true;
            break;
          }
        }
        v.visibility = hidden ? Visibility::kOccluded : Visibility::kVisible;
      }
    }
  }
  return take;
}

void render_take_frame(const Take& take, std::size_t frame, std::size_t camera, double exposure_s,
                       const RenderOptions& render, std::uint64_t seed, core::Image8& image) {
  KINEMA_ASSERT(frame < take.frame_count && camera < take.cameras.size(),
                "render_take_frame: no such frame or camera");
  const Camera& cam = take.cameras[camera];
  if (image.width != cam.width || image.height != cam.height)
    image = core::Image8(cam.width, cam.height);
  std::vector<MarkerSpot> spots;
  const std::size_t before = frame > 0 ? frame - 1 : frame;
  const std::size_t after = frame + 1 < take.frame_count ? frame + 1 : frame;
  const double span = static_cast<double>(after - before) * take.frame_time;
  for (std::size_t m = 0; m < take.marker_names.size(); ++m) {
    const MarkerView& v = take.view(frame, camera, m);
    if (v.visibility != Visibility::kVisible) continue;
    Vec2 blur = Vec2::Zero();
    if (span > 0.0 && exposure_s > 0.0) {
      const MarkerView& a = take.view(before, camera, m);
      const MarkerView& b = take.view(after, camera, m);
      if (a.visibility != Visibility::kBehind && b.visibility != Visibility::kBehind)
        blur = (b.pixel - a.pixel) * (exposure_s / span);
    }
    spots.push_back({.centre_px = v.pixel, .radius_px = v.radius_px, .blur_px = blur});
  }
  render_markers(spots, render,
                 seed ^ (0x9E3779B97F4A7C15ull * (frame * take.cameras.size() + camera + 1)),
                 image);
}

OnCameraBlobs on_camera_blobs(const Take& take, int reflections_per_camera, double noise_px,
                              std::uint64_t seed) {
  KINEMA_ASSERT(reflections_per_camera >= 0, "a negative number of reflections");
  const std::size_t n_cameras = take.cameras.size();
  OnCameraBlobs out;
  std::mt19937_64 rng(seed ^ 0x5EF1EC7ull);
  out.reflections.resize(n_cameras);
  for (std::size_t c = 0; c < n_cameras; ++c)
    for (int r = 0; r < reflections_per_camera; ++r) {
      std::uniform_real_distribution<double> ux(20.0, take.cameras[c].width - 21.0),
          uy(20.0, take.cameras[c].height - 21.0), ur(2.0, 4.0);
      out.reflections[c].push_back(
          {.centre_px = detail::draw_vec2(ux, uy, rng), .radius_px = ur(rng)});
    }
  out.blobs = unlabelled_observations_of(take.cameras);
  out.blobs.frame_rate = 1.0 / take.frame_time;
  out.blobs.frames.resize(take.frame_count);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Vec2> blobs;
  for (std::size_t f = 0; f < take.frame_count; ++f) {
    ObservationFrame& sent = out.blobs.frames[f];
    for (std::size_t c = 0; c < n_cameras; ++c) {
      blobs.clear();
      for (std::size_t m = 0; m < take.marker_names.size(); ++m) {
        const MarkerView& v = take.view(f, c, m);
        if (v.visibility == Visibility::kVisible) blobs.push_back(v.observed);
      }
      for (const MarkerSpot& r : out.reflections[c])
        blobs.push_back(r.centre_px + noise_px * detail::draw_vec2(noise, rng));
      std::shuffle(blobs.begin(), blobs.end(), rng);
      for (const Vec2& b : blobs) sent.push_back({.camera = static_cast<int>(c), .pixel = b});
    }
  }
  return out;
}

TakeObservations visible_projections(const Take& take) {
  TakeObservations out = unlabelled_observations_of(take.cameras);
  out.frame_rate = 1.0 / take.frame_time;
  out.markers = take.marker_names;
  out.frames.resize(take.frame_count);
  for (std::size_t f = 0; f < take.frame_count; ++f)
    for (std::size_t c = 0; c < take.cameras.size(); ++c)
      for (std::size_t m = 0; m < take.marker_names.size(); ++m) {
        const MarkerView& v = take.view(f, c, m);
        if (v.visibility == Visibility::kVisible)
          out.frames[f].push_back(
              {.camera = static_cast<int>(c), .pixel = v.pixel, .marker = static_cast<int>(m)});
      }
  return out;
}

WandTake film_wand(std::span<const Camera> cameras, double a, double b, const Vec3& centre,
                   const Vec3& half_extent, int frames, double noise_px, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * math::kPi);
  std::normal_distribution<double> noise(0.0, std::max(0.0, noise_px));
  // Incommensurate frequencies (cycles over the take) so the path fills the box.
  const double wx = 2.0 * math::kPi * 3.1, wy = 2.0 * math::kPi * 4.3, wz = 2.0 * math::kPi * 5.7;
  const double ux = 2.0 * math::kPi * 7.9, uy = 2.0 * math::kPi * 6.1, uz = 2.0 * math::kPi * 9.7;
  const double p[6] = {phase(rng), phase(rng), phase(rng), phase(rng), phase(rng), phase(rng)};
  WandTake take;
  take.observations = unlabelled_observations_of(cameras);
  for (int f = 0; f < frames; ++f) {
    const double s = frames > 1 ? static_cast<double>(f) / (frames - 1) : 0.0;
    const Vec3 mid = centre + Vec3(half_extent.x() * std::sin(wx * s + p[0]),
                                   half_extent.y() * std::sin(wy * s + p[1]),
                                   half_extent.z() * std::sin(wz * s + p[2]));
    const Vec3 d =
        Vec3(std::sin(ux * s + p[3]), std::cos(uy * s + p[4]), 0.8 * std::sin(uz * s + p[5]))
            .normalized();
    const double half = 0.5 * (a + b);
    const std::array<Vec3, 3> abc = {mid - half * d, mid + (a - half) * d, mid + half * d};
    take.markers_in_world.push_back(abc);
    ObservationFrame frame;
    std::vector<Vec2> blobs;
    for (std::size_t c = 0; c < cameras.size(); ++c) {
      blobs.clear();
      for (const Vec3& x : abc) {
        const Projection pr = project(cameras[c], x);
        if (!pr.in_front || pr.pixel.x() < 0 || pr.pixel.y() < 0 ||
            pr.pixel.x() > cameras[c].width - 1 || pr.pixel.y() > cameras[c].height - 1)
          continue;
        blobs.push_back(pr.pixel + detail::draw_vec2(noise, rng));
      }
      if (blobs.size() < 3) blobs.clear();  // a partly seen wand is no wand
      std::shuffle(blobs.begin(), blobs.end(), rng);
      for (const Vec2& blob : blobs)
        frame.push_back({.camera = static_cast<int>(c), .pixel = blob});
    }
    take.observations.frames.push_back(std::move(frame));
  }
  return take;
}

TakeObservations film_static(std::span<const Camera> cameras,
                             std::span<const Vec3> markers_in_world, int frames, double noise_px,
                             std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, std::max(0.0, noise_px));
  TakeObservations out = unlabelled_observations_of(cameras);
  for (int f = 0; f < frames; ++f) {
    ObservationFrame frame;
    for (std::size_t c = 0; c < cameras.size(); ++c)
      for (const Vec3& x : markers_in_world) {
        const Projection pr = project(cameras[c], x);
        if (!pr.in_front || pr.pixel.x() < 0 || pr.pixel.y() < 0 ||
            pr.pixel.x() > cameras[c].width - 1 || pr.pixel.y() > cameras[c].height - 1)
          continue;
        frame.push_back(
            {.camera = static_cast<int>(c), .pixel = pr.pixel + detail::draw_vec2(noise, rng)});
      }
    out.frames.push_back(std::move(frame));
  }
  return out;
}

std::vector<Vec3> default_lframe() {
  return {Vec3(0.0, 0.0, 0.0), Vec3(0.3, 0.0, 0.0), Vec3(0.6, 0.0, 0.0), Vec3(0.0, 0.4, 0.0)};
}

}  // namespace kinema::mocap
