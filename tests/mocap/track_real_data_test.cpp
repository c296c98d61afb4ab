// Tracking and labelling on real labelled takes of ../shared/data: labels stripped, frames
// shuffled, occlusions punched, ghosts added (kinema_test/corrupt_markers.hpp), then tracked,
// labelled from a complete frame of the uncorrupted take and scored sample by sample.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>

#include "kinema_test/corrupt_markers.hpp"
#include "kinema_test/reduced.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/io/c3d.hpp"
#include "kinema/io/trc.hpp"
#include "kinema/mocap/track/label.hpp"
#include "kinema/mocap/track/label_template.hpp"
#include "kinema/mocap/track/runs.hpp"
#include "kinema/mocap/track/track.hpp"

namespace kinema::mocap {
namespace {

core::Result<MarkerTrajectories> load(const std::filesystem::path& file) {
  if (file.extension() == ".trc") {
    auto data = io::read_trc(file);
    if (!data) return data.error();
    return data->trajectories;
  }
  auto c3d = io::read_c3d(file);
  if (!c3d) return c3d.error();
  return io::trajectories_of(*c3d);
}

struct Figures {
  test::LabelScore score;
  LabelResult label;
  TrackResult track;
  double seconds = 0.0;
};

Figures run(const MarkerTrajectories& truth, std::uint64_t seed) {
  Figures fig;
  test::CorruptOptions co{.seed = seed};
  if (std::getenv("NOCORRUPT")) {
    co.occluded_fraction = 0;
    co.min_ghosts = co.max_ghosts = 0;
  }
  if (std::getenv("RAWTRACK")) {
    auto r = track_markers(truth);
    std::printf("raw: pieces %zu births %zu\n", r->pieces, r->births);
  }
  const test::CorruptedTake take = test::corrupt_markers(truth, co);
  const auto t0 = std::chrono::steady_clock::now();
  auto tracked = track_markers(take.points, {.reidentify = std::getenv("NOREID") == nullptr});
  EXPECT_TRUE(tracked) << tracked.error().message;
  if (!tracked) return fig;
  auto tmpl = template_from_frame(truth);
  EXPECT_TRUE(tmpl) << tmpl.error().message;
  if (!tmpl) return fig;
  auto labelled = label_markers(tracked->trajectories, *tmpl);
  EXPECT_TRUE(labelled) << labelled.error().message;
  if (!labelled) return fig;
  fig.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fig.score = test::score_labelling(take, labelled->trajectories);
  fig.label = *labelled;
  fig.track = *tracked;
  return fig;
}

void report(std::string_view name, const Figures& f) {
  std::printf(
      "%s: %zu samples, %.4f %% correct, %zu wrong, %.2f swaps/1e4, %zu ghosts labelled; "
      "tracked %zu pieces -> %zu trajectories, %zu labelled, %zu swaps repaired, %.2f s\n",
      std::string(name).c_str(), f.score.samples, 100.0 * f.score.correct_fraction(), f.score.wrong,
      f.score.swaps_per_10k(), f.score.ghosts_labelled, f.track.pieces,
      f.track.trajectories.markers.size(), f.label.labelled, f.label.swaps_repaired, f.seconds);
}

TEST(TrackRealData, Explore) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const char* env = std::getenv("TRACK_FILE");
  if (env == nullptr) GTEST_SKIP();
  auto t = load(data / env);
  ASSERT_TRUE(t) << t.error().message;
  std::size_t step = std::getenv("TRACK_STEP") ? std::stoul(std::getenv("TRACK_STEP")) : 1;
  std::size_t first = std::getenv("TRACK_FIRST") ? std::stoul(std::getenv("TRACK_FIRST")) : 0;
  std::size_t count = std::getenv("TRACK_COUNT") ? std::stoul(std::getenv("TRACK_COUNT")) : 100000;
  MarkerTrajectories w = test::subsample(*t, step, first, count);
  {
    std::vector<std::string> names;
    for (auto& n : w.markers)
      if (n[0] != '*') names.push_back(n);
    w = test::select_markers(w, names);
  }
  if (std::getenv("TRACK_NMARK")) {
    auto names = w.markers;
    names.resize(std::stoul(std::getenv("TRACK_NMARK")));
    w = test::select_markers(w, names);
  }
  std::printf("%zu markers, %zu frames at %g Hz\n", w.markers.size(), w.frame_count(),
              w.frame_rate);
  const Figures fig = run(w, 1);
  report(env, fig);
  std::printf("births %zu deaths %zu ghosts %zu pieces %zu reid %zu swaps %zu unl %zu\n",
              fig.track.births, fig.track.deaths, fig.track.ghost_trajectories, fig.track.pieces,
              fig.track.reidentified, fig.track.swaps_repaired, fig.track.unlabelled_points);
  {
    auto r = track_markers(test::corrupt_markers(w, {.seed = 1}).points,
                           {.min_length = 8, .reidentify = false});
    std::vector<int> hist(w.frame_count() / 100 + 1, 0);
    for (std::size_t c = 0; c < r->trajectories.markers.size(); ++c)
      for (auto run : valid_runs(r->trajectories, c)) hist[run.first / 100]++;
    for (std::size_t k = 0; k < hist.size(); ++k) std::printf("%zu:%d ", k * 100, hist[k]);
    std::printf("\n");
  }
  std::size_t gaps = 0;
  for (std::size_t m = 0; m < w.markers.size(); ++m) gaps += gaps_of(w, m).size();
  std::printf("original gaps %zu\n", gaps);
}

}  // namespace
}  // namespace kinema::mocap
namespace kinema::mocap {
TEST(TrackRealData, Motion) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const char* env = std::getenv("TRACK_FILE");
  if (env == nullptr) GTEST_SKIP();
  auto t = load(data / env);
  ASSERT_TRUE(t);
  const std::size_t step = std::getenv("TRACK_STEP") ? std::stoul(std::getenv("TRACK_STEP")) : 1;
  MarkerTrajectories w = test::subsample(*t, step);
  std::vector<double> acc, nn;
  for (std::size_t m = 0; m < w.markers.size(); ++m) {
    double worst = 0;
    std::size_t wf = 0;
    for (std::size_t f = 2; f < w.frame_count(); ++f) {
      auto a = w.at(f, m) - 2 * w.at(f - 1, m) + w.at(f - 2, m);
      if (a.allFinite() && a.norm() > worst) {
        worst = a.norm();
        wf = f;
      }
      if (a.allFinite()) acc.push_back(a.norm());
    }
    double closest = 1e9;
    for (std::size_t f = 0; f < w.frame_count(); f += 1)
      for (std::size_t k = 0; k < w.markers.size(); ++k)
        if (k != m && w.at(f, m).allFinite() && w.at(f, k).allFinite())
          closest = std::min(closest, (w.at(f, m) - w.at(f, k)).norm());
    std::printf("%-10s max 2nd diff %.4f at frame %zu, closest other %.4f\n", w.markers[m].c_str(),
                worst, wf, closest);
  }
  std::sort(acc.begin(), acc.end());
  std::printf("2nd diff p50 %.5f p99 %.5f p999 %.5f\n", acc[acc.size() / 2],
              acc[acc.size() * 99 / 100], acc[acc.size() * 999 / 1000]);
}
}  // namespace kinema::mocap
