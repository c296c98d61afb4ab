// F-curve sampling throughput (issue 3 targets: ≥ 100 M linear and ≥ 30 M Bézier samples/s per
// core). No Debian package offers Blender-style F-curves to race against; the throughput targets
// are the yardstick, and items_per_second is what docs/PERFORMANCE.md quotes.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "kinema/curve/fcurve.hpp"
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
  for (int c = 0; c < 93; ++c) curves.push_back(make_curve(Interpolation::kBezier, 300, 10 + static_cast<std::uint64_t>(c)));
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

}  // namespace

BENCHMARK_CAPTURE(sequential, linear, Interpolation::kLinear);
BENCHMARK_CAPTURE(sequential, bezier, Interpolation::kBezier);
BENCHMARK_CAPTURE(sequential, cubic_easing, Interpolation::kCubic);
BENCHMARK_CAPTURE(random_access, linear, Interpolation::kLinear);
BENCHMARK_CAPTURE(random_access, bezier, Interpolation::kBezier);
BENCHMARK(clip_frame);
BENCHMARK_MAIN();
