// C3D reading speed: parse_c3d on an in-memory Intel float file (50 markers, 16 analog channels at
// 10 samples per frame, as a force-plate lab records), in bytes per second, beside a memcpy of the
// same bytes (the floor any reader pays to touch them). Arg: the file's size in MB (8 for the
// smoke run; 300 for the figure in docs/PERFORMANCE.md).
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <map>
#include <string>

#include "kinema/io/c3d.hpp"

namespace {

const std::string& file_of_megabytes(std::int64_t megabytes) {
  static std::map<std::int64_t, std::string> cache;
  auto& bytes = cache[megabytes];
  if (!bytes.empty()) return bytes;
  constexpr std::size_t kMarkers = 50, kChannels = 16, kSamples = 10;
  const std::size_t frame_bytes = 4 * (4 * kMarkers + kChannels * kSamples);
  const auto frames = static_cast<std::size_t>(megabytes) * 1000000 / frame_bytes;
  kinema::io::C3dFile f;
  f.point_rate_hz = 100.0;
  f.frame_count = frames;
  for (std::size_t m = 0; m < kMarkers; ++m) f.point_labels.push_back(fmt::format("M{}", m));
  f.point_descriptions.assign(kMarkers, "");
  f.points.resize(frames * kMarkers);
  for (std::size_t i = 0; i < f.points.size(); ++i)
    f.points[i] = kinema::math::Vec3(std::sin(0.001 * static_cast<double>(i)), 100.0, 900.0);
  f.residuals.assign(f.points.size(), 1.0f);
  f.camera_masks.assign(f.points.size(), 7);
  for (std::size_t c = 0; c < kChannels; ++c) f.analog_labels.push_back(fmt::format("A{}", c));
  f.analog_units.assign(kChannels, "V");
  f.analog_descriptions.assign(kChannels, "");
  f.analog_samples_per_frame = kSamples;
  f.analog_rate_hz = 1000.0;
  f.analog.assign(frames * kChannels * kSamples, 0.25);
  bytes = kinema::io::format_c3d(f).value();
  return bytes;
}

void BM_Kinema_ParseC3d(benchmark::State& state) {
  const std::string& bytes = file_of_megabytes(state.range(0));
  const std::span data(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  for (auto _ : state) {
    auto f = kinema::io::parse_c3d(data);
    benchmark::DoNotOptimize(f);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(BM_Kinema_ParseC3d)->Arg(8)->Arg(300)->Unit(benchmark::kMillisecond);

void BM_Memcpy_SameBytes(benchmark::State& state) {
  const std::string& bytes = file_of_megabytes(state.range(0));
  std::string copy(bytes.size(), '\0');
  for (auto _ : state) {
    std::memcpy(copy.data(), bytes.data(), bytes.size());
    benchmark::DoNotOptimize(copy.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(BM_Memcpy_SameBytes)->Arg(8)->Arg(300)->Unit(benchmark::kMillisecond);

// The floor of any reader that returns doubles: allocating and first touching the memory that
// parse_c3d fills for the same file (points as 3 doubles, a float residual and a byte mask per
// point sample, a double per analog sample).
void BM_FirstTouch_OutputMemory(benchmark::State& state) {
  const std::string& bytes = file_of_megabytes(state.range(0));
  const auto f = kinema::io::parse_c3d(
      std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
  const std::size_t output =
      f->points.size() * (sizeof(kinema::math::Vec3) + 5) + f->analog.size() * sizeof(double);
  for (auto _ : state) {
    std::vector<double> memory;
    memory.reserve(output / sizeof(double));
    for (std::size_t i = 0; i < memory.capacity(); ++i) memory.push_back(0.5);
    benchmark::DoNotOptimize(memory.data());
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(BM_FirstTouch_OutputMemory)->Arg(8)->Arg(300)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
