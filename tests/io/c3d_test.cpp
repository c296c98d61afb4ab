// C3D reading against two peer readers on real files of ../shared/data/c3d: ezc3d 1.5.9's
// summary of every file it reads (header, parameters, valid-sample counts and sums, first
// values), BTK's asserted values (residuals, events, files ezc3d rejects), and the six sample01
// variants (Intel, DEC, MIPS × integer, float), which must read identically.
#include "kinema/io/c3d.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "c3d_test_files.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/trc.hpp"

namespace {

using kinema::io::C3dFile;
using kinema::io::C3dProcessor;
using kinema::io::C3dStorage;
using nlohmann::json;

std::vector<json> ezc3d_summary(const std::filesystem::path& data) {
  std::ifstream in(data / "c3d/reference/ezc3d-1.5.9_summary.dev.jsonl");
  std::vector<json> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    json j = json::parse(line);
    if (j.contains("file")) rows.push_back(std::move(j));
  }
  return rows;
}

C3dFile read_or_fail(const std::filesystem::path& path) {
  auto f = kinema::io::read_c3d(path);
  EXPECT_TRUE(f.has_value()) << path << ": " << (f ? "" : f.error().to_string());
  return f ? std::move(*f) : C3dFile{};
}

void expect_near_relative(double actual, double expected, double tolerance, const char* what,
                          const std::string& file) {
  EXPECT_NEAR(actual, expected, tolerance * std::max(1.0, std::abs(expected)))
      << what << " of " << file;
}

// ezc3d's strings are the parameter's strings with trailing blanks removed.
void expect_parameter(const C3dFile& f, const std::string& key, const json& expected,
                      const std::string& file) {
  const auto colon = key.find(':');
  const auto* p = f.find(key.substr(0, colon), key.substr(colon + 1));
  if (expected.is_null()) {  // ezc3d's names are case-sensitive (kinema's find is not)
    EXPECT_TRUE(p == nullptr || p->group + ":" + p->name != key) << key << " in " << file;
    return;
  }
  // ezc3d adds the mandatory parameters a file lacks, with empty or default values.
  if (p == nullptr &&
      (expected.empty() || expected == json::array({0}) || expected == json::array({-1}) ||
       expected == json::array({1}) || key == "POINT:FRAMES" ||
       (key == "POINT:RATE" && expected[0] == f.point_rate_hz)))
    return;
  ASSERT_NE(p, nullptr) << key << " in " << file;
  if (p->type == kinema::io::C3dType::kChar) {
    std::vector<std::string> want;
    for (const auto& s : expected) {
      std::string v = s.get<std::string>();
      while (!v.empty() && v.back() == ' ') v.pop_back();
      want.push_back(v);
    }
    // ezc3d's summary lists 64 of Qualisys.c3d's 69 analog labels: compare what it lists.
    auto got = p->strings();
    if (got.size() > want.size() && want.size() == 64) got.resize(64);
    EXPECT_EQ(got, want) << key << " in " << file;
  } else {
    ASSERT_EQ(p->numbers.size(), expected.size()) << key << " in " << file;
    for (std::size_t i = 0; i < p->numbers.size(); ++i)
      expect_near_relative(p->numbers[i], expected[i].get<double>(), 1e-9, key.c_str(), file);
  }
}

