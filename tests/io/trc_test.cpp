// TRC: BTK's expectations on its sample files, real files round-tripped, units, occlusions, and
// every malformed input failing at the right line and column.
#include "kinema/io/trc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "kinema_test/shared_data.hpp"

namespace kinema::io {
namespace {

constexpr const char* kSmall =
    "PathFileType\t4\t(X/Y/Z)\tsmall.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumF"
    "rames\n"
    "100.00\t100.00\t3\t2\tmm\t100.00\t1\t3\n"
    "Frame#\tTime\tLASI\t\t\tRASI\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
    "\n"
    "1\t0.000\t1.5\t2.5\t3.5\t10\t20\t30\n"
    "2\t0.010\t\t\t\t11\t21\t31\n"
    "3\t0.020\t1.7\t2.7\t3.7\t12\t22\t32\t\t\n";

TEST(Trc, ReadsMarkersUnitsAndOcclusions) {
  const auto data = parse_trc(kSmall, "small.trc");
  ASSERT_TRUE(data) << data.error().to_string();
  EXPECT_EQ(data->trajectories.frame_rate, 100.0);
  EXPECT_EQ(data->units, "mm");
  ASSERT_EQ(data->trajectories.markers.size(), 2U);
  EXPECT_EQ(data->trajectories.markers[1], "RASI");
  ASSERT_EQ(data->trajectories.frame_count(), 3U);
  EXPECT_EQ(data->first_frame(), 1);
  EXPECT_NEAR(data->trajectories.at(0, 0).x(), 0.0015, 1e-18);  // metres inside
  EXPECT_NEAR(data->trajectories.at(2, 1).z(), 0.032, 1e-18);
  EXPECT_TRUE(std::isnan(data->trajectories.at(1, 0).x()));
  EXPECT_NEAR(data->trajectories.times[2], 0.02, 1e-18);
  // CRLF reads the same.
  std::string crlf;
  for (const char c : std::string(kSmall)) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const auto same = parse_trc(crlf);
  ASSERT_TRUE(same) << same.error().to_string();
  EXPECT_EQ(same->trajectories.positions.size(), data->trajectories.positions.size());
  EXPECT_EQ(same->trajectories.at(2, 1), data->trajectories.at(2, 1));
}

TEST(Trc, WritesAndReadsBack) {
  const auto data = parse_trc(kSmall).value();
  const auto text = format_trc(data);
  ASSERT_TRUE(text) << text.error().to_string();
  const auto back = parse_trc(*text);
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(back->trajectories.markers, data.trajectories.markers);
  EXPECT_EQ(back->frame_numbers, data.frame_numbers);
  for (std::size_t i = 0; i < data.trajectories.positions.size(); ++i) {
    if (!data.trajectories.positions[i].allFinite()) {
      EXPECT_FALSE(back->trajectories.positions[i].allFinite());
      continue;
    }
    EXPECT_LT((back->trajectories.positions[i] - data.trajectories.positions[i]).norm(), 1e-12);
  }
  // Another unit: the same metres.
  TrcData metres = data;
  metres.units = "m";
  const auto in_m = parse_trc(format_trc(metres, {.decimals = 9}).value()).value();
  EXPECT_NEAR(in_m.trajectories.at(0, 0).x(), 0.0015, 1e-12);
  // Invalid data is refused, atomically: no file appears.
  TrcData bad = data;
  bad.units = "furlong";
  EXPECT_FALSE(format_trc(bad));
  bad = data;
  bad.trajectories.markers[0] = "has\ttab";
  EXPECT_FALSE(format_trc(bad));
  bad = data;
  bad.trajectories.positions.pop_back();
  EXPECT_FALSE(format_trc(bad));
  const auto file = std::filesystem::temp_directory_path() / "kinema_trc_bad.trc";
  std::filesystem::remove(file);
  EXPECT_FALSE(write_trc(file, bad));
  EXPECT_FALSE(std::filesystem::exists(file));
  ASSERT_TRUE(write_trc(file, data));
  EXPECT_EQ(read_trc(file)->trajectories.markers, data.trajectories.markers);
  std::filesystem::remove(file);
}

TEST(Trc, WritesMarkerTrajectoriesWithKinemasHeader) {
  mocap::MarkerTrajectories t = mocap::make_trajectories({"U1", "U2"}, 3, 120.0);
  EXPECT_EQ(t.times[2], 2.0 / 120.0);
  EXPECT_FALSE(t.at(1, 1).allFinite());  // not seen until set
  t.at(0, 0) = math::Vec3(0.1, 0.2, 0.3);
  t.at(2, 1) = math::Vec3(-1.25, 0.5, 2.0);
  ASSERT_TRUE(t.validate());
  const auto file = std::filesystem::temp_directory_path() / "kinema_trc_trajectories.trc";
  ASSERT_TRUE(write_trc(file, t, {.decimals = 7}));
  const auto back = read_trc(file);
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(back->source_name, "kinema_trc_trajectories.trc");
  EXPECT_EQ(back->frame_numbers, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(back->camera_rate, 120.0);
  EXPECT_EQ(back->orig_num_frames, 3);
  EXPECT_EQ(back->trajectories.frame_rate, 120.0);
  EXPECT_EQ(back->trajectories.markers, t.markers);
  EXPECT_EQ(back->trajectories.at(0, 0), t.at(0, 0));
  EXPECT_EQ(back->trajectories.at(2, 1), t.at(2, 1));
  EXPECT_FALSE(back->trajectories.at(1, 0).allFinite());
  // Trajectories that do not validate are refused, and no file appears.
  std::filesystem::remove(file);
  t.markers[1] = "U1";
  const auto twice = write_trc(file, t);
  ASSERT_FALSE(twice);
  EXPECT_NE(twice.error().message.find("listed twice"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(file));
}

TEST(Trc, MalformedInputFailsAtTheRightPlace) {
  struct Case {
    std::string text;
    std::int64_t line, column;
    const char* words;
  };
  const std::string header =
      "PathFileType\t4\t(X/Y/Z)\tx\n"
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNu"
      "mFrames\n";
  const std::string values = "100\t100\t1\t1\tmm\t100\t1\t1\n";
  const std::string names = "Frame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n";
  const Case cases[] = {
      {"", 1, 1, "empty"},
      {"Hello\n", 1, 1, "PathFileType"},
      {"PathFileType\t4\n", 2, 1, "ends early"},
      {header + "abc\t100\t1\t1\tmm\t100\t1\t1\n" + names, 3, 1, "DataRate"},
      {header + "100\t100\t1\t1\tfurlong\t100\t1\t1\n" + names, 3, 13, "unit"},
      {header + "100\t100\t1\t2\tmm\t100\t1\t1\n" + names, 4, 1, "NumMarkers"},
      {header + "-5\t100\t1\t1\tmm\t100\t1\t1\n" + names, 3, 1, "impossible"},
      {header + values + "Frame#\tTime\tA\t\t\n", 5, 1, "ends early"},
      {header + values + "Frame#\tTime\tA\t\t\nnot the axes\n", 5, 1, "coordinate row"},
      {header + values + names + "1\t0.0\t1\t2\tx3\n", 6, 11, "not a number"},
      {header + values + names + "1\t0.0\t1\t2\t3\t4\n", 6, 13, "more than"},
      {header + values + names + "1.5\t0.0\t1\t2\t3\n", 6, 1, "integer"},
      {header + values + names + "1\n", 6, 2, "time"},
  };
  for (const Case& c : cases) {
    const auto r = parse_trc(c.text, "bad.trc");
    ASSERT_FALSE(r) << c.words;
    EXPECT_EQ(r.error().location.line, c.line) << c.words << ": " << r.error().to_string();
    EXPECT_EQ(r.error().location.column, c.column) << c.words << ": " << r.error().to_string();
    EXPECT_NE(r.error().message.find(c.words), std::string::npos) << r.error().to_string();
    EXPECT_EQ(r.error().location.file, "bad.trc");
  }
  // Every truncation of a valid file either parses or fails with a location — never crashes.
  const std::string good = kSmall;
  for (std::size_t n = 0; n < good.size(); ++n) {
    const auto r = parse_trc(std::string_view(good).substr(0, n));
    if (!r) {
      EXPECT_GE(r.error().location.line, 1);
    }
  }
}

TEST(TrcOracle, BtksExpectationsOnItsSampleFiles) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "trc" / "btk_trc_samples";
  // BTK TRCFileReaderTest MOTEK_T.
  const auto t = read_trc(dir / "MOTEK" / "T.trc");
  ASSERT_TRUE(t) << t.error().to_string();
  EXPECT_EQ(t->first_frame(), 1);
  EXPECT_EQ(t->trajectories.frame_rate, 30.0);
  EXPECT_EQ(t->trajectories.markers.size(), 41U);
  EXPECT_EQ(t->trajectories.frame_count(), 89U);
  EXPECT_EQ(t->units, "mm");
  EXPECT_NEAR(t->trajectories.at(3, 1).x(), -171.03949e-3, 1e-9);
  EXPECT_EQ(t->trajectories.markers[1], "LBHD");
  // KneeWithOcclusion.
  const auto knee = read_trc(dir / "Knee.trc");
  ASSERT_TRUE(knee) << knee.error().to_string();
  EXPECT_EQ(knee->first_frame(), 1);
  EXPECT_EQ(knee->trajectories.frame_rate, 200.0);
  EXPECT_EQ(knee->trajectories.markers.size(), 71U);
  EXPECT_EQ(knee->trajectories.frame_count(), 200U);
  EXPECT_NEAR(knee->trajectories.at(83, 1).x(), 301.65476e-3, 1e-9);
  EXPECT_FALSE(knee->trajectories.at(82, 70).allFinite());  // BTK: residual −1 (occluded)
  // TruncatedFile: BTK only requires no exception; here a located error.
  const auto truncated = read_trc(dir / "Truncated.trc");
  ASSERT_FALSE(truncated);
  EXPECT_GE(truncated.error().location.line, 2);
  const auto empty = read_trc(dir / "Empty.trc");
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().location.line, 1);
  // Gait.trc is inconsistent (not in BTK's tests): its header says 66 markers, its name row
  // names 33 and its data rows carry up to 105 markers' columns. Refused, at the name row.
  const auto gait = read_trc(dir / "Gait.trc");
  ASSERT_FALSE(gait);
  EXPECT_EQ(gait.error().location.line, 4);
  EXPECT_NE(gait.error().message.find("NumMarkers says 66 but the name row has 33"),
            std::string::npos);
}

TEST(TrcOracle, RealFilesRoundTripAtTheirPrecision) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "trc" / "btk_trc_samples";
  for (const char* file : {"Knee.trc", "MOTEK/T.trc"}) {
    const auto original = read_trc(dir / file).value();
    const auto back = parse_trc(format_trc(original).value()).value();
    ASSERT_EQ(back.trajectories.positions.size(), original.trajectories.positions.size()) << file;
    EXPECT_EQ(back.trajectories.markers, original.trajectories.markers);
    EXPECT_EQ(back.frame_numbers, original.frame_numbers);
    std::size_t finite = 0;
    for (std::size_t i = 0; i < original.trajectories.positions.size(); ++i) {
      ASSERT_EQ(back.trajectories.positions[i].allFinite(),
                original.trajectories.positions[i].allFinite())
          << file << " " << i;
      if (!original.trajectories.positions[i].allFinite()) continue;
      ++finite;
      // Five decimals of millimetres, as the files are written.
      EXPECT_LT((back.trajectories.positions[i] - original.trajectories.positions[i])
                    .cwiseAbs()
                    .maxCoeff(),
                0.5e-8 + 1e-15)
          << file;
    }
    EXPECT_GT(finite, 0U) << file;
  }
}

}  // namespace
}  // namespace kinema::io
