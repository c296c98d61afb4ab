// C3D reading speed on an Intel float file (50 markers, 16 analog channels at 10 samples per
// frame, as a force-plate lab records), in bytes of file per second: the memory-mapped reader
// (map_c3d, then every point and analog value decoded block by block into buffers allocated once;
// or the whole file at once into fresh buffers, on one or two threads), the owning readers
// (read_c3d from the file, parse_c3d of bytes in memory), beside a memcpy of the same bytes (the
// floor any reader pays to touch them) and first touching the memory that the owning reader
// fills. The file is written once to the temporary folder, so the page cache is warm.
// Arg: the file's size in MB (8 for the smoke run; 300 for the figure in docs/PERFORMANCE.md).
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "kinema/core/file.hpp"
#include "kinema/io/c3d.hpp"
#include "kinema/io/c3d_mapped.hpp"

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

// The files written for a run, removed when the program ends.
struct TemporaryFiles {
  std::map<std::int64_t, std::filesystem::path> paths;
  TemporaryFiles() = default;
  TemporaryFiles(const TemporaryFiles&) = delete;
  TemporaryFiles& operator=(const TemporaryFiles&) = delete;
  ~TemporaryFiles() {
    std::error_code ignored;
    for (const auto& [size, path] : paths) std::filesystem::remove(path, ignored);
  }
};

// The same bytes as a file in the temporary folder (written once per size).
const std::filesystem::path& path_of_megabytes(std::int64_t megabytes) {
  static TemporaryFiles files;
  auto& path = files.paths[megabytes];
  if (!path.empty()) return path;
  path =
      std::filesystem::temp_directory_path() / fmt::format("kinema_bench_c3d_{}mb.c3d", megabytes);
  if (!kinema::core::write_file_atomic(path, file_of_megabytes(megabytes)).has_value())
    std::abort();
  return path;
}

// Frames decoded per call: the buffers (about 0.6 MB here) stay in cache from block to block.
constexpr std::size_t kBlockFrames = 256;

// map_c3d (open, mmap, the parameter section) and every point (positions, residuals, camera
// masks) and analog value decoded in blocks of kBlockFrames into buffers allocated once, outside
// the timed loop: what a consumer that streams a file pays.
void BM_Kinema_MappedDecodeC3d(benchmark::State& state) {
  const auto& path = path_of_megabytes(state.range(0));
  const auto bytes = std::filesystem::file_size(path);
  auto probe = kinema::io::map_c3d(path);
  if (!probe) std::abort();
  const auto& f = probe->file();
  const std::size_t points = kBlockFrames * f.point_count();
  const std::size_t analog =
      kBlockFrames * f.analog_count() * static_cast<std::size_t>(f.analog_samples_per_frame);
  std::vector<kinema::math::Vec3> positions(points);
  std::vector<float> residuals(points);
  std::vector<std::uint8_t> masks(points);
  std::vector<double> values(analog);
  for (auto _ : state) {
    auto mapped = kinema::io::map_c3d(path);
    const std::size_t frames = mapped->frame_count();
    for (std::size_t first = 0; first < frames; first += kBlockFrames) {
      const std::size_t n = std::min(kBlockFrames, frames - first);
      const std::size_t per_frame_analog = analog / kBlockFrames;
      kinema::io::decode_c3d_frames(*mapped, first, n,
                                    {.points = std::span(positions).first(n * f.point_count()),
                                     .residuals = std::span(residuals).first(n * f.point_count()),
                                     .camera_masks = std::span(masks).first(n * f.point_count()),
                                     .analog = std::span(values).first(n * per_frame_analog)});
      benchmark::DoNotOptimize(positions.data());
      benchmark::DoNotOptimize(values.data());
      benchmark::ClobberMemory();
    }
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_Kinema_MappedDecodeC3d)->Arg(8)->Arg(300)->Unit(benchmark::kMillisecond);

// map_c3d and the whole file decoded in one call into fresh, uninitialised buffers (allocated in
// the timed loop, first touched by the decoding), on state.range(1) threads: what a consumer that
// wants all of a file in memory pays, and what a second thread buys it. Real time (wall clock),
// since two threads' CPU time adds up.
void BM_Kinema_MappedWholeFileC3d(benchmark::State& state) {
  const auto& path = path_of_megabytes(state.range(0));
  const auto bytes = std::filesystem::file_size(path);
  const int threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    auto mapped = kinema::io::map_c3d(path);
    const auto& f = mapped->file();
    const std::size_t frames = mapped->frame_count();
    const std::size_t points = frames * f.point_count();
    const std::size_t analog =
        frames * f.analog_count() * static_cast<std::size_t>(f.analog_samples_per_frame);
    const std::unique_ptr<kinema::math::Vec3[]> positions(new kinema::math::Vec3[points]);
    const std::unique_ptr<float[]> residuals(new float[points]);
    const std::unique_ptr<std::uint8_t[]> masks(new std::uint8_t[points]);
    const std::unique_ptr<double[]> values(new double[analog]);
    kinema::io::decode_c3d_frames(*mapped, 0, frames,
                                  {.points = std::span(positions.get(), points),
                                   .residuals = std::span(residuals.get(), points),
                                   .camera_masks = std::span(masks.get(), points),
                                   .analog = std::span(values.get(), analog)},
                                  {.threads = threads});
    benchmark::DoNotOptimize(positions.get());
    benchmark::DoNotOptimize(values.get());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_Kinema_MappedWholeFileC3d)
    ->Args({8, 1})
    ->Args({300, 1})
    ->Args({300, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// read_c3d: the owning reader from the file (mapped, then decoded into a fresh C3dFile).
void BM_Kinema_ReadC3d(benchmark::State& state) {
  const auto& path = path_of_megabytes(state.range(0));
  const auto bytes = std::filesystem::file_size(path);
  for (auto _ : state) {
    auto f = kinema::io::read_c3d(path);
    benchmark::DoNotOptimize(f);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes));
}
BENCHMARK(BM_Kinema_ReadC3d)->Arg(8)->Arg(300)->Unit(benchmark::kMillisecond);

// parse_c3d of the bytes already in memory (the owning reader without the file).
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
