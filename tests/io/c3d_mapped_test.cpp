// The memory-mapped C3D reader against the owning one on every file of ../shared/data/c3d (Intel,
// DEC, MIPS; integer and float: the same values bit for bit, the same refusals), and the ROTATION
// group against what ezc3d's, its MATLAB binder's and its Python binder's tests state for
// Theia3D's C3DRotationExample.c3d.
#include "kinema/io/c3d_mapped.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "c3d_test_files.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/core/file.hpp"
#include "kinema/io/c3d.hpp"

namespace {

using kinema::io::C3dFile;
using kinema::io::C3dStorage;
using kinema::math::Mat4;
using kinema::math::Vec3;

using kinema::test::every_c3d;

std::span<const std::uint8_t> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

template <class T>
bool same_bits(const std::vector<T>& a, std::span<const T> b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Decodes the whole of `m` in blocks of `block` frames into buffers allocated once.
struct Decoded {
  std::vector<Vec3> points;
  std::vector<float> residuals;
  std::vector<std::uint8_t> masks;
  std::vector<double> analog;
  std::vector<Mat4> rotations;
  std::vector<float> reliabilities;
};

C3dFile synthetic_rotations(std::size_t frames, int ratio);

Decoded decode_in_blocks(const kinema::io::C3dMapped& m, std::size_t block, double point_scale,
                         int threads = 1) {
  const C3dFile& f = m.file();
  const std::size_t per_frame_analog =
      f.analog_count() * static_cast<std::size_t>(f.analog_samples_per_frame);
  const std::size_t per_frame_rotations =
      f.rotations.count() * static_cast<std::size_t>(f.rotations.ratio);
  std::vector<Vec3> points(block * f.point_count());
  std::vector<float> residuals(points.size());
  std::vector<std::uint8_t> masks(points.size());
  std::vector<double> analog(block * per_frame_analog);
  std::vector<Mat4> rotations(block * per_frame_rotations);
  std::vector<float> reliabilities(rotations.size());
  Decoded all;
  for (std::size_t first = 0; first < m.frame_count(); first += block) {
    const std::size_t n = std::min(block, m.frame_count() - first);
    const std::size_t np = n * f.point_count(), na = n * per_frame_analog,
                      nr = n * per_frame_rotations;
    kinema::io::decode_c3d_frames(m, first, n,
                                  {.points = std::span(points).first(np),
                                   .residuals = std::span(residuals).first(np),
                                   .camera_masks = std::span(masks).first(np),
                                   .analog = std::span(analog).first(na),
                                   .rotations = std::span(rotations).first(nr),
                                   .rotation_reliabilities = std::span(reliabilities).first(nr)},
                                  {.point_scale = point_scale, .threads = threads});
    all.points.insert(all.points.end(), points.begin(), points.begin() + static_cast<long>(np));
    all.residuals.insert(all.residuals.end(), residuals.begin(),
                         residuals.begin() + static_cast<long>(np));
    all.masks.insert(all.masks.end(), masks.begin(), masks.begin() + static_cast<long>(np));
    all.analog.insert(all.analog.end(), analog.begin(), analog.begin() + static_cast<long>(na));
    all.rotations.insert(all.rotations.end(), rotations.begin(),
                         rotations.begin() + static_cast<long>(nr));
    all.reliabilities.insert(all.reliabilities.end(), reliabilities.begin(),
                             reliabilities.begin() + static_cast<long>(nr));
  }
  return all;
}

// Every file: map_c3d refuses what parse_c3d refuses, with the same sentence; otherwise the
// metadata agree, and decoding in blocks of 7 frames (block boundaries inside the file, a short
// last block), and the whole file on two threads, give parse_c3d's arrays bit for bit; read_c3d
// (mapped) equals parse_c3d of the bytes; and with a point scale of metres, the points equal
// trajectories_of's (points at the origin kept).
TEST(C3dMapped, DecodesEveryFileExactlyAsParseC3d) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  int compared = 0, refused = 0, threaded = 0;
  for (const auto& path : every_c3d(data)) {
    SCOPED_TRACE(path.string());
    const auto bytes = kinema::core::read_file(path);
    ASSERT_TRUE(bytes.has_value());
    const auto parsed = kinema::io::parse_c3d(as_bytes(*bytes), path.string());
    auto mapped = kinema::io::map_c3d(path);
    ASSERT_EQ(parsed.has_value(), mapped.has_value());
    const auto read = kinema::io::read_c3d(path);
    ASSERT_EQ(parsed.has_value(), read.has_value());
    if (!parsed) {
      EXPECT_EQ(mapped.error().to_string(), parsed.error().to_string());
      EXPECT_EQ(read.error().to_string(), parsed.error().to_string());
      ++refused;
      continue;
    }
    const C3dFile& p = *parsed;
    const C3dFile& meta = mapped->file();
    EXPECT_EQ(mapped->bytes().size(), bytes->size());
    EXPECT_EQ(meta.frame_count, p.frame_count);
    EXPECT_EQ(meta.first_frame, p.first_frame);
    EXPECT_EQ(meta.processor, p.processor);
    EXPECT_EQ(meta.storage, p.storage);
    EXPECT_EQ(meta.point_labels, p.point_labels);
    EXPECT_EQ(meta.analog_labels, p.analog_labels);
    EXPECT_EQ(meta.parameters.size(), p.parameters.size());
    EXPECT_EQ(meta.events.size(), p.events.size());
    EXPECT_EQ(meta.warnings, p.warnings);
    EXPECT_EQ(meta.rotations.labels, p.rotations.labels);
    EXPECT_TRUE(meta.points.empty() && meta.analog.empty() && meta.rotations.transforms.empty());

    const Decoded d = decode_in_blocks(*mapped, 7, 1.0);
    EXPECT_TRUE(same_bits(p.points, std::span<const Vec3>(d.points)));
    EXPECT_TRUE(same_bits(p.residuals, std::span<const float>(d.residuals)));
    EXPECT_TRUE(same_bits(p.camera_masks, std::span<const std::uint8_t>(d.masks)));
    EXPECT_TRUE(same_bits(p.analog, std::span<const double>(d.analog)));
    EXPECT_TRUE(same_bits(p.rotations.transforms, std::span<const Mat4>(d.rotations)));
    EXPECT_TRUE(same_bits(p.rotations.reliabilities, std::span<const float>(d.reliabilities)));

    EXPECT_TRUE(same_bits(p.points, std::span<const Vec3>(read->points)));
    EXPECT_TRUE(same_bits(p.residuals, std::span<const float>(read->residuals)));
    EXPECT_TRUE(same_bits(p.analog, std::span<const double>(read->analog)));
    EXPECT_EQ(read->parameters.size(), p.parameters.size());

    // The whole file in one call on two threads (ranges of at least 512 frames each).
    const Decoded whole =
        decode_in_blocks(*mapped, std::max<std::size_t>(1, p.frame_count), 1.0, 2);
    EXPECT_TRUE(same_bits(p.points, std::span<const Vec3>(whole.points)));
    EXPECT_TRUE(same_bits(p.camera_masks, std::span<const std::uint8_t>(whole.masks)));
    EXPECT_TRUE(same_bits(p.analog, std::span<const double>(whole.analog)));
    EXPECT_TRUE(same_bits(p.rotations.transforms, std::span<const Mat4>(whole.rotations)));
    if (p.frame_count >= 1024) ++threaded;

    const double metres = kinema::io::c3d_unit_scale(p.point_units);
    if (auto t = kinema::io::trajectories_of(p, {.origin_is_gap = false}); t.has_value()) {
      const Decoded si = decode_in_blocks(*mapped, 64, metres);
      EXPECT_TRUE(same_bits(t->positions, std::span<const Vec3>(si.points)));
    }
    ++compared;
  }
  EXPECT_GE(compared, 32);
  EXPECT_GE(refused, 1);   // btk_others/Empty.c3d
  EXPECT_GE(threaded, 4);  // files long enough to be split between the two threads
}

TEST(C3dMapped, SkippedOutputsAreNotWrittenAndOthersStillAgree) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto path = data / "c3d/c3d_org_samples/sample01/Eb015si.c3d";  // MIPS, integer
  const auto parsed = kinema::io::read_c3d(path);
  auto mapped = kinema::io::map_c3d(path);
  ASSERT_TRUE(parsed && mapped);
  const std::size_t first = 100, frames = 50;
  std::vector<double> analog(frames * 16 * 4, -7.0);
  kinema::io::decode_c3d_frames(*mapped, first, frames, {.analog = analog});
  EXPECT_EQ(0, std::memcmp(analog.data(), parsed->analog.data() + first * 16 * 4,
                           analog.size() * sizeof(double)));
  std::vector<float> residuals(frames * 26, -7.0f);
  kinema::io::decode_c3d_frames(*mapped, first, frames, {.residuals = residuals});
  EXPECT_EQ(0, std::memcmp(residuals.data(), parsed->residuals.data() + first * 26,
                           residuals.size() * sizeof(float)));
}