TEST(C3d, ReadsEveryFileEzc3dReadsWithTheSameHeaderParametersAndSums) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  int files = 0;
  for (const json& row : ezc3d_summary(data)) {
    const std::string name = row["file"].get<std::string>();
    if (!row["error"].is_null()) continue;
    // ezc3d reads no points from a file without parameters; BTK's values are checked below.
    if (name == "c3d_org_samples/sample20/phasespace_sample.c3d") continue;
    SCOPED_TRACE(name);
    if (!std::filesystem::exists(data / "c3d" / name)) {
      // The summary names one file that the data folder does not hold (a non-ASCII name).
      std::cout << "[ NOTE     ] not in ../shared/data: " << name << '\n';
      continue;
    }
    const C3dFile f = read_or_fail(data / "c3d" / name);
    ++files;
    const json& h = row["header"];
    EXPECT_EQ(std::string(to_string(f.processor)),
              row["processor"].get<std::string>() == "INTEL" ? "intel" : "dec");
    EXPECT_EQ(f.point_count(), h["nb3dPoints"].get<std::size_t>());
    EXPECT_EQ(f.first_frame, h["firstFrame"].get<int>() + 1);
    EXPECT_EQ(f.frame_count, h["nbFrames"].get<std::size_t>());
    expect_near_relative(f.point_rate_hz, h["frameRate"].get<double>(), 1e-7, "rate", name);
    expect_near_relative(f.point_scale, h["scaleFactor"].get<double>(), 1e-7, "scale", name);
    EXPECT_EQ(f.storage == C3dStorage::kFloat ? "float" : "int", h["storage"].get<std::string>());
    EXPECT_EQ(f.analog_count(), h["nbAnalogs"].get<std::size_t>());
    EXPECT_EQ(f.analog_samples_per_frame, h["nbAnalogByFrame"].get<int>());
    EXPECT_EQ(f.max_interpolation_gap, h["nbMaxInterpGap"].get<int>());
    for (const auto& [key, value] : row["params"].items()) expect_parameter(f, key, value, name);

    std::vector<std::string> groups;
    for (const auto& g : f.groups) groups.push_back(g.name);
    std::size_t named = 0;
    for (const auto& g : row["groups"]) {
      const auto n = g.get<std::string>();
      const bool found = std::find(groups.begin(), groups.end(), n) != groups.end();
      // ezc3d adds the mandatory groups (POINT, ANALOG, FORCE_PLATFORM) a file lacks.
      if (n.empty() || (!found && (n == "POINT" || n == "ANALOG" || n == "FORCE_PLATFORM")))
        continue;
      ++named;
      EXPECT_TRUE(found) << n;
    }
    // ezc3d names an undeclared group ""; kinema keeps it as GROUP<id>, with a warning.
    const auto undeclared = std::count_if(
        groups.begin(), groups.end(), [](const std::string& g) { return g.starts_with("GROUP"); });
    EXPECT_EQ(groups.size() - static_cast<std::size_t>(undeclared), named);

    const json& d = row["data"];
    std::size_t valid = 0;
    double sum = 0.0;
    for (const auto& p : f.points)
      if (!std::isnan(p.x())) {
        ++valid;
        sum += p.x() + p.y() + p.z();
      }
    EXPECT_EQ(f.points.size(), d["pointSamples"].get<std::size_t>());
    EXPECT_EQ(valid, d["validPointSamples"].get<std::size_t>());
    expect_near_relative(sum, d["sumValidXYZ"].get<double>(), 1e-6, "sum of x+y+z", name);
    double analog = 0.0;
    for (double a : f.analog) analog += a;
    expect_near_relative(analog, d["sumAnalog"].get<double>(), 1e-6, "sum of analog", name);
    const json& first = d["firstPoints"];
    for (std::size_t i = 0; i < first.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        if (first[i][k].is_null()) {
          EXPECT_TRUE(std::isnan(f.point(0, i)[k]));
        } else {
          expect_near_relative(f.point(0, i)[k], first[i][k].get<double>(), 1e-7, "first point",
                               name);
        }
      }
    const json& first_analog = d["firstAnalog"];
    for (std::size_t i = 0; i < first_analog.size() && i < f.analog.size(); ++i)
      expect_near_relative(f.analog[i], first_analog[i].get<double>(), 1e-6, "first analog", name);
    // ezc3d reports the header's events; kinema's come from the EVENT group where it has them.
    if (row["params"]["EVENT:USED"].is_null()) {
      ASSERT_EQ(f.events.size(), h["nbEvents"].get<std::size_t>());
    } else {
      EXPECT_EQ(f.events.size(), row["params"]["EVENT:USED"][0].get<std::size_t>());
      continue;
    }
    for (std::size_t i = 0; i < f.events.size(); ++i) {
      std::string label = h["events"][i]["label"].get<std::string>();
      while (!label.empty() && label.back() == ' ') label.pop_back();
      EXPECT_EQ(f.events[i].label, label);
      EXPECT_NEAR(f.events[i].time_s, h["events"][i]["time"].get<double>(), 1e-6);
    }
  }
  EXPECT_GE(files, 24);
}

