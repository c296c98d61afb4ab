// Gap filling on synthetic takes whose truth each method reproduces exactly (a line for linear, a
// rigid body for rigid, a constant offset for pattern, a low-rank motion for PCA), the rules
// (no extrapolation unless asked, --max-gap, donors seen through the gap), the choice of a rigid
// fill's markers, auto's validation and blend, and the report.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "kinema/math/rotation_matrix.hpp"
#include "kinema/mocap/track/fill.hpp"

namespace kinema::mocap {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const math::Vec3 kMissing(kNaN, kNaN, kNaN);

// Four markers of one rigid body turning and moving over 120 frames at 60 Hz, plus a fifth
// marker far away on another path.
MarkerTrajectories rigid_take() {
  MarkerTrajectories t = make_trajectories({"A", "B", "C", "D", "E"}, 120, 60.0);
  const std::vector<math::Vec3> body{{0.1, 0, 0}, {0, 0.12, 0}, {0, 0, 0.09}, {0.05, 0.05, 0.05}};
  for (std::size_t f = 0; f < 120; ++f) {
    const double s = static_cast<double>(f) / 60.0;
    const Eigen::AngleAxisd turn(1.3 * s + 0.4 * std::sin(5 * s),
                                 math::Vec3(0.3, 0.5, 0.8).normalized());
    const math::Vec3 origin(0.8 * s, 0.2 * std::sin(4 * s), 1.0 + 0.05 * s * s);
    for (std::size_t m = 0; m < 4; ++m) t.at(f, m) = origin + turn * body[m];
    t.at(f, 4) = math::Vec3(2.0 + std::cos(2 * s), 3.0 * s, 0.5);
  }
  return t;
}

double max_error(const MarkerTrajectories& a, const MarkerTrajectories& b, std::size_t marker,
                 std::size_t first, std::size_t end) {
  double worst = 0.0;
  for (std::size_t f = first; f < end; ++f)
    worst = std::max(worst, (a.at(f, marker) - b.at(f, marker)).norm());
  return worst;
}

void punch(MarkerTrajectories& t, std::size_t marker, std::size_t first, std::size_t end) {
  for (std::size_t f = first; f < end; ++f) t.at(f, marker) = kMissing;
}

TEST(FillMethod, NamesRoundTrip) {
  for (FillMethod m : {FillMethod::kAuto, FillMethod::kLinear, FillMethod::kSpline,
                       FillMethod::kPattern, FillMethod::kRigid, FillMethod::kPca}) {
    const auto parsed = parse_fill_method(to_string(m));
    ASSERT_TRUE(parsed);
    EXPECT_EQ(*parsed, m);
  }
  const auto bad = parse_fill_method("cubic");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message,
            "unknown fill method 'cubic' (auto, linear, spline, pattern, rigid or pca)");
}

TEST(Fill, LinearIsExactOnAStraightPathAndSplineOnAnyPathOfSlowCurvature) {
  MarkerTrajectories t = make_trajectories({"A"}, 60, 60.0);
  for (std::size_t f = 0; f < 60; ++f) {
    const double s = static_cast<double>(f) / 60.0;
    t.at(f, 0) = math::Vec3(0.5 + 1.2 * s, -0.3 * s, 1.0);
  }
  const MarkerTrajectories truth = t;
  punch(t, 0, 20, 31);
  MarkerTrajectories lin = t;
  const auto report = fill_gaps(lin, {.method = FillMethod::kLinear});
  ASSERT_TRUE(report);
  ASSERT_EQ(report->gaps.size(), 1U);
  EXPECT_EQ(report->gaps[0].method, FillMethod::kLinear);
  EXPECT_EQ(report->gaps[0].gap.frames, (FrameRange{20, 31}));
  EXPECT_LT(max_error(lin, truth, 0, 20, 31), 1e-12);
  // A natural cubic spline reproduces a straight line too.
  MarkerTrajectories spl = t;
  ASSERT_TRUE(fill_gaps(spl, {.method = FillMethod::kSpline}));
  EXPECT_LT(max_error(spl, truth, 0, 20, 31), 1e-12);
  // On a sinusoid the spline follows the curve far better than a chord does.
  for (std::size_t f = 0; f < 60; ++f) {
    const double s = static_cast<double>(f) / 60.0;
    t.at(f, 0) = math::Vec3(std::sin(2 * std::numbers::pi * s), 0, 0);
  }
  const MarkerTrajectories wave = t;
  punch(t, 0, 10, 16);
  MarkerTrajectories a = t;
  MarkerTrajectories b = t;
  ASSERT_TRUE(fill_gaps(a, {.method = FillMethod::kSpline}));
  ASSERT_TRUE(fill_gaps(b, {.method = FillMethod::kLinear}));
  EXPECT_LT(max_error(a, wave, 0, 10, 16), 0.05 * max_error(b, wave, 0, 10, 16));
}