TEST(C3dMapped, ABufferOfTheWrongSizeOrFramesOutsideTheFileTripTheContract) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  auto mapped = kinema::io::map_c3d(data / "c3d/c3d_org_samples/sample01/Eb015pr.c3d");
  ASSERT_TRUE(mapped.has_value()) << mapped.error().to_string();
  static int assertions = 0;
  assertions = 0;
  const auto previous = kinema::core::set_assertion_handler(
      [](const kinema::core::AssertionSite&, std::string_view) { ++assertions; });
  std::vector<Vec3> points(3 * 26 - 1, Vec3::Constant(-7.0));
  kinema::io::decode_c3d_frames(*mapped, 0, 3, {.points = points});
  std::vector<Vec3> enough(3 * 26, Vec3::Constant(-7.0));
  kinema::io::decode_c3d_frames(*mapped, 448, 3, {.points = enough});
  kinema::core::set_assertion_handler(previous);
  EXPECT_EQ(assertions, 2);
  const Vec3 untouched = Vec3::Constant(-7.0);
  for (const auto& p : points) {
    EXPECT_EQ(p, untouched);
  }
  for (const auto& p : enough) {
    EXPECT_EQ(p, untouched);
  }
}

TEST(C3dMapped, IoFailuresNameTheFile) {
  const auto dir = std::filesystem::path(testing::TempDir());
  const auto missing = dir / "no_such_take.c3d";
  auto m = kinema::io::map_c3d(missing);
  ASSERT_FALSE(m.has_value());
  EXPECT_EQ(m.error().code, kinema::core::ErrorCode::kIo);
  EXPECT_EQ(m.error().to_string(),
            missing.string() + ": cannot open for reading: No such file or directory");
  auto d = kinema::io::map_c3d(dir);
  ASSERT_FALSE(d.has_value());
  EXPECT_EQ(d.error().code, kinema::core::ErrorCode::kIo);
  EXPECT_NE(d.error().to_string().find("is a directory"), std::string::npos);
  const auto empty = dir / "empty_take.c3d";
  ASSERT_TRUE(kinema::core::write_file_atomic(empty, "").has_value());
  auto e = kinema::io::map_c3d(empty);
  ASSERT_FALSE(e.has_value());
  EXPECT_EQ(
      e.error().to_string(),
      empty.string() + ": byte 0: the file has 0 bytes; a C3D file starts with a 512-byte header");
}