// BTK's assertions on sample01 hold for all six variants, MIPS included (which ezc3d refuses);
// the six read identically (the floats to float precision).
TEST(C3d, TheSixSample01VariantsReadIdenticallyWithBtksValues) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "c3d/c3d_org_samples/sample01";
  const C3dFile reference = read_or_fail(dir / "Eb015pi.c3d");
  const std::map<std::string, std::pair<C3dProcessor, C3dStorage>> variants{
      {"Eb015pi.c3d", {C3dProcessor::kIntel, C3dStorage::kInteger}},
      {"Eb015pr.c3d", {C3dProcessor::kIntel, C3dStorage::kFloat}},
      {"Eb015vi.c3d", {C3dProcessor::kDec, C3dStorage::kInteger}},
      {"Eb015vr.c3d", {C3dProcessor::kDec, C3dStorage::kFloat}},
      {"Eb015si.c3d", {C3dProcessor::kMips, C3dStorage::kInteger}},
      {"Eb015sr.c3d", {C3dProcessor::kMips, C3dStorage::kFloat}}};
  for (const auto& [file, kind] : variants) {
    SCOPED_TRACE(file);
    const C3dFile f = read_or_fail(dir / file);
    EXPECT_EQ(f.processor, kind.first);
    EXPECT_EQ(f.storage, kind.second);
    EXPECT_EQ(f.point_count(), 26u);
    EXPECT_EQ(f.analog_count(), 16u);
    EXPECT_EQ(f.frame_count, 450u);
    EXPECT_EQ(f.max_interpolation_gap, 10);
    EXPECT_DOUBLE_EQ(f.point_rate_hz, 50.0);
    EXPECT_DOUBLE_EQ(f.analog_rate_hz, 200.0);
    EXPECT_EQ(f.point_labels[0], "RFT1");
    EXPECT_EQ(f.point_descriptions[9], "DISTAL FOOT");
    EXPECT_EQ(f.analog_labels[15], "CH16");
    EXPECT_EQ(f.analog_descriptions[2], "FORCE Z-COMP 1");
    EXPECT_NEAR(f.point(8, 0).x(), 250.4166, 1e-4);
    EXPECT_NEAR(f.point(16, 17).x(), 285.0, 1e-4);
    EXPECT_NEAR(f.point(16, 17).y(), 222.4166, 1e-4);
    EXPECT_NEAR(f.point(16, 17).z(), 564.4166, 1e-4);
    EXPECT_NEAR(f.residuals[0 * 26 + 0], 1.3333, 1e-4);
    EXPECT_NEAR(f.residuals[20 * 26 + 14], 1.91667, 1e-4);
    EXPECT_NEAR(f.analog[0 * 16 + 0], -26.6599, 1e-3);
    EXPECT_NEAR(f.analog[1 * 16 + 0], -25.8, 1e-4);
    EXPECT_NEAR(std::abs(f.point_scale), 0.08333, 1e-4);
    ASSERT_EQ(f.events.size(), 3u);
    EXPECT_EQ(f.events[0].label, "RIC");
    EXPECT_NEAR(f.events[0].time_s, 2.72, 1e-4);
    EXPECT_EQ(f.events[1].label, "RHS");
    EXPECT_NEAR(f.events[1].time_s, 5.40, 1e-4);
    EXPECT_EQ(f.events[2].label, "RTO");
    EXPECT_NEAR(f.events[2].time_s, 7.32, 1e-4);
    ASSERT_EQ(f.points.size(), reference.points.size());
    for (std::size_t i = 0; i < f.points.size(); ++i) {
      ASSERT_EQ(std::isnan(f.points[i].x()), std::isnan(reference.points[i].x())) << i;
      if (!std::isnan(f.points[i].x())) {
        ASSERT_LT((f.points[i] - reference.points[i]).norm(), 1e-3) << i;
      }
      ASSERT_NEAR(f.residuals[i], reference.residuals[i], 1e-5) << i;
      ASSERT_EQ(f.camera_masks[i], reference.camera_masks[i]) << i;
    }
    ASSERT_EQ(f.analog.size(), reference.analog.size());
    for (std::size_t i = 0; i < f.analog.size(); ++i)
      ASSERT_NEAR(f.analog[i], reference.analog[i], 1e-3 * std::max(1.0, std::abs(f.analog[i])))
          << i;
  }
}