TEST(Fill, TheQuinticSplineReproducesAQuadraticPath) {
  // A quadratic has zero third and fourth derivatives: it is its own natural quintic spline
  // (interpolation is unique), but not its own natural cubic (whose second derivative must vanish
  // at the ends).
  MarkerTrajectories t = make_trajectories({"A"}, 60, 60.0);
  for (std::size_t f = 0; f < 60; ++f) {
    const double s = static_cast<double>(f) / 60.0;
    t.at(f, 0) = math::Vec3(0.5 + 1.2 * s - 2.0 * s * s, 3.0 * s * s, 1.0);
  }
  const MarkerTrajectories truth = t;
  punch(t, 0, 20, 31);
  MarkerTrajectories quintic = t;
  const auto report = fill_gaps(quintic, {.method = FillMethod::kSpline, .spline_degree = 5});
  ASSERT_TRUE(report);
  EXPECT_EQ(report->gaps[0].method, FillMethod::kSpline);
  EXPECT_LT(max_error(quintic, truth, 0, 20, 31), 1e-9);
  MarkerTrajectories cubic = t;
  ASSERT_TRUE(fill_gaps(cubic, {.method = FillMethod::kSpline}));
  EXPECT_GT(max_error(cubic, truth, 0, 20, 31), 1e-7);
  // A quintic needs three samples each side.
  MarkerTrajectories edge = truth;
  punch(edge, 0, 2, 10);
  const auto near_start = fill_gaps(edge, {.method = FillMethod::kSpline, .spline_degree = 5});
  ASSERT_TRUE(near_start);
  EXPECT_EQ(near_start->gaps[0].reason,
            "spline: the spline needs 3 seen frames each side (2 before, 8 after)");
  EXPECT_FALSE(fill_gaps(edge, {.spline_degree = 4}));
}

TEST(Fill, RigidIsExactOnARigidBody) {
  const MarkerTrajectories truth = rigid_take();
  MarkerTrajectories t = truth;
  punch(t, 3, 30, 75);
  const auto report = fill_gaps(t, {.method = FillMethod::kRigid});
  ASSERT_TRUE(report);
  ASSERT_EQ(report->gaps.size(), 1U);
  EXPECT_EQ(report->gaps[0].method, FillMethod::kRigid);
  EXPECT_EQ(report->gaps[0].donors.size(), 3U);
  for (std::size_t d : report->gaps[0].donors) EXPECT_LT(d, 3U);  // not the far marker E
  EXPECT_LT(max_error(t, truth, 3, 30, 75), 1e-9);
}

TEST(Fill, RigidNeedsThreeMarkersOfTheSegment) {
  MarkerTrajectories t = rigid_take();
  punch(t, 3, 30, 75);
  punch(t, 2, 50, 52);  // C missing inside the gap: only A and B are seen through it
  const auto report = fill_gaps(t, {.method = FillMethod::kRigid});
  ASSERT_TRUE(report);
  const GapFill& d = report->gaps[0].marker == 3 ? report->gaps[0] : report->gaps[1];
  EXPECT_FALSE(d.filled());
  EXPECT_NE(d.reason.find("rigid: 2 marker(s) of the same segment"), std::string::npos) << d.reason;
  EXPECT_TRUE(std::isnan(t.at(40, 3).x()));
}

// A small portable generator of noise in [−0.5, 0.5).
struct Noise {
  std::uint64_t state;
  double operator()() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11U) / 9007199254740992.0 - 0.5;
  }
};