// Damaged files: map_c3d refuses each with parse_c3d's sentence and byte offset.
TEST(C3dMapped, RefusesDamagedFilesWithParseC3dsSentences) {
  kinema::io::C3dFile f = synthetic_rotations(20, 1);
  const std::string good = *kinema::io::format_c3d(f);
  std::vector<std::string> damaged{
      good.substr(0, 100),          good, good, good, good.substr(0, good.size() - 1024),
      good.substr(0, 2 * 512 + 100)};
  damaged[1][1] = 0;         // not a C3D file
  damaged[2][512 + 3] = 99;  // an unknown processor
  damaged[3][0] = 100;       // parameters past the end
  const auto path = std::filesystem::path(testing::TempDir()) / "damaged.c3d";
  for (std::size_t i = 0; i < damaged.size(); ++i) {
    SCOPED_TRACE(i);
    ASSERT_TRUE(kinema::core::write_file_atomic(path, damaged[i]).has_value());
    const auto parsed = kinema::io::parse_c3d(as_bytes(damaged[i]), path.string());
    ASSERT_FALSE(parsed.has_value());
    const auto mapped = kinema::io::map_c3d(path);
    ASSERT_FALSE(mapped.has_value());
    EXPECT_EQ(mapped.error().to_string(), parsed.error().to_string());
    EXPECT_EQ(mapped.error().code, kinema::core::ErrorCode::kParse);
  }
}