// Files ezc3d refuses, read as BTK reads them.
TEST(C3d, ReadsWhatEzc3dRefusesAsBtkDoes) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto c3d = data / "c3d";
  {
    // ANALOG:OFFSET stored as floats, odd rates.
    const C3dFile f = read_or_fail(c3d / "c3d_org_samples/sample13/Dance.c3d");
    EXPECT_NEAR(f.point_rate_hz, 65.05, 0.01);
    EXPECT_EQ(f.point_count(), 40u);
    EXPECT_EQ(f.frame_count, 499u);
    EXPECT_NEAR(f.analog_rate_hz, 65.05, 0.01);
    EXPECT_EQ(f.analog_count(), 8u);
    EXPECT_EQ(f.find("ANALOG", "OFFSET")->type, kinema::io::C3dType::kFloat);
  }
  {
    // Events in the EVENT group, with descriptions; data not padded to a whole block.
    const C3dFile f = read_or_fail(c3d / "c3d_org_samples/sample22/BKINtechnologies.c3d");
    ASSERT_GE(f.events.size(), 2u);
    EXPECT_EQ(f.events[0].label, "STAY_CENTRE");
    EXPECT_NEAR(f.events[0].time_s, 0.0, 1e-4);
    EXPECT_EQ(f.events[0].description, "subject must wait at centre starting now");
    EXPECT_EQ(f.events[1].label, "TARGET_ON");
    EXPECT_NEAR(f.events[1].time_s, 1.6140, 1e-4);
    EXPECT_EQ(f.events[1].description,
              "Target light ON, start waiting for subject to leave centre target");
  }
  {
    // A parameter entry whose offset leaves out its description's length byte.
    const C3dFile f = read_or_fail(c3d / "btk_others/badParameterOffset.c3d");
    EXPECT_TRUE(f.events.empty());
    EXPECT_EQ(f.point_count(), 41u);
    EXPECT_EQ(f.analog_count(), 0u);
    EXPECT_EQ(f.first_frame, 1);
    EXPECT_EQ(f.first_frame + static_cast<int>(f.frame_count) - 1, 111);
    EXPECT_DOUBLE_EQ(f.point_rate_hz, 250.0);
    // The file holds "Point    1"; the staged BTK expectation has its blanks collapsed.
    EXPECT_EQ(f.point_labels[0], "Point    1");
    EXPECT_EQ(f.point_labels[40], "Point   41");
    EXPECT_NEAR(f.point(0, 0).x(), 168.093002, 1e-5);
    EXPECT_NEAR(f.point(10, 29).y(), 731.903015, 1e-5);
    // BTK reports an invalid sample as 0 (with residual −1); kinema as NaN.
    EXPECT_TRUE(std::isnan(f.point(110, 40).z()));
    EXPECT_EQ(f.residuals[110 * 41 + 40], -1.0f);
    ASSERT_EQ(f.warnings.size(), 1u);
    EXPECT_NE(f.warnings[0].find("UNITS"), std::string::npos) << f.warnings[0];
  }
  {
    // PhaseSpace: no parameters at all.
    const C3dFile f = read_or_fail(c3d / "c3d_org_samples/sample20/phasespace_sample.c3d");
    EXPECT_DOUBLE_EQ(f.point_rate_hz, 30.0);
    EXPECT_EQ(f.point_count(), 40u);
    EXPECT_EQ(f.frame_count, 701u);
    EXPECT_EQ(f.analog_count(), 0u);
  }
}

