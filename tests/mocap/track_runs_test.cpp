#include <gtest/gtest.h>

#include <limits>

#include "kinema/mocap/track/label_template.hpp"
#include "kinema/mocap/track/runs.hpp"

namespace kinema::mocap {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One marker over 10 frames, seen at the frames marked 1 in `pattern`.
MarkerTrajectories one_marker(const char* pattern) {
  const std::string_view p(pattern);
  MarkerTrajectories t = make_trajectories({"A"}, p.size(), 100.0);
  for (std::size_t f = 0; f < p.size(); ++f)
    if (p[f] == '1') t.at(f, 0) = math::Vec3(static_cast<double>(f), 0.0, 1.0);
  return t;
}

TEST(Runs, RunsAndGapsPartitionTheTake) {
  const MarkerTrajectories t = one_marker("0011101100");
  EXPECT_EQ(valid_runs(t, 0), (std::vector<FrameRange>{{2, 5}, {6, 8}}));
  const std::vector<Gap> gaps = gaps_of(t, 0);
  ASSERT_EQ(gaps.size(), 3U);
  EXPECT_EQ(gaps[0], (Gap{{0, 2}, true, false}));
  EXPECT_EQ(gaps[1], (Gap{{5, 6}, false, false}));
  EXPECT_TRUE(gaps[1].interior());
  EXPECT_EQ(gaps[2], (Gap{{8, 10}, false, true}));
  EXPECT_EQ(valid_sample_count(t, 0), 5U);
}

TEST(Runs, NeverSeenAndAlwaysSeen) {
  const MarkerTrajectories never = one_marker("0000");
  EXPECT_TRUE(valid_runs(never, 0).empty());
  EXPECT_EQ(gaps_of(never, 0), (std::vector<Gap>{{{0, 4}, true, true}}));
  const MarkerTrajectories always = one_marker("1111");
  EXPECT_EQ(valid_runs(always, 0), (std::vector<FrameRange>{{0, 4}}));
  EXPECT_TRUE(gaps_of(always, 0).empty());
}

TEST(Runs, OneNonFiniteCoordinateIsAGap) {
  MarkerTrajectories t = one_marker("111");
  t.at(1, 0).y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(valid_runs(t, 0), (std::vector<FrameRange>{{0, 1}, {2, 3}}));
  EXPECT_FALSE(is_valid_sample(math::Vec3(0.0, kNaN, 0.0)));
}

TEST(LabelTemplate, FirstCompleteFrameByDefault) {
  MarkerTrajectories t = make_trajectories({"A", "B", "C"}, 4, 50.0);
  for (std::size_t f = 1; f < 4; ++f)
    for (std::size_t m = 0; m < 3; ++m)
      t.at(f, m) = math::Vec3(static_cast<double>(m), static_cast<double>(f), 0.0);
  t.at(1, 2) = math::Vec3::Constant(kNaN);
  EXPECT_EQ(first_complete_frame(t), 2U);
  const auto tmpl = template_from_frame(t);
  ASSERT_TRUE(tmpl) << tmpl.error().message;
  EXPECT_EQ(tmpl->labels, t.markers);
  EXPECT_EQ(tmpl->positions[1], math::Vec3(1.0, 2.0, 0.0));
  // An explicit frame with a missing marker keeps the name, and three seen markers are needed.
  const auto at1 = template_from_frame(t, 1);
  EXPECT_FALSE(at1);
  EXPECT_NE(at1.error().message.find("at least 3"), std::string::npos) << at1.error().message;
  EXPECT_NE(template_from_frame(t, 9).error().message.find("out of range"), std::string::npos);
}

TEST(LabelTemplate, NoCompleteFrameNamesTheBestOne) {
  MarkerTrajectories t = make_trajectories({"A", "B", "C", "D"}, 3, 50.0);
  for (std::size_t m = 0; m < 3; ++m) t.at(1, m) = math::Vec3(static_cast<double>(m), 0.0, 0.0);
  t.at(0, 3) = math::Vec3::Zero();
  const auto tmpl = template_from_frame(t);
  ASSERT_FALSE(tmpl);
  EXPECT_EQ(tmpl.error().message,
            "no frame holds all 4 template markers; frame 1 holds the most (3): pass it as the "
            "template frame");
  EXPECT_TRUE(template_from_frame(t, 1));
}

TEST(LabelTemplate, ValidateNamesTheProblem) {
  LabelTemplate bad{{"A", "A", "B"}, {math::Vec3::Zero(), math::Vec3::Ones(), math::Vec3::Ones()}};
  EXPECT_EQ(bad.validate().error().message, "the template lists 'A' twice");
  bad.labels = {"A", "B"};
  EXPECT_EQ(bad.validate().error().message, "the template has 2 labels but 3 positions");
}

}  // namespace
}  // namespace kinema::mocap
