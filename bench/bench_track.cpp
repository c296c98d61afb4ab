// Tracking speed: track_markers on a synthetic take of 50 markers (on 12 rigid bodies moving
// and turning through a 3 m volume) plus 5 ghost points per frame, 120 Hz, in frames per second
// on one core; beside it a naive nearest-neighbour tracker (each trajectory takes the nearest
// free point within 5 cm, no prediction, no global assignment) as the peer. Arg: frames.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "kinema/mocap/track/track.hpp"

namespace {

using kinema::math::Vec3;
using kinema::mocap::MarkerTrajectories;

// 50 markers + 5 ghosts per frame, shuffled, 120 Hz.
const MarkerTrajectories& take_of(std::size_t frames) {
  static std::vector<std::pair<std::size_t, MarkerTrajectories>> cache;
  for (const auto& [n, t] : cache)
    if (n == frames) return t;
  constexpr std::size_t kMarkers = 50, kGhosts = 5, kBodies = 12;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> offset(kMarkers), centre(kBodies), drift(kBodies), axis(kBodies);
  std::vector<double> spin(kBodies);
  for (auto& o : offset) o = Vec3(u(rng), u(rng), u(rng)) * 0.08;
  for (std::size_t b = 0; b < kBodies; ++b) {
    centre[b] =
        Vec3(0.5 * static_cast<double>(b % 4) - 0.75, 0.6 * static_cast<double>(b / 4) - 0.6, 1.0);
    drift[b] = Vec3(u(rng), u(rng), 0.2 * u(rng)) * 0.5;
    axis[b] = Vec3(u(rng), u(rng), u(rng)).normalized();
    spin[b] = 2.0 * u(rng);
  }
  std::vector<std::string> names;
  for (std::size_t k = 0; k < kMarkers + kGhosts; ++k) names.push_back(fmt::format("U{}", k + 1));
  MarkerTrajectories t = kinema::mocap::make_trajectories(names, frames, 120.0);
  std::vector<Vec3> frame;
  for (std::size_t f = 0; f < frames; ++f) {
    const double time = static_cast<double>(f) / 120.0;
    frame.clear();
    for (std::size_t m = 0; m < kMarkers; ++m) {
      const std::size_t b = m % kBodies;
      frame.push_back(centre[b] + drift[b] * std::sin(time) +
                      Eigen::AngleAxisd(spin[b] * time, axis[b]) * offset[m]);
    }
    for (std::size_t g = 0; g < kGhosts; ++g)
      frame.push_back(frame[std::uniform_int_distribution<std::size_t>(0, kMarkers - 1)(rng)] +
                      Vec3(u(rng), u(rng), u(rng)) * 0.1);
    std::shuffle(frame.begin(), frame.end(), rng);
    for (std::size_t k = 0; k < frame.size(); ++k) t.at(f, k) = frame[k];
  }
  cache.emplace_back(frames, std::move(t));
  return cache.back().second;
}

void BM_TrackFrameLoop(benchmark::State& state) {
  const MarkerTrajectories& take = take_of(static_cast<std::size_t>(state.range(0)));
  kinema::mocap::TrackScratch scratch = kinema::mocap::make_track_scratch(55);
  for (auto _ : state) {
    auto r = kinema::mocap::track_markers(take, {.reidentify = false}, scratch);
    benchmark::DoNotOptimize(r);
  }
  state.counters["frames/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * state.range(0)), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrackFrameLoop)->Arg(1200)->Arg(12000)->Unit(benchmark::kMillisecond);

void BM_TrackWithReidentification(benchmark::State& state) {
  const MarkerTrajectories& take = take_of(static_cast<std::size_t>(state.range(0)));
  kinema::mocap::TrackScratch scratch = kinema::mocap::make_track_scratch(55);
  for (auto _ : state) {
    auto r = kinema::mocap::track_markers(take, {}, scratch);
    benchmark::DoNotOptimize(r);
  }
  state.counters["frames/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * state.range(0)), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrackWithReidentification)->Arg(1200)->Arg(12000)->Unit(benchmark::kMillisecond);

// The peer: greedy nearest neighbour from the last position, 5 cm radius, births for the
// rest, a trajectory ends when unmatched.
void BM_NaiveNearestNeighbour(benchmark::State& state) {
  const MarkerTrajectories& take = take_of(static_cast<std::size_t>(state.range(0)));
  const std::size_t slots = take.markers.size();
  for (auto _ : state) {
    std::vector<Vec3> last, next;
    std::vector<int> id, next_id;
    int ids = 0;
    std::vector<int> owner(take.positions.size(), -1);
    std::vector<char> used(slots);
    for (std::size_t f = 0; f < take.frame_count(); ++f) {
      std::fill(used.begin(), used.end(), 0);
      next.clear();
      next_id.clear();
      for (std::size_t t = 0; t < last.size(); ++t) {
        double best = 0.05 * 0.05;
        std::size_t arg = slots;
        for (std::size_t k = 0; k < slots; ++k) {
          const Vec3& p = take.at(f, k);
          if (used[k] || !p.allFinite()) continue;
          const double d = (p - last[t]).squaredNorm();
          if (d < best) {
            best = d;
            arg = k;
          }
        }
        if (arg == slots) continue;  // unmatched: ends
        used[arg] = 1;
        next.push_back(take.at(f, arg));
        next_id.push_back(id[t]);
        owner[f * slots + arg] = id[t];
      }
      for (std::size_t k = 0; k < slots; ++k)
        if (!used[k] && take.at(f, k).allFinite()) {
          owner[f * slots + k] = ids;
          next.push_back(take.at(f, k));
          next_id.push_back(ids++);
        }
      std::swap(last, next);
      std::swap(id, next_id);
    }
    benchmark::DoNotOptimize(owner);
  }
  state.counters["frames/s"] = benchmark::Counter(
      static_cast<double>(state.iterations() * state.range(0)), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_NaiveNearestNeighbour)->Arg(1200)->Arg(12000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