TEST(Fill, RigidTakesThreeMarkersThatFixTheRotation) {
  // A forearm: the gap's marker W sits 5 cm off the line of three markers (elbow, forearm,
  // wrist) whose distances to it vary least (0.3 mm of noise); a fourth, on the hand, is off
  // that line but noisier (1 mm). The three on the line leave the turn about it to their noise,
  // which the 5 cm lever carries to W; the best placed three (rigid_candidates = 4) do not.
  MarkerTrajectories t = make_trajectories({"W", "E", "F", "R", "H"}, 240, 60.0);
  const std::vector<math::Vec3> body{
      {0.25, 0.05, 0.0}, {0, 0, 0}, {0.12, 0.002, 0}, {0.25, -0.001, 0.001}, {0.32, 0.0, 0.05}};
  Noise noise{2024};
  for (std::size_t f = 0; f < 240; ++f) {
    const double s = static_cast<double>(f) / 60.0;
    const Eigen::AngleAxisd turn(0.9 * s + 0.5 * std::sin(3 * s),
                                 math::Vec3(1.0, 0.3, 0.2).normalized());
    const math::Vec3 origin(0.5 * s, 0.1 * std::sin(2 * s), 1.0);
    for (std::size_t m = 0; m < 5; ++m) {
      const double sd = m == 0 ? 0.0 : m == 4 ? 0.002 : 0.0006;
      t.at(f, m) = origin + turn * body[m] + sd * math::Vec3(noise(), noise(), noise());
    }
  }
  const MarkerTrajectories truth = t;
  punch(t, 0, 100, 140);
  MarkerTrajectories line = t;
  const auto on_line = fill_gaps(line, {.method = FillMethod::kRigid, .rigid_candidates = 3});
  const auto placed = fill_gaps(t, {.method = FillMethod::kRigid});
  ASSERT_TRUE(on_line);
  ASSERT_TRUE(placed);
  std::vector<std::size_t> three = on_line->gaps[0].donors;
  std::sort(three.begin(), three.end());
  EXPECT_EQ(three, (std::vector<std::size_t>{1, 2, 3}));
  ASSERT_EQ(placed->gaps[0].donors.size(), 3U);
  EXPECT_NE(std::find(placed->gaps[0].donors.begin(), placed->gaps[0].donors.end(), 4U),
            placed->gaps[0].donors.end());
  const double err_line = max_error(line, truth, 0, 100, 140);
  const double err_placed = max_error(t, truth, 0, 100, 140);
  EXPECT_LT(err_placed, 0.5 * err_line) << err_placed << " m against " << err_line << " m";
  EXPECT_LT(err_placed, 0.005);
  EXPECT_FALSE(fill_gaps(t, {.rigid_candidates = 2}));
}

TEST(Fill, PatternIsExactForAConstantOffset) {
  MarkerTrajectories t = rigid_take();
  for (std::size_t f = 0; f < 120; ++f) t.at(f, 1) = t.at(f, 4) + math::Vec3(0.1, -0.2, 0.3);
  const MarkerTrajectories truth = t;
  punch(t, 1, 10, 100);
  const auto report = fill_gaps(t, {.method = FillMethod::kPattern});
  ASSERT_TRUE(report);
  EXPECT_EQ(report->gaps[0].donors, std::vector<std::size_t>{4});
  EXPECT_LT(max_error(t, truth, 1, 10, 100), 1e-12);
}

TEST(Fill, PcaIsExactOnALowRankMotion) {
  // Every coordinate a fixed mix of two signals: two components hold the whole motion.
  MarkerTrajectories t = make_trajectories({"A", "B", "C", "D"}, 200, 60.0);
  for (std::size_t f = 0; f < 200; ++f) {
    const double s = static_cast<double>(f) / 60.0;
    const double u = std::sin(2.1 * s);
    const double v = std::cos(0.7 * s) + 0.3 * s;
    for (std::size_t m = 0; m < 4; ++m) {
      const double k = static_cast<double>(m + 1);
      t.at(f, m) = math::Vec3(k * u + v, 0.5 * u - k * v, 0.2 * k + u * v * 0.0 + 0.1 * u);
    }
  }
  const MarkerTrajectories truth = t;
  punch(t, 2, 50, 140);
  const auto report = fill_gaps(t, {.method = FillMethod::kPca});
  ASSERT_TRUE(report);
  EXPECT_EQ(report->gaps[0].method, FillMethod::kPca);
  EXPECT_EQ(report->gaps[0].donors.size(), 3U);
  EXPECT_LT(max_error(t, truth, 2, 50, 140), 1e-8);
  // So in world coordinates (Gløersen & Federolf's own), with one model, and trained on a
  // window of 30 frames each side.
  for (const FillOptions& o : {FillOptions{.method = FillMethod::kPca, .pca_local_frame = false},
                               FillOptions{.method = FillMethod::kPca, .pca_ensemble = false},
                               FillOptions{.method = FillMethod::kPca, .pca_window = 30}}) {
    MarkerTrajectories u = truth;
    punch(u, 2, 50, 140);
    ASSERT_TRUE(fill_gaps(u, o));
    EXPECT_LT(max_error(u, truth, 2, 50, 140), 1e-8);
  }
}

