// F-curve sampling throughput (issue 3 targets: ≥ 100 M linear and ≥ 30 M Bézier samples/s per
// core). No Debian package offers Blender-style F-curves to race against; the throughput targets
// are the yardstick, and items_per_second is what docs/PERFORMANCE.md quotes.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "kinema/curve/clip.hpp"
#include "kinema/curve/fcurve.hpp"
#include "kinema/curve/track.hpp"
#include "kinema/math/random_rotation.hpp"

namespace {

using kinema::curve::FCurve;
using kinema::curve::FCurveDesc;
using kinema::curve::Interpolation;

FCurve make_curve(Interpolation interpolation, int keys, std::uint64_t seed) {
  kinema::math::SplitMix64 rng(seed);
  FCurveDesc d;
  double t = 0.0;
  for (int i = 0; i < keys; ++i) {
    kinema::curve::Key k;
    k.time = t;
    k.value = rng.uniform(-1, 1);
    k.interpolation = interpolation;
    d.keys.push_back(k);
    t += 1.0 / 30.0;  // keys at 30 Hz
  }
  return FCurve::build(d).value();
}

std::vector<double> sample_times(double duration, int count) {
  std::vector<double> times(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) times[static_cast<std::size_t>(i)] = duration * i / count;
  return times;
}

void sequential(benchmark::State& state, Interpolation interpolation) {
  const FCurve curve = make_curve(interpolation, 1000, 1);
  const std::vector<double> times = sample_times(curve.keys().back().time, 10000);  // 120 Hz
  std::vector<double> out(times.size());
  for (auto _ : state) {
    curve.evaluate(times, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(times.size()));
}

void random_access(benchmark::State& state, Interpolation interpolation) {
  const FCurve curve = make_curve(interpolation, 1000, 2);
  kinema::math::SplitMix64 rng(3);
  std::vector<double> times(4096);
  for (double& t : times) t = rng.uniform(0.0, curve.keys().back().time);
  for (auto _ : state) {
    for (double t : times) benchmark::DoNotOptimize(curve.evaluate(t));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(times.size()));
}

// A 31-joint × 3-channel clip of Bézier curves, all sampled at one time per frame.
void clip_frame(benchmark::State& state) {
  std::vector<FCurve> curves;
  for (int c = 0; c < 93; ++c)
    curves.push_back(make_curve(Interpolation::kBezier, 300, 10 + static_cast<std::uint64_t>(c)));
  std::vector<kinema::curve::SegmentCursor> cursors(curves.size());
  std::vector<double> out(curves.size());
  double t = 0.0;
  const double end = curves.front().keys().back().time;
  for (auto _ : state) {
    for (std::size_t c = 0; c < curves.size(); ++c) out[c] = curves[c].evaluate(t, cursors[c]);
    benchmark::DoNotOptimize(out.data());
    t += 1.0 / 120.0;
    if (t > end) t = 0.0;
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(curves.size()));
}

// A typed track of `keys` keys at 30 Hz with random values (unit quaternions / normals).
kinema::curve::Track make_track(kinema::curve::TrackType type, Interpolation interpolation,
                                int keys, std::uint64_t seed) {
  kinema::math::SplitMix64 rng(seed);
  kinema::curve::TrackDesc d;
  d.name = "bench." + std::to_string(seed);
  d.type = type;
  const std::size_t width = kinema::curve::fixed_width(type);
  kinema::math::Quat q = kinema::math::random_rotation(rng);
  for (int i = 0; i < keys; ++i) {
    kinema::curve::TrackKey k;
    k.time = i / 30.0;
    k.interpolation = interpolation;
    if (type == kinema::curve::TrackType::kQuaternion) {
      // Mocap-like: consecutive keys a few degrees apart.
      q = (q * kinema::math::Quat(1.0, rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05),
                                  rng.uniform(-0.05, 0.05)))
              .normalized();
      k.value = {q.w(), q.x(), q.y(), q.z()};
    } else {
      for (std::size_t c = 0; c < width; ++c) k.value.push_back(rng.uniform(-1, 1));
    }
    d.keys.push_back(k);
  }
  return kinema::curve::Track::build(d).value();
}

void track_sequential(benchmark::State& state, kinema::curve::TrackType type,
                      Interpolation interpolation) {
  const kinema::curve::Track track = make_track(type, interpolation, 1000, 5);
  const std::vector<double> times = sample_times(track.back_time(), 10000);
  std::vector<double> out(track.width());
  for (auto _ : state) {
    kinema::curve::SegmentCursor cursor;
    for (double t : times) {
      track.evaluate(t, out, cursor);
      benchmark::DoNotOptimize(out.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(times.size()));
}

void track_random(benchmark::State& state, kinema::curve::TrackType type,
                  Interpolation interpolation) {
  const kinema::curve::Track track = make_track(type, interpolation, 1000, 6);
  kinema::math::SplitMix64 rng(7);
  std::vector<double> times(4096);
  for (double& t : times) t = rng.uniform(0.0, track.back_time());
  std::vector<double> out(track.width());
  for (auto _ : state) {
    for (double t : times) {
      track.evaluate(t, out);
      benchmark::DoNotOptimize(out.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(times.size()));
}

// The ozz-animation comparison: a 31-joint rotation clip (plus the root translation), every
// track sampled at one time per frame, playing forwards at 120 Hz. One iteration = one pose.
void rotation_clip_31(benchmark::State& state) {
  kinema::curve::ClipDesc d;
  for (int j = 0; j < 31; ++j) {
    d.tracks.push_back(make_track(kinema::curve::TrackType::kQuaternion, Interpolation::kLinear,
                                  300, 100 + static_cast<std::uint64_t>(j))
                           .desc());
    d.tracks.back().name = "joint" + std::to_string(j) + ".rotation";
  }
  const kinema::curve::Clip clip = kinema::curve::Clip::build(d).value();
  kinema::curve::ClipScratch scratch = kinema::curve::make_clip_scratch(clip);
  std::vector<double> pose(clip.layout().size());
  double t = 0.0;
  for (auto _ : state) {
    clip.evaluate(t, pose, scratch);
    benchmark::DoNotOptimize(pose.data());
    t += 1.0 / 120.0;
    if (t > clip.duration()) t = 0.0;
  }
  state.SetItemsProcessed(state.iterations());
}

// The same pose sampled the plain way with Eigen (binary search per track, Quaterniond::slerp):
// the peer in this binary.
void rotation_clip_31_eigen(benchmark::State& state) {
  struct Keys {
    std::vector<double> times;
    std::vector<Eigen::Quaterniond> rotations;
  };
  std::vector<Keys> tracks;
  for (int j = 0; j < 31; ++j) {
    const auto track = make_track(kinema::curve::TrackType::kQuaternion, Interpolation::kLinear,
                                  300, 100 + static_cast<std::uint64_t>(j));
    Keys k;
    for (const auto& key : track.desc().keys) {
      k.times.push_back(key.time);
      k.rotations.emplace_back(key.value[0], key.value[1], key.value[2], key.value[3]);
    }
    tracks.push_back(std::move(k));
  }
  std::vector<Eigen::Quaterniond> pose(tracks.size());
  double t = 0.0;
  const double end = tracks.front().times.back();
  for (auto _ : state) {
    for (std::size_t j = 0; j < tracks.size(); ++j) {
      const Keys& k = tracks[j];
      const auto it = std::upper_bound(k.times.begin(), k.times.end(), t);
      const std::size_t i =
          std::min<std::size_t>(
              static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - k.times.begin(), 1)),
              k.times.size() - 1) -
          1;
      const double u = std::clamp((t - k.times[i]) / (k.times[i + 1] - k.times[i]), 0.0, 1.0);
      pose[j] = k.rotations[i].slerp(u, k.rotations[i + 1]);
    }
    benchmark::DoNotOptimize(pose.data());
    t += 1.0 / 120.0;
    if (t > end) t = 0.0;
  }
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

using kinema::curve::TrackType;
BENCHMARK_CAPTURE(track_sequential, quaternion_slerp, TrackType::kQuaternion,
                  Interpolation::kLinear);
BENCHMARK_CAPTURE(track_sequential, quaternion_squad, TrackType::kQuaternion,
                  Interpolation::kSquad);
BENCHMARK_CAPTURE(track_sequential, quaternion_c1_spline, TrackType::kQuaternion,
                  Interpolation::kBezier);
BENCHMARK_CAPTURE(track_sequential, quaternion_c2_spline, TrackType::kQuaternion,
                  Interpolation::kSpline);
BENCHMARK_CAPTURE(track_sequential, normal_cubic, TrackType::kNormal, Interpolation::kBezier);
BENCHMARK_CAPTURE(track_sequential, vec3_bezier, TrackType::kVec3, Interpolation::kBezier);
BENCHMARK_CAPTURE(track_sequential, vec3_catmull_rom, TrackType::kVec3, Interpolation::kCatmullRom);
BENCHMARK_CAPTURE(track_random, quaternion_slerp, TrackType::kQuaternion, Interpolation::kLinear);
BENCHMARK_CAPTURE(track_random, vec3_bezier, TrackType::kVec3, Interpolation::kBezier);
BENCHMARK(rotation_clip_31);
BENCHMARK(rotation_clip_31_eigen);
BENCHMARK_CAPTURE(sequential, linear, Interpolation::kLinear);
BENCHMARK_CAPTURE(sequential, bezier, Interpolation::kBezier);
BENCHMARK_CAPTURE(sequential, cubic_easing, Interpolation::kCubic);
BENCHMARK_CAPTURE(random_access, linear, Interpolation::kLinear);
BENCHMARK_CAPTURE(random_access, bezier, Interpolation::kBezier);
BENCHMARK(clip_frame);
BENCHMARK_MAIN();