// A file that cannot be mapped (a pipe) is read into memory instead, with the same result.
TEST(C3dMapped, APipeIsReadInsteadOfMapped) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto source = data / "c3d/c3d_org_samples/sample01/Eb015vr.c3d";  // DEC, float
  const auto bytes = kinema::core::read_file(source);
  ASSERT_TRUE(bytes.has_value());
  const auto fifo = std::filesystem::path(testing::TempDir()) / "c3d_mapped_test.fifo";
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] {
    std::ofstream out(fifo, std::ios::binary);
    out.write(bytes->data(), static_cast<std::streamsize>(bytes->size()));
  });
  auto mapped = kinema::io::map_c3d(fifo);
  writer.join();
  std::filesystem::remove(fifo);
  ASSERT_TRUE(mapped.has_value()) << mapped.error().to_string();
  EXPECT_EQ(mapped->bytes().size(), bytes->size());
  const auto parsed = kinema::io::parse_c3d(as_bytes(*bytes));
  ASSERT_TRUE(parsed.has_value());
  const Decoded d = decode_in_blocks(*mapped, 100, 1.0);
  EXPECT_TRUE(same_bits(parsed->points, std::span<const Vec3>(d.points)));
  EXPECT_TRUE(same_bits(parsed->analog, std::span<const double>(d.analog)));
}

}  // namespace

namespace {

// Theia3D's example as ezc3d's tests state it: 21 bodies, 340 frames at 85 Hz (RATIO 1);
// frame 5, body 2, element (2, 3) = 931.63824 (ezc3d's C++ and Python tests); body 15, frame
// 256 (1-based) the matrix of ezc3d's MATLAB test; the sum over the valid transforms' 16 values
// 9367047.137371358 (C++ test) and over every value that is not NaN 9367125.137371363 (Python
// test's nansum, which adds the bottom rows [0 0 0 1] of the 78 invalid samples).
TEST(C3dRotations, ReadsTheExampleAsEzc3dsTestsStateIt) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto path = data / "c3d/ezc3d_testfiles/C3DRotationExample.c3d";
  const auto f = kinema::io::read_c3d(path);
  ASSERT_TRUE(f.has_value()) << f.error().to_string();
  EXPECT_EQ(f->point_count(), 0u);
  EXPECT_EQ(f->frame_count, 340u);
  EXPECT_EQ(f->max_interpolation_gap, 10);
  EXPECT_FLOAT_EQ(static_cast<float>(f->point_scale), -1.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(f->point_rate_hz), 85.0f);
  EXPECT_EQ(f->groups.size(), 8u);  // ezc3d counts 9: it adds FORCE_PLATFORM
  const auto& r = f->rotations;
  ASSERT_EQ(r.count(), 21u);
  EXPECT_EQ(f->find("ROTATION", "DATA_START")->count_value(), 6);
  EXPECT_EQ(r.ratio, 1);
  EXPECT_DOUBLE_EQ(r.rate_hz, 85.0);
  EXPECT_EQ(r.labels[0], "worldbody_4X4");
  EXPECT_EQ(r.labels[20], "head_4X4");
  EXPECT_EQ(r.descriptions.size(), 21u);
  ASSERT_EQ(r.transforms.size(), 340u * 21u);
  ASSERT_EQ(r.reliabilities.size(), 340u * 21u);
  EXPECT_FLOAT_EQ(static_cast<float>(r.transforms[5 * 21 + 2](2, 3)), 931.63824f);
  EXPECT_NEAR(r.transforms[5 * 21 + 2](2, 3), 931.6382446289062, 1e-6);
  Mat4 matlab;
  matlab << -0.4584634900, 0.8721544743, -0.1707565784, -455.0068664551,  //
      -0.3688277900, -0.3615344167, -0.8563054204, 1048.7111816406,       //
      -0.8085649610, -0.3296049833, 0.4874251187, 991.1699218750,         //
      0.0, 0.0, 0.0, 1.0;
  EXPECT_LT((r.transforms[255 * 21 + 14] - matlab).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_TRUE(r.valid(255, 14));
  EXPECT_DOUBLE_EQ(r.transforms.back()(3, 3), 1.0);  // the Python test's last raveled value
  double valid_sum = 0.0, nan_sum = 0.0;
  for (std::size_t i = 0; i < r.transforms.size(); ++i)
    for (int k = 0; k < 16; ++k) {
      const double v = r.transforms[i](k % 4, k / 4);
      if (std::isnan(v)) continue;
      nan_sum += v;
      if (r.reliabilities[i] >= 0.0f) valid_sum += v;
    }
  EXPECT_NEAR(valid_sum, 9367047.137371358, 1e-6);
  EXPECT_NEAR(nan_sum, 9367125.137371363, 1e-6);
  // The transforms are rigid where valid: an orthonormal rotation block, a [0 0 0 1] bottom row.
  for (std::size_t i = 0; i < r.transforms.size(); ++i) {
    if (r.reliabilities[i] < 0.0f) continue;
    const Mat4& m = r.transforms[i];
    ASSERT_LT((m.topLeftCorner<3, 3>().transpose() * m.topLeftCorner<3, 3>() -
               kinema::math::Mat3::Identity())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-5)
        << i;
    ASSERT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1)) << i;
  }
}

