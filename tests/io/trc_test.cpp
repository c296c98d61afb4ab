// TRC: BTK's expectations on its sample files, real files round-tripped, units, occlusions, and
// every malformed input failing at the right line and column.
#include "kinema/io/trc.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"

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
  // names 33 and its data rows carry up to 105 markers' columns. Refused by a strict read, at
  // the name row (GaitReadTolerantNamesTheExtraColumns reads it tolerant).
  const auto gait = read_trc(dir / "Gait.trc");
  ASSERT_FALSE(gait);
  EXPECT_EQ(gait.error().location.line, 4);
  EXPECT_NE(gait.error().message.find("NumMarkers says 66 but the name row has 33"),
            std::string::npos);
}

// A naive reading of a TRC data section, independent of parse_trc: every non-blank line after
// the five header lines split at tabs, field k ≥ 2 giving marker (k − 2) / 3, axis (k − 2) % 3
// in the file's unit; absent or empty fields stay NaN.
struct NaiveRows {
  std::vector<std::vector<double>> values;  // per row, 3 per marker column group
  std::size_t widest = 0;                   // marker column groups of the widest row
};
NaiveRows naive_rows(const std::string& text) {
  NaiveRows out;
  std::vector<std::string> lines;
  std::string line;
  for (const char c : text) {
    if (c == '\n') {
      lines.push_back(line);
      line.clear();
    } else if (c != '\r') {
      line += c;
    }
  }
  if (!line.empty()) lines.push_back(line);
  for (std::size_t i = 5; i < lines.size(); ++i) {
    if (lines[i].find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<std::string> fields(1);
    for (const char c : lines[i]) {
      if (c == '\t') {
        fields.emplace_back();
      } else {
        fields.back() += c;
      }
    }
    while (fields.size() > 2 && fields.back().empty()) fields.pop_back();
    std::vector<double> row;
    for (std::size_t k = 2; k < fields.size(); ++k)
      row.push_back(fields[k].empty() ? std::nan("") : std::stod(fields[k]));
    out.widest = std::max(out.widest, (row.size() + 2) / 3);
    out.values.push_back(std::move(row));
  }
  return out;
}

// Every marker of `data` against the naive reading (metres = file unit · scale): the same value,
// or NaN for the whole marker where any of its fields is empty or absent. Returns the number of
// finite points compared.
std::size_t expect_matches_naive(const TrcData& data, const NaiveRows& naive, double scale) {
  EXPECT_EQ(data.trajectories.frame_count(), naive.values.size());
  if (data.trajectories.frame_count() != naive.values.size()) return 0;
  const std::size_t m = data.trajectories.markers.size();
  std::size_t finite = 0;
  for (std::size_t f = 0; f < naive.values.size(); ++f) {
    for (std::size_t k = 0; k < m; ++k) {
      bool missing = false;
      math::Vec3 expected;
      for (std::size_t c = 0; c < 3; ++c) {
        const std::size_t i = 3 * k + c;
        if (i >= naive.values[f].size() || std::isnan(naive.values[f][i])) {
          missing = true;
        } else {
          expected[static_cast<Eigen::Index>(c)] = naive.values[f][i] * scale;
        }
      }
      const math::Vec3& got = data.trajectories.at(f, k);
      if (missing) {
        EXPECT_FALSE(got.allFinite()) << "frame " << f << " marker " << k;
        continue;
      }
      ++finite;
      EXPECT_EQ(got, expected) << "frame " << f << " marker " << k;
    }
  }
  return finite;
}

TEST(TrcOracle, GaitReadTolerantNamesTheExtraColumns) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto file = data / "trc" / "btk_trc_samples" / "Gait.trc";
  const auto gait = read_trc(file, {.tolerant = true});
  ASSERT_TRUE(gait) << gait.error().to_string();
  // 33 names, rows up to 105 markers' columns (line 127 the first), 66 announced.
  const auto& markers = gait->trajectories.markers;
  ASSERT_EQ(markers.size(), 105U);
  EXPECT_EQ(markers[0], "R.Shoulder");
  EXPECT_EQ(markers[32], "PX");
  EXPECT_EQ(markers[33], "unnamed_34");
  EXPECT_EQ(markers[104], "unnamed_105");
  EXPECT_EQ(gait->trajectories.frame_count(), 487U);
  EXPECT_EQ(gait->trajectories.frame_rate, 100.0);
  EXPECT_EQ(gait->frame_numbers.back(), 487);
  ASSERT_EQ(gait->warnings.size(), 1U);
  const std::string& warning = gait->warnings[0];
  EXPECT_EQ(warning.rfind(file.string() + ":4: ", 0), 0U) << warning;
  for (const char* words :
       {"NumMarkers says 66", "names 33 markers", "line 127", "carry 105 markers' columns",
        "read 105 markers", "72 without a name as unnamed_34 … unnamed_105"}) {
    EXPECT_NE(warning.find(words), std::string::npos) << words << " in: " << warning;
  }
  // Row 1 holds only markers 67 and 68 (beyond even the announced 66): 4012.05127 … mm.
  EXPECT_NEAR(gait->trajectories.at(0, 66).x(), 4.01205127, 1e-15);
  EXPECT_NEAR(gait->trajectories.at(0, 67).z(), 0.75808044, 1e-15);
  EXPECT_FALSE(gait->trajectories.at(0, 0).allFinite());
  // Every value against a naive reading of the same text.
  const auto text = core::read_file(file);
  ASSERT_TRUE(text);
  const NaiveRows naive = naive_rows(*text);
  EXPECT_EQ(naive.widest, 105U);
  EXPECT_EQ(expect_matches_naive(*gait, naive, 1e-3), 12120U);  // finite points
  // Written back, it is a consistent file that a strict read takes, with the same markers.
  const auto back = parse_trc(format_trc(*gait).value(), "gait_fixed.trc");
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(back->trajectories.markers, markers);
  EXPECT_TRUE(back->warnings.empty());
  EXPECT_TRUE(gait->trajectories.validate());
  // The consistent real files read the same either way, without warnings.
  for (const char* name : {"Knee.trc", "MOTEK/T.trc"}) {
    const auto strict = read_trc(data / "trc" / "btk_trc_samples" / name).value();
    const auto tolerant = read_trc(data / "trc" / "btk_trc_samples" / name, {.tolerant = true});
    ASSERT_TRUE(tolerant) << tolerant.error().to_string();
    EXPECT_TRUE(tolerant->warnings.empty()) << name;
    EXPECT_EQ(tolerant->trajectories.markers, strict.trajectories.markers) << name;
    ASSERT_EQ(tolerant->trajectories.positions.size(), strict.trajectories.positions.size());
    for (std::size_t i = 0; i < strict.trajectories.positions.size(); ++i) {
      const auto& a = strict.trajectories.positions[i];
      const auto& b = tolerant->trajectories.positions[i];
      EXPECT_TRUE(a.allFinite() ? a == b : !b.allFinite()) << name << " " << i;
    }
  }
}

