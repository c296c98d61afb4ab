// Writing an OpenSim model into its document: an unchanged model round-trips to the same model
// (the test leg and, with ../shared/data, gait2354), an edited one (masses, inertias, mass
// centres, offset frames — chained ones too —, translation multipliers, markers added, moved and
// removed) reads back as edited, everything else in the document is kept, wrong inputs fail.
#include "kinema/io/osim_write.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "kinema_test/paths.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/osim.hpp"

namespace kinema::io {
namespace {

std::filesystem::path test_model_path() {
  return test::source_dir() / "tests" / "data" / "osim" / "test_leg.osim";
}

std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + 1)) {
    ++n;
  }
  return n;
}

// Every modelled value of a and b agrees (functions compared by value at a few points).
void expect_same(const skeleton::OsimModel& a, const skeleton::OsimModel& b, double tol) {
  EXPECT_EQ(a.name(), b.name());
  ASSERT_EQ(a.bodies().size(), b.bodies().size());
  for (std::size_t i = 0; i < a.bodies().size(); ++i) {
    const auto& x = a.bodies()[i];
    const auto& y = b.bodies()[b.find_body(x.name).index()];
    EXPECT_NEAR(x.mass, y.mass, tol) << x.name;
    EXPECT_LE((x.mass_center - y.mass_center).norm(), tol) << x.name;
    EXPECT_LE((x.inertia - y.inertia).norm(), tol) << x.name;
  }
  ASSERT_EQ(a.frames().size(), b.frames().size());
  for (const auto& f : a.frames()) {
    bool found = false;
    for (const auto& g : b.frames()) {
      if (g.path != f.path) continue;
      found = true;
      EXPECT_EQ(a.bodies()[f.body.index()].name, b.bodies()[g.body.index()].name) << f.path;
      EXPECT_LE((f.body_from_frame.translation - g.body_from_frame.translation).norm(), tol)
          << f.path;
      EXPECT_LE(f.body_from_frame.rotation.angularDistance(g.body_from_frame.rotation), tol)
          << f.path;
    }
    EXPECT_TRUE(found) << f.path;
  }
  ASSERT_EQ(a.joints().size(), b.joints().size());
  for (const auto& j : a.joints()) {
    const auto& k = b.joints()[b.find_joint(j.name)];
    EXPECT_EQ(j.type, k.type) << j.name;
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_LE((j.transform[i].axis - k.transform[i].axis).norm(), tol) << j.name;
      EXPECT_EQ(j.transform[i].function.multiplier, k.transform[i].function.multiplier)
          << j.name << " " << i;
      for (const double q : {-1.1, -0.3, 0.0, 0.4, 1.2}) {
        EXPECT_NEAR(skeleton::value(j.transform[i].function, q),
                    skeleton::value(k.transform[i].function, q), tol)
            << j.name << " " << i;
      }
    }
  }
  ASSERT_EQ(a.coordinates().size(), b.coordinates().size());
  for (std::size_t c = 0; c < a.coordinates().size(); ++c) {
    EXPECT_EQ(a.coordinates()[c].name, b.coordinates()[c].name);
    EXPECT_EQ(a.coordinates()[c].default_value, b.coordinates()[c].default_value);
  }
  EXPECT_EQ(a.couplers().size(), b.couplers().size());
  ASSERT_EQ(a.markers().size(), b.markers().size());
  for (const auto& m : a.markers()) {
    const std::size_t k = b.find_marker(m.name);
    ASSERT_LT(k, b.markers().size()) << m.name;
    const auto& n = b.markers()[k];
    EXPECT_EQ(a.frames()[m.frame.index()].path, b.frames()[n.frame.index()].path) << m.name;
    EXPECT_LE((m.location - n.location).norm(), tol) << m.name;
    EXPECT_EQ(m.fixed, n.fixed) << m.name;
  }
}

TEST(OsimWrite, AnUnchangedModelRoundTripsExactly) {
  const std::string text = *core::read_file(test_model_path());
  const auto model = parse_osim(text);
  ASSERT_TRUE(model) << model.error().to_string();
  const auto out = format_osim(text, *model);
  ASSERT_TRUE(out) << out.error().to_string();
  const auto back = parse_osim(*out);
  ASSERT_TRUE(back) << back.error().to_string();
  expect_same(*model, *back, 0.0);
}

