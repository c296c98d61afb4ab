#include "kinema/fit/marker_data.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "kinema_test/shared_data.hpp"

#include "kinema/io/osim.hpp"
#include "kinema/io/osim_setup.hpp"
#include "kinema/io/trc.hpp"

namespace kinema::fit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(MatchMarkers, ExactThenPrefixAndCaseWhenUniqueBothWays) {
  const std::vector<std::string> model{"LASI", "RASI", "LKNE", "RKNE", "C7", "T10"};
  // RASI exact; LASI via a subject prefix; LKNE via case; "rkne" twice in the data: ambiguous,
  // left.
  const std::vector<std::string> data{"Bob:LASI", "RASI", "lkne", "rkne", "Bob:RKNE", "STRN"};
  const MarkerCorrespondence c = match_markers(model, data);
  EXPECT_EQ(c.column_of_model, (std::vector<int>{0, 1, 2, -1, -1, -1}));
  EXPECT_EQ(c.model_of_column, (std::vector<int>{0, 1, 2, -1, -1, -1}));
  EXPECT_EQ(c.matched(), 3U);
  EXPECT_EQ(c.model_only, (std::vector<std::string>{"RKNE", "C7", "T10"}));
  EXPECT_EQ(c.data_only, (std::vector<std::string>{"rkne", "Bob:RKNE", "STRN"}));
}

TEST(MatchMarkers, AnExactMatchWinsOverALooseOne) {
  const std::vector<std::string> model{"knee", "KNEE"};
  const std::vector<std::string> data{"KNEE", "S:knee"};
  const MarkerCorrespondence c = match_markers(model, data);
  // "KNEE" is exact for model 1; model 0 then takes "S:knee" loosely (unique once KNEE is taken).
  EXPECT_EQ(c.column_of_model, (std::vector<int>{1, 0}));
}

TEST(MeanMarkers, AveragesTheSeenFramesOfTheRange) {
  mocap::MarkerTrajectories t = mocap::make_trajectories({"A", "B", "C"}, 10, 10.0);
  for (std::size_t f = 0; f < 10; ++f) {
    const double x = static_cast<double>(f);
    t.at(f, 0) = math::Vec3(x, 2.0 * x, -x);
    if (f % 2 == 0) t.at(f, 1) = math::Vec3(1.0, x, 0.0);  // B seen on even frames only
  }
  // Whole take: A's mean is frame 4.5; B's the mean of 0, 2, 4, 6, 8; C never seen.
  const auto all = mean_marker_positions(t);
  ASSERT_TRUE(all) << all.error().message;
  EXPECT_TRUE(all->positions[0].isApprox(math::Vec3(4.5, 9.0, -4.5)));
  EXPECT_TRUE(all->positions[1].isApprox(math::Vec3(1.0, 4.0, 0.0)));
  EXPECT_FALSE(all->positions[2].allFinite());
  EXPECT_EQ(all->samples, (std::vector<std::size_t>{10, 5, 0}));
  // [0.2, 0.5] s holds frames 2..5 inclusive.
  const auto part = mean_marker_positions(t, std::pair{0.2, 0.5});
  ASSERT_TRUE(part) << part.error().message;
  EXPECT_EQ(part->first_frame, 2U);
  EXPECT_EQ(part->end_frame, 6U);
  EXPECT_TRUE(part->positions[0].isApprox(math::Vec3(3.5, 7.0, -3.5)));
  EXPECT_TRUE(part->positions[1].isApprox(math::Vec3(1.0, 3.0, 0.0)));  // frames 2 and 4
}

TEST(MeanMarkers, RefusesBadRangesAndBadTrajectories) {
  mocap::MarkerTrajectories t = mocap::make_trajectories({"A"}, 5, 100.0);
  EXPECT_EQ(mean_marker_positions(t, std::pair{0.5, 0.1}).error().code,
            core::ErrorCode::kInvalidArgument);
  EXPECT_EQ(mean_marker_positions(t, std::pair{kNaN, 0.1}).error().code,
            core::ErrorCode::kInvalidArgument);
  const auto outside = mean_marker_positions(t, std::pair{3.0, 4.0});
  ASSERT_FALSE(outside);
  EXPECT_NE(outside.error().message.find("no frame"), std::string::npos);
  t.markers.push_back("A");  // repeated name, and positions no longer frames × markers
  EXPECT_FALSE(mean_marker_positions(t));
}

// The OpenSim static trial against the Scale setup's marker set: every marker of the set that the
// trial records is matched (their names are equal), nothing else.
TEST(MatchMarkers, OpenSimStaticTrialAgainstTheScaleMarkerSet) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "opensim" / "gait2354_subject01_walk";
  const auto model = io::read_osim(dir / "gait2354_simbody.osim");
  ASSERT_TRUE(model) << model.error().message;
  const auto markers = io::read_osim_marker_set(dir / "gait2354_Scale_MarkerSet.xml", *model);
  ASSERT_TRUE(markers) << markers.error().message;
  const auto trial = io::read_trc(dir / "subject01_static.trc");
  ASSERT_TRUE(trial) << trial.error().message;
  std::vector<std::string> names;
  for (const auto& m : *markers) names.push_back(m.name);
  const std::vector<std::string>& columns = trial->trajectories.markers;
  const MarkerCorrespondence c = match_markers(names, columns);
  const std::set<std::string> in_trial(columns.begin(), columns.end());
  std::size_t expected = 0;
  for (const auto& n : names) expected += in_trial.count(n);
  EXPECT_EQ(c.matched(), expected);
  EXPECT_EQ(names.size(), 39U);
  EXPECT_EQ(c.model_only.size() + c.matched(), names.size());
  EXPECT_EQ(c.data_only.size() + c.matched(), columns.size());
  for (std::size_t m = 0; m < names.size(); ++m) {
    if (c.column_of_model[m] >= 0) {
      EXPECT_EQ(columns[static_cast<std::size_t>(c.column_of_model[m])], names[m]);
    }
  }
  // The static trial is still: its mean over the setup's range lies within 5 mm of every frame.
  const auto mean = mean_marker_positions(trial->trajectories, std::pair{1.0, 2.0});
  ASSERT_TRUE(mean) << mean.error().message;
  EXPECT_EQ(mean->end_frame - mean->first_frame, 61U);  // 60 Hz, both ends included
  for (std::size_t col = 0; col < columns.size(); ++col) {
    if (mean->samples[col] == 0) continue;
    for (std::size_t f = mean->first_frame; f < mean->end_frame; ++f) {
      const math::Vec3& p = trial->trajectories.at(f, col);
      if (p.allFinite()) {
        EXPECT_LT((p - mean->positions[col]).norm(), 0.005) << columns[col];
      }
    }
  }
}

}  // namespace
}  // namespace kinema::fit