TEST(Fill, PcaContinuesItsErrorAcrossAShortGap) {
  // The low-rank motion of PcaIsExactOnALowRankMotion plus, on the gapped marker, a smooth
  // drift that no donor carries: PCA's error is that drift, which a spline through the error
  // beside the gap follows and a linear blend between its two ends does not.
  MarkerTrajectories t = make_trajectories({"A", "B", "C", "D"}, 200, 60.0);
  for (std::size_t f = 0; f < 200; ++f) {
    const double s = static_cast<double>(f) / 60.0;
    const double u = std::sin(2.1 * s);
    const double v = std::cos(0.7 * s) + 0.3 * s;
    for (std::size_t m = 0; m < 4; ++m) {
      const double k = static_cast<double>(m + 1);
      t.at(f, m) = math::Vec3(k * u + v, 0.5 * u - k * v, 0.2 * k + 0.1 * u);
    }
    t.at(f, 2) += 0.03 * math::Vec3(std::sin(9.0 * s), std::cos(7.0 * s), 0.0);
  }
  const MarkerTrajectories truth = t;
  punch(t, 2, 90, 102);
  MarkerTrajectories blended = t;
  ASSERT_TRUE(fill_gaps(blended, {.method = FillMethod::kPca}));
  MarkerTrajectories continued = t;
  ASSERT_TRUE(
      fill_gaps(continued, {.method = FillMethod::kPca, .pca_continue_error_max_seconds = 0.2}));
  const double err_blended = max_error(blended, truth, 2, 90, 102);
  const double err_continued = max_error(continued, truth, 2, 90, 102);
  EXPECT_LT(err_continued, 0.2 * err_blended) << err_continued << " m against " << err_blended;
  // Longer than the duration: blended as before.
  MarkerTrajectories longer = t;
  ASSERT_TRUE(
      fill_gaps(longer, {.method = FillMethod::kPca, .pca_continue_error_max_seconds = 0.1}));
  EXPECT_EQ(max_error(longer, blended, 2, 90, 102), 0.0);
  EXPECT_FALSE(fill_gaps(t, {.pca_continue_error_max_seconds = -1.0}));
}