// ezc3d's test writes the example back and reads the same values: so must kinema, and with the
// mapped reader, the translations in metres on request.
TEST(C3dRotations, TheExampleRoundTripsThroughTheWriter) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto f = kinema::io::read_c3d(data / "c3d/ezc3d_testfiles/C3DRotationExample.c3d");
  ASSERT_TRUE(f.has_value());
  const auto bytes = kinema::io::format_c3d(*f);
  ASSERT_TRUE(bytes.has_value()) << bytes.error().to_string();
  const auto back = kinema::io::parse_c3d(as_bytes(*bytes));
  ASSERT_TRUE(back.has_value()) << back.error().to_string();
  EXPECT_EQ(back->rotations.labels, f->rotations.labels);
  EXPECT_EQ(back->rotations.descriptions, f->rotations.descriptions);
  EXPECT_EQ(back->rotations.ratio, 1);
  EXPECT_DOUBLE_EQ(back->rotations.rate_hz, 85.0);
  ASSERT_EQ(back->rotations.transforms.size(), f->rotations.transforms.size());
  for (std::size_t i = 0; i < f->rotations.transforms.size(); ++i) {
    const Mat4& a = f->rotations.transforms[i];
    const Mat4& b = back->rotations.transforms[i];
    for (int k = 0; k < 16; ++k) {
      ASSERT_TRUE(a(k % 4, k / 4) == b(k % 4, k / 4) ||
                  (std::isnan(a(k % 4, k / 4)) && std::isnan(b(k % 4, k / 4))))
          << i << " " << k;
    }
  }
  EXPECT_TRUE(
      same_bits(f->rotations.reliabilities, std::span<const float>(back->rotations.reliabilities)));
}

C3dFile synthetic_rotations(std::size_t frames, int ratio) {
  C3dFile f;
  f.point_rate_hz = 50.0;
  f.frame_count = frames;
  f.point_labels = {"A", "B"};
  f.point_descriptions = {"", ""};
  for (std::size_t i = 0; i < frames * 2; ++i)
    f.points.emplace_back(static_cast<double>(i), 10.0 + static_cast<double>(i % 7), 1000.0);
  f.residuals.assign(f.points.size(), 0.5f);
  f.camera_masks.assign(f.points.size(), 3);
  f.rotations.labels = {"pelvis", "thigh", "shank"};
  f.rotations.descriptions = {"", "left thigh", ""};
  f.rotations.ratio = ratio;
  f.rotations.rate_hz = 50.0 * ratio;
  const std::size_t samples = frames * static_cast<std::size_t>(ratio) * 3;
  for (std::size_t i = 0; i < samples; ++i) {
    const Eigen::AngleAxisd turn(0.01 * static_cast<double>(i), Vec3(0.0, 0.6, 0.8));
    Mat4 m = Mat4::Identity();
    // Float values, as the file stores them, rounded through a volatile: g++ 12 at -O3
    // vectorises a double → float → double round trip here into no rounding at all.
    const kinema::math::Mat3 rotation = turn.toRotationMatrix();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        volatile float rounded = static_cast<float>(rotation(r, c));
        m(r, c) = rounded;
      }
    m.block<3, 1>(0, 3) = Vec3(100.0 + static_cast<double>(i), -20.0, 930.5);
    const bool hidden = i % 11 == 4;
    if (hidden) m.topRows<3>().setConstant(std::numeric_limits<double>::quiet_NaN());
    f.rotations.transforms.push_back(m);
    f.rotations.reliabilities.push_back(hidden ? -1.0f : 0.25f * static_cast<float>(i % 3));
  }
  return f;
}