TEST(C3d, RefusesAnEmptyFileWithOneLine) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  auto f = kinema::io::read_c3d(data / "c3d/btk_others/Empty.c3d");
  ASSERT_FALSE(f.has_value());
  EXPECT_EQ(f.error().code, kinema::core::ErrorCode::kParse);
  EXPECT_NE(f.error().to_string().find("a C3D file starts with a 512-byte header"),
            std::string::npos)
      << f.error().to_string();
}

TEST(C3d, TrajectoriesAreInMetresWithUniqueNames) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const C3dFile f = read_or_fail(data / "c3d/c3d_org_samples/sample01/Eb015pi.c3d");
  auto t = kinema::io::trajectories_of(f);
  ASSERT_TRUE(t.has_value()) << t.error().to_string();
  ASSERT_TRUE(t->validate().has_value());
  EXPECT_EQ(t->markers.size(), 26u);
  EXPECT_EQ(t->frame_count(), 450u);
  EXPECT_DOUBLE_EQ(t->frame_rate, 50.0);
  EXPECT_NEAR(t->at(8, 0).x(), 0.2504166, 1e-7);
  EXPECT_NEAR(t->times[10], 0.2, 1e-12);
}

// BTK's FunctionalStatic.c3d (Vicon) writes the upper-body markers it never saw as (0, 0, 0)
// with a valid residual: C3dFile keeps them as stored (ezc3d counts them valid), the
// trajectories read them as gaps unless asked not to.
TEST(C3d, PointsAtTheOriginAreGapsInTrajectories) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const C3dFile f = read_or_fail(data / "c3d/btk_others/FunctionalStatic.c3d");
  std::size_t zeros = 0;
  std::size_t valid = 0;
  for (const auto& p : f.points) {
    if (!p.allFinite()) continue;
    ++valid;
    if (p == kinema::math::Vec3::Zero()) ++zeros;
  }
  ASSERT_GT(zeros, f.frame_count);  // whole markers lost, not one sample
  auto gaps = kinema::io::trajectories_of(f);
  auto kept = kinema::io::trajectories_of(f, {.origin_is_gap = false});
  ASSERT_TRUE(gaps.has_value() && kept.has_value());
  const auto count_valid = [](const kinema::mocap::MarkerTrajectories& t) {
    std::size_t n = 0;
    for (const auto& p : t.positions) n += p.allFinite() ? 1U : 0U;
    return n;
  };
  EXPECT_EQ(count_valid(*kept), valid);
  EXPECT_EQ(count_valid(*gaps), valid - zeros);
}

}  // namespace