TEST(Fill, NeverExtrapolatesUnlessAskedAndHonoursMaxGap) {
  const MarkerTrajectories truth = rigid_take();
  MarkerTrajectories t = truth;
  punch(t, 0, 0, 10);     // at the start
  punch(t, 1, 110, 120);  // at the end
  punch(t, 2, 40, 60);    // 20 frames inside
  punch(t, 3, 40, 45);    // 5 frames inside
  MarkerTrajectories a = t;
  const auto report = fill_gaps(a, {.method = FillMethod::kAuto, .max_gap = 10});
  ASSERT_TRUE(report);
  ASSERT_EQ(report->gaps.size(), 4U);
  EXPECT_FALSE(report->gaps[0].filled());
  EXPECT_EQ(report->gaps[0].reason, "before the marker's first sample (no extrapolation)");
  EXPECT_FALSE(report->gaps[1].filled());
  EXPECT_EQ(report->gaps[1].reason, "after the marker's last sample (no extrapolation)");
  EXPECT_FALSE(report->gaps[2].filled());
  EXPECT_EQ(report->gaps[2].reason, "20 frames: longer than the longest gap filled (10 frames)");
  EXPECT_TRUE(report->gaps[3].filled());
  EXPECT_EQ(report->filled_count(), 1U);
  EXPECT_TRUE(std::isnan(a.at(5, 0).x()));
  EXPECT_TRUE(std::isnan(a.at(115, 1).x()));
  // Asked to extrapolate, the donor methods fill the ends (rigid: exact on a rigid body). The
  // inner gaps of C and D overlap, so each has only two markers of the body seen through it.
  MarkerTrajectories b = t;
  const auto ext = fill_gaps(b, {.method = FillMethod::kRigid, .extrapolate = true});
  ASSERT_TRUE(ext);
  EXPECT_TRUE(ext->gaps[0].filled());
  EXPECT_TRUE(ext->gaps[1].filled());
  EXPECT_FALSE(ext->gaps[2].filled());
  EXPECT_FALSE(ext->gaps[3].filled());
  EXPECT_LT(max_error(b, truth, 0, 0, 10), 1e-9);
  EXPECT_LT(max_error(b, truth, 1, 110, 120), 1e-9);
  // Linear never extrapolates.
  MarkerTrajectories c = t;
  const auto lin = fill_gaps(c, {.method = FillMethod::kLinear, .extrapolate = true});
  ASSERT_TRUE(lin);
  EXPECT_EQ(lin->gaps[0].reason, "linear: linear interpolation does not extrapolate");
}

TEST(Fill, AutoInterpolatesShortGapsAndUsesDonorsForLongOnes) {
  const MarkerTrajectories truth = rigid_take();
  MarkerTrajectories t = truth;
  punch(t, 0, 20, 22);
  punch(t, 1, 40, 80);
  const auto report = fill_gaps(t);
  ASSERT_TRUE(report);
  EXPECT_EQ(report->gaps[0].method, FillMethod::kSpline);
  EXPECT_EQ(report->gaps[1].method, FillMethod::kPca);
  EXPECT_EQ(report->count(FillMethod::kSpline), 1U);
  EXPECT_LT(max_error(t, truth, 1, 40, 80), 1e-3);
}

TEST(Fill, AutoSwitchesAtTheInterpolationDuration) {
  const MarkerTrajectories truth = rigid_take();
  MarkerTrajectories t = truth;
  punch(t, 0, 20, 24);  // 4 frames at 60 Hz: 0.067 s, interpolated
  punch(t, 1, 40, 45);  // 5 frames: 0.083 s, donors
  const auto report = fill_gaps(t);
  ASSERT_TRUE(report);
  EXPECT_EQ(report->gaps[0].method, FillMethod::kSpline);
  // A donor method (PCA first; the rigid fill, exact here, where it validates clearly better).
  EXPECT_TRUE(report->gaps[1].method == FillMethod::kPca ||
              report->gaps[1].method == FillMethod::kRigid);
  MarkerTrajectories u = truth;
  punch(u, 1, 40, 45);
  const auto longer = fill_gaps(u, {.auto_interpolation_max_seconds = 0.1});
  ASSERT_TRUE(longer);
  EXPECT_EQ(longer->gaps[0].method, FillMethod::kSpline);
}

TEST(Fill, AutoValidationPrefersWhatWorksBesideTheGap) {
  // Marker A moves smoothly on its own; the others jitter at random, unrelated to it: the
  // principal components predict A badly, the spline well, and the stretches beside the gap
  // show it.
  MarkerTrajectories t = make_trajectories({"A", "B", "C", "D"}, 200, 60.0);
  std::uint64_t state = 12345;
  const auto noise = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11U) / 9007199254740992.0 - 0.5;
  };
  for (std::size_t f = 0; f < 200; ++f) {
    const double s = static_cast<double>(f) / 60.0;
    t.at(f, 0) = math::Vec3(std::sin(s), std::cos(0.7 * s), 0.2 * s);
    for (std::size_t m = 1; m < 4; ++m)
      t.at(f, m) =
          math::Vec3(noise(), noise(), noise()) + math::Vec3(2.0 * static_cast<double>(m), 0, 0);
  }
  const MarkerTrajectories truth = t;
  punch(t, 0, 90, 102);
  MarkerTrajectories plain = t;
  const auto first = fill_gaps(plain, {.auto_validate = false});
  ASSERT_TRUE(first);
  EXPECT_EQ(first->gaps[0].method, FillMethod::kPca);
  const auto validated = fill_gaps(t, {.auto_validate = true});
  ASSERT_TRUE(validated);
  EXPECT_EQ(validated->gaps[0].method, FillMethod::kSpline);
  EXPECT_LT(max_error(t, truth, 0, 90, 102), 0.2 * max_error(plain, truth, 0, 90, 102));
}

