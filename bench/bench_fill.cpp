// Speed of the trajectory filters and gap fills on a synthetic take of 41 markers (a CMU-sized
// marker set) over 6000 frames (100 s at 60 Hz), in marker-frames per second, beside a copy of
// the same trajectories (the floor any filter pays to read and write them). The fills: one gap per
// marker (41 gaps of 10 or 30 frames at staggered places), every other sample seen.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "kinema/mocap/track/fill.hpp"
#include "kinema/mocap/track/filter.hpp"

namespace {

using kinema::mocap::MarkerTrajectories;

constexpr std::size_t kMarkers = 41;
constexpr std::size_t kFrames = 6000;

const MarkerTrajectories& take() {
  static const MarkerTrajectories t = [] {
    std::vector<std::string> names;
    for (std::size_t m = 0; m < kMarkers; ++m) names.push_back(fmt::format("M{}", m));
    MarkerTrajectories out = kinema::mocap::make_trajectories(names, kFrames, 60.0);
    for (std::size_t f = 0; f < kFrames; ++f) {
      const double s = static_cast<double>(f) / 60.0;
      for (std::size_t m = 0; m < kMarkers; ++m) {
        const double k = static_cast<double>(m);
        // Body-like: a common walk forward, limb swings of different phases, a little noise.
        out.at(f, m) = kinema::math::Vec3(
            1.2 * s + 0.3 * std::sin(6.0 * s + 0.4 * k),
            0.2 * std::cos(6.0 * s + 0.7 * k) + 0.01 * k,
            0.1 + 0.04 * k + 0.05 * std::sin(12.0 * s + k) + 1e-4 * std::sin(1000.0 * s * k));
      }
    }
    return out;
  }();
  return t;
}

MarkerTrajectories gapped(std::size_t length) {
  MarkerTrajectories t = take();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t m = 0; m < kMarkers; ++m) {
    const std::size_t first = 100 + m * 137;
    for (std::size_t f = first; f < first + length; ++f) t.at(f, m) = {nan, nan, nan};
  }
  return t;
}

void report(benchmark::State& state) {
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(kMarkers * kFrames));
}

void BM_CopyTake(benchmark::State& state) {
  for (auto _ : state) {
    MarkerTrajectories t = take();
    benchmark::DoNotOptimize(t.positions.data());
  }
  report(state);
}

void BM_Lowpass(benchmark::State& state) {
  for (auto _ : state) {
    MarkerTrajectories t = take();
    auto r = kinema::mocap::lowpass_filter(
        t, {.cutoff_hz = 6.0, .order = static_cast<int>(state.range(0))});
    benchmark::DoNotOptimize(r);
  }
  report(state);
}

void BM_GcvSpline(benchmark::State& state) {
  for (auto _ : state) {
    MarkerTrajectories t = take();
    auto r = kinema::mocap::gcv_spline_filter(t);
    benchmark::DoNotOptimize(r);
  }
  report(state);
}

void BM_Kalman(benchmark::State& state) {
  for (auto _ : state) {
    MarkerTrajectories t = take();
    auto r = kinema::mocap::kalman_filter(t);
    benchmark::DoNotOptimize(r);
  }
  report(state);
}

void BM_Fill(benchmark::State& state, kinema::mocap::FillMethod method) {
  const MarkerTrajectories g = gapped(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    MarkerTrajectories t = g;
    auto r = kinema::mocap::fill_gaps(t, {.method = method});
    benchmark::DoNotOptimize(r);
  }
  state.counters["gaps/s"] =
      benchmark::Counter(static_cast<double>(kMarkers) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_CopyTake)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Lowpass)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GcvSpline)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Kalman)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Fill, spline, kinema::mocap::FillMethod::kSpline)
    ->Arg(10)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Fill, rigid, kinema::mocap::FillMethod::kRigid)
    ->Arg(30)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Fill, pca, kinema::mocap::FillMethod::kPca)
    ->Arg(30)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Fill, auto, kinema::mocap::FillMethod::kAuto) -> Arg(10) -> Arg(30)
    -> Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