namespace {

using kinema::test::every_c3d;

C3dFile reread(const C3dFile& f, C3dStorage storage) {
  auto bytes = kinema::io::format_c3d(f, {.storage = storage});
  EXPECT_TRUE(bytes.has_value()) << (bytes ? "" : bytes.error().to_string());
  if (!bytes) return {};
  auto back = kinema::io::parse_c3d(
      std::span(reinterpret_cast<const std::uint8_t*>(bytes->data()), bytes->size()), "<written>");
  EXPECT_TRUE(back.has_value()) << (back ? "" : back.error().to_string());
  return back ? std::move(*back) : C3dFile{};
}

// Every parameter of `a` is in `b` with the same type, dimensions, values and flags (but
// POINT:DATA_START and ROTATION:DATA_START, which say where the data now start); what `b` adds
// is a mandatory
// parameter that `a` lacked.
void expect_same_parameters(const C3dFile& a, const C3dFile& b) {
  for (const auto& p : a.parameters) {
    SCOPED_TRACE(p.group + ":" + p.name);
    const auto* q = b.find(p.group, p.name);
    ASSERT_NE(q, nullptr);
    EXPECT_EQ(p.group, q->group);
    EXPECT_EQ(p.name, q->name);
    EXPECT_EQ(p.type, q->type);
    EXPECT_EQ(p.dimensions, q->dimensions);
    EXPECT_EQ(p.locked, q->locked);
    EXPECT_EQ(p.description, q->description);
    EXPECT_EQ(p.chars, q->chars);
    if (p.name == "DATA_START" && (p.group == "POINT" || p.group == "ROTATION")) continue;
    // POINT:FRAMES says the frame count (Dance.c3d announces 500 frames and holds 499).
    if (p.group == "POINT" && p.name == "FRAMES") {
      EXPECT_EQ(q->count_value(), static_cast<std::int64_t>(b.frame_count));
      continue;
    }
    EXPECT_EQ(p.numbers, q->numbers);
  }
  static const std::set<std::string> mandatory{
      "POINT:USED",         "POINT:SCALE",   "POINT:RATE",          "POINT:DATA_START",
      "POINT:FRAMES",       "POINT:LABELS",  "POINT:DESCRIPTIONS",  "POINT:UNITS",
      "ANALOG:USED",        "ANALOG:RATE",   "ANALOG:GEN_SCALE",    "ANALOG:SCALE",
      "ANALOG:OFFSET",      "ANALOG:LABELS", "ANALOG:DESCRIPTIONS", "ANALOG:UNITS",
      "FORCE_PLATFORM:USED"};
  for (const auto& q : b.parameters) {
    if (a.find(q.group, q.name) == nullptr) {
      EXPECT_TRUE(mandatory.contains(q.group + ":" + q.name)) << q.group << ":" << q.name;
    }
  }
  for (const auto& g : a.groups) {
    const auto h = std::find_if(b.groups.begin(), b.groups.end(),
                                [&](const kinema::io::C3dGroup& x) { return x.name == g.name; });
    ASSERT_NE(h, b.groups.end()) << g.name;
    EXPECT_EQ(g.id, h->id);
    EXPECT_EQ(g.description, h->description);
  }
}

void expect_same_data(const C3dFile& a, const C3dFile& b, double relative) {
  EXPECT_EQ(a.frame_count, b.frame_count);
  EXPECT_EQ(a.first_frame, b.first_frame);
  EXPECT_EQ(a.point_labels, b.point_labels);
  EXPECT_EQ(a.analog_labels, b.analog_labels);
  EXPECT_EQ(a.point_units, b.point_units);
  EXPECT_DOUBLE_EQ(a.point_rate_hz, b.point_rate_hz);
  EXPECT_DOUBLE_EQ(a.analog_rate_hz, b.analog_rate_hz);
  EXPECT_EQ(a.events.size(), b.events.size());
  EXPECT_EQ(a.rotations.labels, b.rotations.labels);
  EXPECT_EQ(a.rotations.reliabilities, b.rotations.reliabilities);
  ASSERT_EQ(a.rotations.transforms.size(), b.rotations.transforms.size());
  for (std::size_t i = 0; i < a.rotations.transforms.size(); ++i) {
    ASSERT_TRUE(a.rotations.transforms[i].cwiseEqual(b.rotations.transforms[i]).all() ||
                a.rotations.transforms[i].hasNaN())
        << i;
  }
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    ASSERT_EQ(a.points[i].hasNaN(), b.points[i].hasNaN()) << i;
    if (a.points[i].hasNaN()) continue;
    ASSERT_LE((a.points[i] - b.points[i]).cwiseAbs().maxCoeff(),
              relative * std::max(1.0, a.points[i].cwiseAbs().maxCoeff()))
        << i;
    ASSERT_EQ(a.camera_masks[i], b.camera_masks[i]) << i;
    ASSERT_NEAR(a.residuals[i], b.residuals[i], 1e-5 + relative * a.residuals[i]) << i;
  }
  ASSERT_EQ(a.analog.size(), b.analog.size());
  for (std::size_t i = 0; i < a.analog.size(); ++i)
    ASSERT_NEAR(a.analog[i], b.analog[i], relative * std::max(1.0, std::abs(a.analog[i]))) << i;
}