// A rotation section after point data, two samples per frame, in integer and float files: read
// back bit for bit (the transforms are floats), by parse_c3d and by the mapped reader (in metres
// too), and the parameters say where the section starts.
TEST(C3dRotations, SyntheticRotationsRoundTripInBothStorages) {
  const C3dFile f = synthetic_rotations(40, 2);
  for (const auto storage : {C3dStorage::kFloat, C3dStorage::kInteger}) {
    SCOPED_TRACE(std::string(kinema::io::to_string(storage)));
    const auto bytes = kinema::io::format_c3d(f, {.storage = storage});
    ASSERT_TRUE(bytes.has_value()) << bytes.error().to_string();
    const auto back = kinema::io::parse_c3d(as_bytes(*bytes));
    ASSERT_TRUE(back.has_value()) << back.error().to_string();
    EXPECT_EQ(back->storage, storage);
    EXPECT_EQ(back->rotations.labels, f.rotations.labels);
    EXPECT_EQ(back->rotations.descriptions, f.rotations.descriptions);
    EXPECT_EQ(back->rotations.ratio, 2);
    EXPECT_DOUBLE_EQ(back->rotations.rate_hz, 100.0);
    EXPECT_EQ(back->find("ROTATION", "USED")->count_value(), 3);
    const std::size_t data_start =
        static_cast<std::size_t>(back->find("POINT", "DATA_START")->count_value());
    const std::size_t point_bytes = 40 * 2 * 4 * (storage == C3dStorage::kFloat ? 4 : 2);
    EXPECT_EQ(static_cast<std::size_t>(back->find("ROTATION", "DATA_START")->count_value()),
              data_start + (point_bytes + 511) / 512);
    ASSERT_EQ(back->rotations.transforms.size(), f.rotations.transforms.size());
    for (std::size_t i = 0; i < f.rotations.transforms.size(); ++i) {
      const Mat4& a = f.rotations.transforms[i];
      const Mat4& b = back->rotations.transforms[i];
      ASSERT_EQ(a.hasNaN(), b.hasNaN()) << i;
      if (!a.hasNaN()) {
        ASSERT_EQ(a, b) << i;
      }
      ASSERT_EQ(back->rotations.valid(i / 3, i % 3), f.rotations.reliabilities[i] >= 0.0f);
    }
    EXPECT_TRUE(same_bits(f.rotations.reliabilities,
                          std::span<const float>(back->rotations.reliabilities)));

    const auto path = std::filesystem::path(testing::TempDir()) /
                      fmt::format("rotations_{}.c3d", kinema::io::to_string(storage));
    ASSERT_TRUE(kinema::io::write_c3d(path, f, {.storage = storage}).has_value());
    auto mapped = kinema::io::map_c3d(path);
    ASSERT_TRUE(mapped.has_value()) << mapped.error().to_string();
    std::vector<Mat4> block(5 * 2 * 3);
    kinema::io::decode_c3d_frames(*mapped, 10, 5, {.rotations = block}, {.point_scale = 1e-3});
    for (std::size_t i = 0; i < block.size(); ++i) {
      const Mat4& stored = back->rotations.transforms[10 * 2 * 3 + i];
      if (stored.hasNaN()) continue;
      EXPECT_EQ(Mat4(block[i]).topLeftCorner(3, 3), stored.topLeftCorner(3, 3)) << i;
      EXPECT_EQ(Mat4(block[i]).col(3).head(3), stored.col(3).head(3) * 1e-3) << i;
    }
  }
}