TEST(Fill, AutoBlendsTheTwoFillsThatValidateBest) {
  // A rigid body whose markers each wobble on their own (4 mm, smoothly): no method is exact,
  // their errors differ, and a blend of two does better on the stretches beside the gap than
  // either.
  MarkerTrajectories t = rigid_take();
  for (std::size_t f = 0; f < 120; ++f) {
    const double s = static_cast<double>(f) / 60.0;
    for (std::size_t m = 0; m < 4; ++m) {
      const double k = static_cast<double>(m);
      t.at(f, m) +=
          0.004 * math::Vec3(std::sin(7 * s + k), std::cos(5 * s + 2 * k), std::sin(3 * s + 3 * k));
    }
  }
  const MarkerTrajectories truth = t;
  punch(t, 3, 50, 70);
  MarkerTrajectories blended = t;
  const auto report = fill_gaps(blended);
  ASSERT_TRUE(report);
  const GapFill& g = report->gaps[0];
  ASSERT_NE(g.blended_with, FillMethod::kNone);
  EXPECT_NE(g.blended_with, g.method);
  EXPECT_GE(g.weight, 0.0);
  EXPECT_LT(g.weight, 1.0);
  // The blend is the two methods' own fills (auto's rigid candidate with its looser segment
  // test), weighted as reported.
  const FillOptions own{.rigid_max_distance_sd = FillOptions{}.auto_rigid_max_distance_sd};
  MarkerTrajectories a = t;
  MarkerTrajectories b = t;
  FillOptions oa = own;
  oa.method = g.method;
  FillOptions ob = own;
  ob.method = g.blended_with;
  ASSERT_TRUE(fill_gaps(a, oa));
  ASSERT_TRUE(fill_gaps(b, ob));
  for (std::size_t f = 50; f < 70; ++f) {
    const math::Vec3 expected = g.weight * a.at(f, 3) + (1.0 - g.weight) * b.at(f, 3);
    EXPECT_LT((blended.at(f, 3) - expected).norm(), 1e-12) << f;
  }
  // Without the blend: the choice alone, with weight 1.
  MarkerTrajectories single = t;
  const auto alone = fill_gaps(single, {.auto_blend = false});
  ASSERT_TRUE(alone);
  EXPECT_EQ(alone->gaps[0].blended_with, FillMethod::kNone);
  EXPECT_EQ(alone->gaps[0].weight, 1.0);
  // Here (spline and rigid, 0.8 : 0.2) it also does better on the gap itself: 1.71 mm at worst
  // against 1.85.
  EXPECT_LT(max_error(blended, truth, 3, 50, 70), max_error(single, truth, 3, 50, 70));
}

TEST(Fill, NeverSeenMarkersAndBadOptions) {
  MarkerTrajectories t = rigid_take();
  punch(t, 4, 0, 120);
  const auto report = fill_gaps(t);
  ASSERT_TRUE(report);
  ASSERT_EQ(report->gaps.size(), 1U);
  EXPECT_EQ(report->gaps[0].reason, "the marker is never seen");
  EXPECT_FALSE(fill_gaps(t, {.rigid_markers = 2}));
  EXPECT_FALSE(fill_gaps(t, {.pca_variance = 0.0}));
  EXPECT_FALSE(fill_gaps(t, {.method = FillMethod::kNone}));
  EXPECT_FALSE(fill_gaps(t, {.spline_context = 2, .spline_min_context = 3}));
  EXPECT_FALSE(fill_gaps(t, {.pca_ensemble_variance = 1.5}));
  EXPECT_FALSE(fill_gaps(t, {.auto_interpolation_max_seconds = -1.0}));
  MarkerTrajectories broken = t;
  broken.positions.pop_back();
  EXPECT_FALSE(fill_gaps(broken));
}

}  // namespace
}  // namespace kinema::mocap