TEST(OsimWrite, AnEditedModelReadsBackAsEdited) {
  const std::string text = *core::read_file(test_model_path());
  const auto model = parse_osim(text);
  ASSERT_TRUE(model);
  skeleton::OsimModelDesc d = model->description();
  d.name = "edited";
  for (auto& b : d.bodies) {
    if (b.mass == 0.0) continue;
    b.mass *= 1.37;
    b.mass_center = b.mass_center * 1.1 + math::Vec3(0.001, -0.002, 0.003);
    b.inertia *= 0.77;
    b.inertia(0, 2) = b.inertia(2, 0) = 1e-4;
  }
  for (auto& f : d.frames) f.body_from_frame.translation *= 1.25;
  for (auto& j : d.joints) {
    if (j.type != skeleton::OsimJointType::kCustom) continue;
    for (std::size_t i = 3; i < 6; ++i) {
      j.transform[i].function.scale *= 1.5;
      j.transform[i].function.multiplier = true;
    }
  }
  d.markers[1].location = math::Vec3(0.5, 0.25, -0.125);
  d.markers[1].fixed = true;
  d.markers[1].frame = d.markers[3].frame;  // moved onto an offset frame
  d.markers.erase(d.markers.begin() + 2);   // SHANK removed
  d.markers.push_back(
      {.name = "NEW", .frame = d.markers[0].frame, .location = math::Vec3(0.1, 0.2, 0.3)});
  const auto edited = skeleton::OsimModel::build(d);
  ASSERT_TRUE(edited) << edited.error().message;
  const auto out = format_osim(text, *edited, "leg.osim");
  ASSERT_TRUE(out) << out.error().to_string();
  const auto back = parse_osim(*out);
  ASSERT_TRUE(back) << back.error().to_string();
  // Frames on other offset frames are written relative to their parents: 1e-15 of round-off.
  expect_same(*edited, *back, 1e-15);
  EXPECT_EQ(count_of(*out, "<MultiplierFunction"), count_of(text, "<MultiplierFunction") + 5);
}

TEST(OsimWrite, WrongInputsFail) {
  const std::string text = *core::read_file(test_model_path());
  const auto model = parse_osim(text);
  ASSERT_TRUE(model);
  // 3.x documents are not written into.
  const std::string v3 =
      *core::read_file(test::source_dir() / "tests" / "data" / "osim" / "test_leg_v3.osim");
  const auto old = format_osim(v3, *model);
  ASSERT_FALSE(old);
  EXPECT_EQ(old.error().code, core::ErrorCode::kUnsupported);
  // A model from another document.
  skeleton::OsimModelDesc d = model->description();
  d.bodies[1].name = "renamed";
  const auto other = skeleton::OsimModel::build(d);
  ASSERT_TRUE(other);
  const auto refused = format_osim(text, *other, "leg.osim");
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, core::ErrorCode::kInvalidArgument);
  EXPECT_NE(refused.error().to_string().find("leg.osim:"), std::string::npos)
      << refused.error().to_string();
  EXPECT_FALSE(format_osim("<OpenSimDocument Version=\"40000\"><Model", *model));
  EXPECT_FALSE(format_osim("<OpenSimDocument Version=\"40000\"/>", *model));
}

TEST(OsimWrite, WritesAtomically) {
  const auto model = read_osim(test_model_path());
  ASSERT_TRUE(model);
  const auto dir = test::binary_dir() / "osim_write_test";
  std::filesystem::create_directories(dir);
  const auto file = dir / "out.osim";
  std::filesystem::remove(file);
  ASSERT_TRUE(write_osim(file, test_model_path(), *model));
  const auto back = read_osim(file);
  ASSERT_TRUE(back) << back.error().to_string();
  expect_same(*model, *back, 0.0);
  const auto missing = dir / "no_such_dir" / "out.osim";
  EXPECT_FALSE(write_osim(missing, test_model_path(), *model));
  EXPECT_FALSE(std::filesystem::exists(missing));
  EXPECT_FALSE(write_osim(file, dir / "absent.osim", *model));
}

// gait2354 (muscles, geometry, wrap objects): the round trip gives the same model and keeps every
// other element.
TEST(OsimWriteSharedData, Gait2354RoundTripsAndKeepsItsMuscles) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto path = data / "opensim" / "gait2354_subject01_walk" / "gait2354_simbody.osim";
  const std::string text = *core::read_file(path);
  const auto model = parse_osim(text);
  ASSERT_TRUE(model) << model.error().to_string();
  const auto out = format_osim(text, *model);
  ASSERT_TRUE(out) << out.error().to_string();
  const auto back = parse_osim(*out);
  ASSERT_TRUE(back) << back.error().to_string();
  expect_same(*model, *back, 0.0);
  for (const char* tag : {"<Thelen2003Muscle ", "<PathPoint ", "<MovingPathPoint ",
                          "<ConditionalPathPoint ", "<WrapCylinder ", "<Mesh ", "<!--"}) {
    EXPECT_EQ(count_of(*out, tag), count_of(text, tag)) << tag;
  }
  EXPECT_GT(count_of(*out, "<Thelen2003Muscle "), 50U);
}

}  // namespace
}  // namespace kinema::io