// A minimal C3D file built byte by byte in any processor's convention: no points or analog
// channels, `frames` frames at 60 Hz, and a ROTATION group of `bodies` bodies (RATIO 1) whose
// section holds `values` (17 per sample and body) from block 3.
std::string rotation_file(kinema::io::C3dProcessor processor, std::size_t frames,
                          std::size_t bodies, const std::vector<float>& values) {
  using kinema::io::C3dProcessor;
  const bool big = processor == C3dProcessor::kMips;
  std::string out;
  const auto u8 = [&](int v) { out.push_back(static_cast<char>(v & 0xff)); };
  const auto i16 = [&](int v) {
    const auto w = static_cast<std::uint16_t>(v);
    if (big) {
      u8(w >> 8);
      u8(w);
    } else {
      u8(w);
      u8(w >> 8);
    }
  };
  const auto f32 = [&](float v) {
    if (processor == C3dProcessor::kDec) v *= 4.0f;  // VAX F: a quarter of the IEEE reading
    std::uint32_t b = 0;
    std::memcpy(&b, &v, 4);
    const std::uint8_t le[4] = {static_cast<std::uint8_t>(b), static_cast<std::uint8_t>(b >> 8),
                                static_cast<std::uint8_t>(b >> 16),
                                static_cast<std::uint8_t>(b >> 24)};
    if (processor == C3dProcessor::kIntel) {
      for (int k : {0, 1, 2, 3}) u8(le[k]);
    } else if (processor == C3dProcessor::kMips) {
      for (int k : {3, 2, 1, 0}) u8(le[k]);
    } else {
      for (int k : {2, 3, 0, 1}) u8(le[k]);  // the 16-bit halves swapped
    }
  };
  const auto pad = [&] { out.resize((out.size() + 511) / 512 * 512, '\0'); };
  // Header: parameter block 2, no points or analog, frames 1…frames, scale −1, data block 3.
  u8(2);
  u8(0x50);
  i16(0);
  i16(0);
  i16(1);
  i16(static_cast<int>(frames));
  i16(0);
  f32(-1.0f);
  i16(3);
  i16(0);
  f32(60.0f);
  pad();
  // Parameters: ROTATION (group 1) with USED, RATIO, DATA_START and LABELS.
  u8(1);
  u8(0x50);
  u8(1);  // one block of parameters
  u8(processor == C3dProcessor::kIntel ? 84 : processor == C3dProcessor::kDec ? 85 : 86);
  const auto entry = [&](const std::string& name, int id, const std::string& body) {
    u8(static_cast<int>(name.size()));
    u8(id);
    out += name;
    i16(static_cast<int>(body.size() + 2));
    out += body;
  };
  std::string group;
  group.push_back('\0');  // no description
  entry("ROTATION", -1, group);
  const auto int_parameter = [&](const std::string& name, int v) {
    std::string saved;
    std::swap(saved, out);
    u8(2);  // int16
    u8(0);  // scalar
    i16(v);
    u8(0);  // no description
    std::string body;
    std::swap(body, out);
    out = std::move(saved);
    entry(name, 1, body);
  };
  int_parameter("USED", static_cast<int>(bodies));
  int_parameter("RATIO", 1);
  int_parameter("DATA_START", 3);
  std::string labels;
  labels += static_cast<char>(-1);  // char
  labels += static_cast<char>(2);
  labels += static_cast<char>(4);
  labels += static_cast<char>(bodies);
  for (std::size_t b = 0; b < bodies; ++b) labels += fmt::format("RB{:02}", b);
  labels.push_back('\0');
  entry("LABELS", 1, labels);
  u8(0);
  u8(0);
  pad();
  for (float v : values) f32(v);
  pad();
  return out;
}