// Every readable file of ../shared/data/c3d written in its own storage reads back with the same
// parameters and data; written as float, integer files keep their data to float precision.
TEST(C3d, EveryReadableFileRoundTripsThroughTheWriter) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  int round_trips = 0;
  for (const auto& path : every_c3d(data)) {
    auto f = kinema::io::read_c3d(path);
    if (!f) continue;
    SCOPED_TRACE(path.string());
    const C3dFile same = reread(*f, f->storage);
    expect_same_parameters(*f, same);
    expect_same_data(*f, same, f->storage == C3dStorage::kFloat ? 0.0 : 1e-12);
    if (f->storage == C3dStorage::kInteger) {
      const C3dFile as_float = reread(*f, C3dStorage::kFloat);
      expect_same_data(*f, as_float, 1e-6);
    }
    ++round_trips;
  }
  EXPECT_GE(round_trips, 32);
}

}  // namespace

namespace {

kinema::mocap::MarkerTrajectories synthetic_markers(std::size_t markers, std::size_t frames) {
  std::vector<std::string> names;
  for (std::size_t m = 0; m < markers; ++m) names.push_back(fmt::format("M{}", m));
  auto t = kinema::mocap::make_trajectories(names, frames, 100.0);
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t m = 0; m < markers; ++m)
      if ((f + m) % 17 != 0)
        t.at(f, m) = kinema::math::Vec3(0.001 * static_cast<double>(m),
                                        std::sin(0.01 * static_cast<double>(f)),
                                        1.0 + 0.0001 * static_cast<double>(f % 1000));
  return t;
}

std::span<const std::uint8_t> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(C3d, MoreThan255PointsAnd65535FramesRoundTrip) {
  for (const auto& [markers, frames] : {std::pair<std::size_t, std::size_t>{300, 3},
                                        std::pair<std::size_t, std::size_t>{2, 70000}}) {
    const auto t = synthetic_markers(markers, frames);
    C3dFile f = kinema::io::c3d_of(t);
    f.first_frame = 7;
    const auto bytes = kinema::io::format_c3d(f);
    ASSERT_TRUE(bytes.has_value()) << bytes.error().to_string();
    auto back = kinema::io::parse_c3d(as_bytes(*bytes));
    ASSERT_TRUE(back.has_value()) << back.error().to_string();
    EXPECT_EQ(back->point_count(), markers);
    EXPECT_EQ(back->frame_count, frames);
    EXPECT_EQ(back->first_frame, 7);
    EXPECT_EQ(back->point_labels.back(), fmt::format("M{}", markers - 1));
    EXPECT_EQ(back->find("POINT", "LABELS2") != nullptr, markers > 255);
    EXPECT_EQ(back->find("TRIAL", "ACTUAL_END_FIELD") != nullptr, frames > 65535);
    auto again = kinema::io::trajectories_of(*back);
    ASSERT_TRUE(again.has_value());
    for (std::size_t i = 0; i < t.positions.size(); ++i) {
      ASSERT_EQ(t.positions[i].hasNaN(), again->positions[i].hasNaN()) << i;
      if (!t.positions[i].hasNaN()) {
        ASSERT_LT((t.positions[i] - again->positions[i]).norm(), 1e-7) << i;  // float mm
      }
    }
  }
}

TEST(C3d, IntegerStorageRoundTripsWithinHalfAScaleStep) {
  const auto t = synthetic_markers(5, 40);
  C3dFile f = kinema::io::c3d_of(t);
  const auto bytes = kinema::io::format_c3d(f, {.storage = C3dStorage::kInteger});
  ASSERT_TRUE(bytes.has_value()) << bytes.error().to_string();
  auto back = kinema::io::parse_c3d(as_bytes(*bytes));
  ASSERT_TRUE(back.has_value()) << back.error().to_string();
  EXPECT_EQ(back->storage, C3dStorage::kInteger);
  ASSERT_GT(back->point_scale, 0.0);
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    ASSERT_EQ(f.points[i].hasNaN(), back->points[i].hasNaN()) << i;
    if (!f.points[i].hasNaN()) {
      ASSERT_LE((f.points[i] - back->points[i]).cwiseAbs().maxCoeff(),
                0.5 * back->point_scale * (1 + 1e-6));
    }
  }
}