// Synthetic files whose three counts (NumMarkers, names, columns of the widest row) disagree in
// every way: strict refuses each disagreement at its line; tolerant reads max(names, columns)
// markers with the values a naive reading gives, warning exactly when the counts disagree.
TEST(Trc, TolerantReadOfRandomCountDisagreements) {
  std::mt19937 rng(18);
  int disagreeing = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int declared = std::uniform_int_distribution<int>(0, 6)(rng);
    const int named = std::uniform_int_distribution<int>(0, 6)(rng);
    const int frames = std::uniform_int_distribution<int>(1, 5)(rng);
    std::string text =
        "PathFileType\t4\t(X/Y/Z)\tsynthetic.trc\n"
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n";
    text += fmt::format("60\t60\t{}\t{}\tcm\nFrame#\tTime", frames, declared);
    // A name row where some markers are named "unnamed_<k>" already, to force the suffix.
    std::vector<std::string> names;
    for (int k = 0; k < named; ++k) {
      names.push_back(trial % 7 == 0 ? fmt::format("unnamed_{}", named + 1 + k)
                                     : fmt::format("M{}", k));
      text += "\t" + names.back() + "\t\t";
    }
    text += "\n\t";
    for (int k = 1; k <= std::max(named, 1); ++k) text += fmt::format("\tX{0}\tY{0}\tZ{0}", k);
    text += "\n\n";
    int widest = 0;
    for (int f = 0; f < frames; ++f) {
      // Fields beyond the names: whole or partial column groups, empty ones, trailing tabs.
      const int fields = std::uniform_int_distribution<int>(0, 3 * 8)(rng);
      text += fmt::format("{}\t{:.3f}", f + 1, f / 60.0);
      int last = 0;
      for (int i = 0; i < fields; ++i) {
        const bool empty = std::uniform_int_distribution<int>(0, 4)(rng) == 0;
        text += empty ? std::string("\t")
                      : fmt::format("\t{}", std::uniform_int_distribution<int>(-999, 999)(rng));
        if (!empty) last = i + 1;
      }
      if (trial % 3 == 0) text += "\t\t";
      widest = std::max(widest, (last + 2) / 3);
      text += "\n";
    }
    const bool agree = declared == named && widest <= named;
    const auto strict = parse_trc(text, "synthetic.trc");
    const auto tolerant = parse_trc(text, "synthetic.trc", {.tolerant = true});
    ASSERT_TRUE(tolerant) << tolerant.error().to_string() << "\n" << text;
    const std::size_t count = static_cast<std::size_t>(std::max(named, widest));
    ASSERT_EQ(tolerant->trajectories.markers.size(), count) << text;
    EXPECT_TRUE(tolerant->trajectories.validate()) << text;  // unique names
    for (int k = 0; k < named; ++k) EXPECT_EQ(tolerant->trajectories.markers[k], names[k]);
    EXPECT_EQ(tolerant->warnings.size(), agree ? 0U : 1U) << text;
    expect_matches_naive(*tolerant, naive_rows(text), 1e-2);
    if (agree) {
      ASSERT_TRUE(strict) << strict.error().to_string();
      EXPECT_EQ(strict->trajectories.markers, tolerant->trajectories.markers);
    } else {
      ++disagreeing;
      ASSERT_FALSE(strict) << text;
      EXPECT_NE(strict.error().message.find("tolerant"), std::string::npos);
      EXPECT_GE(strict.error().location.line, 4);
    }
  }
  EXPECT_GT(disagreeing, 200);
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