// The same rotations stored by Intel, DEC and MIPS processors read identically, through
// parse_c3d and the mapped reader.
TEST(C3dRotations, IntelDecAndMipsSectionsReadIdentically) {
  using kinema::io::C3dProcessor;
  const std::size_t frames = 9, bodies = 2;
  std::vector<float> values;
  for (std::size_t i = 0; i < frames * bodies; ++i) {
    for (int k = 0; k < 16; ++k)  // column-major: element (k % 4, k / 4)
      values.push_back(k % 5 == 0 ? 1.0f : 0.25f * static_cast<float>(k) - static_cast<float>(i));
    values.push_back(i % 4 == 3 ? -1.0f : 0.5f);
  }
  for (const auto processor : {C3dProcessor::kIntel, C3dProcessor::kDec, C3dProcessor::kMips}) {
    SCOPED_TRACE(std::string(kinema::io::to_string(processor)));
    const std::string bytes = rotation_file(processor, frames, bodies, values);
    const auto f = kinema::io::parse_c3d(as_bytes(bytes), "built.c3d");
    ASSERT_TRUE(f.has_value()) << f.error().to_string();
    EXPECT_EQ(f->processor, processor);
    EXPECT_EQ(f->frame_count, frames);
    ASSERT_EQ(f->rotations.count(), bodies);
    EXPECT_EQ(f->rotations.labels[1], "RB01");
    EXPECT_DOUBLE_EQ(f->rotations.rate_hz, 60.0);
    ASSERT_EQ(f->rotations.transforms.size(), frames * bodies);
    for (std::size_t i = 0; i < frames * bodies; ++i) {
      for (int k = 0; k < 16; ++k) {
        ASSERT_EQ(f->rotations.transforms[i](k % 4, k / 4),
                  values[17 * i + static_cast<std::size_t>(k)])
            << i << " " << k;
      }
      ASSERT_EQ(f->rotations.reliabilities[i], values[17 * i + 16]) << i;
      ASSERT_EQ(f->rotations.valid(i / bodies, i % bodies), i % 4 != 3) << i;
    }
    const auto path = std::filesystem::path(testing::TempDir()) /
                      fmt::format("built_{}.c3d", kinema::io::to_string(processor));
    ASSERT_TRUE(kinema::core::write_file_atomic(path, bytes).has_value());
    auto mapped = kinema::io::map_c3d(path);
    ASSERT_TRUE(mapped.has_value()) << mapped.error().to_string();
    const Decoded d = decode_in_blocks(*mapped, 4, 1.0);
    EXPECT_TRUE(same_bits(f->rotations.transforms, std::span<const Mat4>(d.rotations)));
    EXPECT_TRUE(same_bits(f->rotations.reliabilities, std::span<const float>(d.reliabilities)));
  }
}

// A damaged ROTATION group or section is refused in one sentence naming the byte.
TEST(C3dRotations, DamagedRotationSectionsAreRefusedNamingTheByte) {
  const std::string good = *kinema::io::format_c3d(synthetic_rotations(20, 1));
  ASSERT_TRUE(kinema::io::parse_c3d(as_bytes(good)).has_value());
  const auto message = [](const std::string& bytes) {
    auto r = kinema::io::parse_c3d(as_bytes(bytes), "take.c3d");
    return r ? std::string("read") : r.error().to_string();
  };
  const std::string truncated = good.substr(0, good.size() - 1024);
  const std::size_t rotation_start =
      (static_cast<std::size_t>(
           kinema::io::parse_c3d(as_bytes(good))->find("ROTATION", "DATA_START")->count_value()) -
       1) *
      512;
  const std::size_t complete = (truncated.size() - rotation_start) / (3 * 68);
  EXPECT_EQ(message(truncated),
            fmt::format("take.c3d: byte {}: the ROTATION data section holds {} complete frames of "
                        "204 bytes; the file announces 20",
                        rotation_start + complete * 204, complete));
  // ROTATION:DATA_START's value (the second DATA_START entry; type, dimensions, then the int16).
  const std::size_t entry = good.find("DATA_START", good.find("DATA_START") + 1);
  ASSERT_NE(entry, std::string::npos);
  const std::size_t value = entry + 10 + 2 + 2;
  std::string zero = good;
  zero[value] = 0;
  zero[value + 1] = 0;
  EXPECT_EQ(message(zero),
            "take.c3d: byte 512: ROTATION:USED is 3 but ROTATION:DATA_START is absent or 0");
  std::string far = good;
  far[value] = 0x30;
  far[value + 1] = 0x75;  // block 30,000
  EXPECT_EQ(message(far),
            fmt::format("take.c3d: byte 512: the ROTATION data start at block 30000 (byte "
                        "15359488), past the end of the file ({} bytes)",
                        good.size()));
  EXPECT_NE(kinema::io::parse_c3d(as_bytes(good), "x", {.max_values = 20 * 8 + 100})
                .error()
                .to_string()
                .find("rotation values"),
            std::string::npos);
  // Sizes that disagree are refused by the writer.
  C3dFile bad = synthetic_rotations(4, 1);
  bad.rotations.reliabilities.pop_back();
  const auto refused = kinema::io::format_c3d(bad);
  ASSERT_FALSE(refused.has_value());
  EXPECT_NE(refused.error().message.find("need 12 transforms"), std::string::npos)
      << refused.error().message;
}

}  // namespace