TEST(C3d, EventsTheHeaderCannotHoldGoToAnEventGroup) {
  C3dFile f = kinema::io::c3d_of(synthetic_markers(2, 10));
  f.events = {{.label = "Foot Strike", .context = "Left", .time_s = 61.25},
              {.label = "RHS", .time_s = 0.5}};
  auto back = kinema::io::parse_c3d(as_bytes(*kinema::io::format_c3d(f)));
  ASSERT_TRUE(back.has_value()) << back.error().to_string();
  ASSERT_EQ(back->events.size(), 2u);
  EXPECT_EQ(back->events[0].label, "Foot Strike");
  EXPECT_EQ(back->events[0].context, "Left");
  EXPECT_NEAR(back->events[0].time_s, 61.25, 1e-5);
  EXPECT_NEAR(back->events[1].time_s, 0.5, 1e-6);
}

// A damaged file is refused in one sentence naming the byte where it went wrong.
TEST(C3d, DamagedFilesAreRefusedNamingTheByte) {
  const std::string good = *kinema::io::format_c3d(kinema::io::c3d_of(synthetic_markers(3, 20)));
  ASSERT_TRUE(kinema::io::parse_c3d(as_bytes(good)).has_value());
  const auto message = [](const std::string& bytes) {
    auto r = kinema::io::parse_c3d(as_bytes(bytes), "take.c3d");
    return r ? std::string("read") : r.error().to_string();
  };
  EXPECT_EQ(message(good.substr(0, 100)),
            "take.c3d: byte 0: the file has 100 bytes; a C3D file starts with a 512-byte header");
  std::string key = good;
  key[1] = 0;
  EXPECT_EQ(message(key), "take.c3d: byte 1: not a C3D file: its second byte is 0, not 80");
  std::string processor = good;
  processor[512 + 3] = 99;
  EXPECT_EQ(message(processor),
            "take.c3d: byte 515: unknown processor type 99 (84 is Intel, 85 DEC, 86 MIPS)");
  std::string block = good;
  block[0] = 100;
  EXPECT_EQ(message(block),
            fmt::format("take.c3d: byte 0: the parameter section starts at block 100 (byte "
                        "50688), past the end of the file ({} bytes)",
                        good.size()));
  // The first group entry's offset to the next one, pointed past the end of the file.
  std::string offset = good;
  const std::size_t name_length = static_cast<unsigned char>(good[516]);
  offset[516 + 2 + name_length] = '\xff';
  offset[516 + 3 + name_length] = '\x7f';
  EXPECT_NE(message(offset).find("says its next entry is at byte"), std::string::npos)
      << message(offset);
  const std::string truncated = good.substr(0, good.size() - 512);
  EXPECT_NE(message(truncated).find("complete frames of 48 bytes; the file announces 20"),
            std::string::npos)
      << message(truncated);
  EXPECT_NE(kinema::io::parse_c3d(as_bytes(good), "x", {.max_values = 10})
                .error()
                .to_string()
                .find("exceed the reader's limit of 10 values"),
            std::string::npos);
}

TEST(C3d, TrcAndC3dConvertBothWays) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  auto trc = kinema::io::read_trc(data / "opensim/gait2354_subject01_walk/subject01_walk1.trc");
  if (!trc) GTEST_SKIP() << trc.error().to_string();
  const C3dFile c3d = kinema::io::c3d_of(trc->trajectories, trc->units);
  auto back = kinema::io::parse_c3d(as_bytes(*kinema::io::format_c3d(c3d)));
  ASSERT_TRUE(back.has_value());
  auto t = kinema::io::trajectories_of(*back);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->markers, trc->trajectories.markers);
  ASSERT_EQ(t->positions.size(), trc->trajectories.positions.size());
  for (std::size_t i = 0; i < t->positions.size(); ++i) {
    const auto& a = trc->trajectories.positions[i];
    ASSERT_EQ(a.hasNaN(), t->positions[i].hasNaN());
    if (!a.hasNaN()) {
      ASSERT_LT((a - t->positions[i]).norm(), 1e-6);
    }
  }
}

}  // namespace
