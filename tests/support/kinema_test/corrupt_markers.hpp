#pragma once
// The corruption harness of the tracking and labelling tests (seeded, deterministic): a labelled
// take loses its labels, each frame is shuffled, runs of frames are removed per marker
// (occlusions), ghost points are added near the body; after tracking and labelling, the result
// is scored against the truth sample by sample.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "kinema/mocap/camera/marker_trajectories.hpp"

namespace kinema::test {

struct CorruptOptions {
  std::uint64_t seed = 1;
  double occluded_fraction = 0.05;  ///< Share of each marker's samples removed …
  std::size_t min_occlusion = 5;    ///< … in runs of this many frames …
  std::size_t max_occlusion = 60;   ///< … up to this many.
  std::size_t min_ghosts = 1;       ///< Ghost points per frame, at least …
  std::size_t max_ghosts = 3;       ///< … and at most.
  /// A ghost sits this far from a true marker of the frame at least (also from occluded ones:
  /// a ghost where an occluded marker truly is would be that marker) …
  double ghost_min_distance_m = 0.04;
  double ghost_max_offset_m = 0.15;  ///< … and at most this far from the marker it follows.
  std::size_t max_ghost_life = 10;   ///< A ghost follows its marker for 1 … this many frames.
};

/// Truth of one slot of a corrupted frame.
inline constexpr int kGhost = -1;
inline constexpr int kEmpty = -2;

struct CorruptedTake {
  mocap::MarkerTrajectories points{};  ///< U1 … Un, shuffled per frame, NaN-padded.
  std::vector<int> truth{};            ///< Per slot: the true marker index, kGhost or kEmpty.
  std::vector<std::string> names{};    ///< The true markers' names.
  std::size_t true_samples = 0;
  std::size_t ghost_samples = 0;
  std::size_t removed_samples = 0;  ///< Samples the occlusions took away.
};

inline bool finite3(const math::Vec3& p) { return p.allFinite(); }

/// A synthetic labelled take: `bodies` rigid bodies of four markers each (C<b>_<k>, 4–12 cm
/// apart, no two distances alike), each turning and travelling on its own smooth path through a 2 m
/// volume, `frames` frames at `rate` Hz (seeded).
inline mocap::MarkerTrajectories rigid_bodies_take(std::size_t bodies, std::size_t frames,
                                                   double rate, std::uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::string> names;
  std::vector<std::array<math::Vec3, 4>> shapes(bodies);
  std::vector<math::Vec3> centre(bodies), axis(bodies), drift(bodies);
  std::vector<double> spin(bodies);
  for (std::size_t b = 0; b < bodies; ++b) {
    // Four points 4–12 cm apart whose six distances differ by 1 cm or more (real marker sets
    // are placed asymmetrically: a symmetric body has no identity to find).
    for (int attempt = 0; attempt < 10000; ++attempt) {
      for (auto& p : shapes[b]) p = math::Vec3(u(rng), u(rng), u(rng)) * 0.06;
      std::vector<double> d;
      for (std::size_t i = 0; i < 4; ++i)
        for (std::size_t j = i + 1; j < 4; ++j) d.push_back((shapes[b][i] - shapes[b][j]).norm());
      std::sort(d.begin(), d.end());
      bool ok = d.front() >= 0.04;
      for (std::size_t i = 1; i < d.size(); ++i) ok = ok && d[i] - d[i - 1] >= 0.01;
      if (ok) break;
    }
    for (std::size_t k = 0; k < 4; ++k) names.push_back(fmt::format("C{}_{}", b + 1, k + 1));
    centre[b] = math::Vec3(static_cast<double>(b) * 0.4 - 1.0, 0.3 * u(rng), 1.0 + 0.5 * u(rng));
    axis[b] = math::Vec3(u(rng), u(rng), u(rng)).normalized();
    drift[b] = math::Vec3(u(rng), u(rng), 0.3 * u(rng)) * 0.6;  // m/s
    spin[b] = 2.0 * u(rng);                                     // rad/s
  }
  mocap::MarkerTrajectories t = mocap::make_trajectories(names, frames, rate);
  for (std::size_t f = 0; f < frames; ++f) {
    const double time = static_cast<double>(f) / rate;
    for (std::size_t b = 0; b < bodies; ++b) {
      const Eigen::AngleAxisd turn(spin[b] * time, axis[b]);
      const math::Vec3 c = centre[b] + drift[b] * std::sin(time);
      for (std::size_t k = 0; k < 4; ++k) t.at(f, b * 4 + k) = c + turn * shapes[b][k];
    }
  }
  return t;
}

/// Every `step`-th frame of `t` starting at `first`, at most `count` frames (rate divided by step).
inline mocap::MarkerTrajectories subsample(
    const mocap::MarkerTrajectories& t, std::size_t step, std::size_t first = 0,
    std::size_t count = std::numeric_limits<std::size_t>::max()) {
  std::vector<std::size_t> keep;
  for (std::size_t f = first; f < t.frame_count() && keep.size() < count; f += step)
    keep.push_back(f);
  mocap::MarkerTrajectories out =
      mocap::make_trajectories(t.markers, keep.size(), t.frame_rate / static_cast<double>(step));
  for (std::size_t k = 0; k < keep.size(); ++k) {
    out.times[k] = t.times[keep[k]];
    for (std::size_t m = 0; m < t.markers.size(); ++m) out.at(k, m) = t.at(keep[k], m);
  }
  return out;
}

/// Only the markers of `t` named in `names` (in that order).
inline mocap::MarkerTrajectories select_markers(const mocap::MarkerTrajectories& t,
                                                const std::vector<std::string>& names) {
  mocap::MarkerTrajectories out = mocap::make_trajectories(names, t.frame_count(), t.frame_rate);
  out.times = t.times;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const auto it = std::find(t.markers.begin(), t.markers.end(), names[k]);
    const auto m = static_cast<std::size_t>(it - t.markers.begin());
    for (std::size_t f = 0; f < t.frame_count(); ++f) out.at(f, k) = t.at(f, m);
  }
  return out;
}

/// Strips the labels of `labelled`, removes occlusions, adds ghosts and shuffles every frame.
inline CorruptedTake corrupt_markers(const mocap::MarkerTrajectories& labelled,
                                     const CorruptOptions& o = {}) {
  std::mt19937_64 rng(o.seed);
  const std::size_t frames = labelled.frame_count();
  const std::size_t markers = labelled.markers.size();
  std::vector<char> seen(frames * markers, 0);
  for (std::size_t i = 0; i < frames * markers; ++i)
    seen[i] = finite3(labelled.positions[i]) ? 1 : 0;
  CorruptedTake out;
  out.names = labelled.markers;
  // Occlusions: runs per marker until the share is removed.
  std::uniform_int_distribution<std::size_t> run_length(o.min_occlusion, o.max_occlusion);
  for (std::size_t m = 0; m < markers; ++m) {
    std::size_t valid = 0;
    for (std::size_t f = 0; f < frames; ++f) valid += seen[f * markers + m];
    const auto target = static_cast<std::size_t>(o.occluded_fraction * static_cast<double>(valid));
    std::size_t removed = 0;
    for (int attempt = 0; attempt < 10000 && removed < target && frames > o.max_occlusion;
         ++attempt) {
      const std::size_t len = run_length(rng);
      const std::size_t start = std::uniform_int_distribution<std::size_t>(0, frames - len)(rng);
      for (std::size_t f = start; f < start + len; ++f) {
        if (seen[f * markers + m] == 1) {
          seen[f * markers + m] = 0;
          ++removed;
        }
      }
    }
    out.removed_samples += removed;
  }
  // Ghosts follow a marker at a fixed offset for a few frames.
  struct Ghost {
    std::size_t anchor;
    math::Vec3 offset;
    std::size_t life;
  };
  std::vector<Ghost> ghosts;
  std::uniform_int_distribution<std::size_t> ghost_count(o.min_ghosts, o.max_ghosts);
  std::uniform_int_distribution<std::size_t> life(1, o.max_ghost_life);
  std::uniform_int_distribution<std::size_t> any_marker(0, markers - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto far_from_truth = [&](std::size_t f, const math::Vec3& p) {
    for (std::size_t m = 0; m < markers; ++m) {
      const math::Vec3& q = labelled.at(f, m);
      if (finite3(q) && (q - p).norm() < o.ghost_min_distance_m) return false;
    }
    return true;
  };
  const std::size_t slots = markers + o.max_ghosts;
  std::vector<std::string> names;
  for (std::size_t k = 0; k < slots; ++k) names.push_back(fmt::format("U{}", k + 1));
  out.points = mocap::make_trajectories(names, frames, labelled.frame_rate);
  out.points.times = labelled.times;
  out.truth.assign(frames * slots, kEmpty);
  std::vector<std::pair<math::Vec3, int>> frame_points;
  for (std::size_t f = 0; f < frames; ++f) {
    frame_points.clear();
    for (std::size_t m = 0; m < markers; ++m)
      if (seen[f * markers + m]) frame_points.emplace_back(labelled.at(f, m), static_cast<int>(m));
    const std::size_t want = ghost_count(rng);
    if (ghosts.size() > want) ghosts.resize(want);
    for (int attempt = 0; attempt < 50 && ghosts.size() < want; ++attempt) {
      const std::size_t anchor = any_marker(rng);
      if (!finite3(labelled.at(f, anchor))) continue;
      math::Vec3 dir(normal(rng), normal(rng), normal(rng));
      dir.normalize();
      const double r =
          o.ghost_min_distance_m + unit(rng) * (o.ghost_max_offset_m - o.ghost_min_distance_m);
      const Ghost g{anchor, dir * r, life(rng)};
      if (far_from_truth(f, labelled.at(f, anchor) + g.offset)) ghosts.push_back(g);
    }
    for (std::size_t k = 0; k < ghosts.size();) {
      const math::Vec3 p = labelled.at(f, ghosts[k].anchor) + ghosts[k].offset;
      if (ghosts[k].life == 0 || !finite3(p) || !far_from_truth(f, p)) {
        ghosts.erase(ghosts.begin() + static_cast<std::ptrdiff_t>(k));
        continue;
      }
      frame_points.emplace_back(p, kGhost);
      --ghosts[k].life;
      ++k;
    }
    std::shuffle(frame_points.begin(), frame_points.end(), rng);
    for (std::size_t k = 0; k < frame_points.size() && k < slots; ++k) {
      out.points.at(f, k) = frame_points[k].first;
      out.truth[f * slots + k] = frame_points[k].second;
      if (frame_points[k].second == kGhost)
        ++out.ghost_samples;
      else
        ++out.true_samples;
    }
  }
  return out;
}

struct LabelScore {
  std::size_t samples = 0;          ///< True samples offered to the tracker.
  std::size_t correct = 0;          ///< … that carry their true name in the output.
  std::size_t wrong = 0;            ///< … that carry another marker's name.
  std::size_t swaps = 0;            ///< Times a true marker started carrying a wrong name.
  std::size_t ghosts_labelled = 0;  ///< Ghost samples that carry a true marker's name.
  [[nodiscard]] double correct_fraction() const {
    return samples == 0 ? 0.0 : static_cast<double>(correct) / static_cast<double>(samples);
  }
  [[nodiscard]] double swaps_per_10k() const {
    return samples == 0 ? 0.0 : 1e4 * static_cast<double>(swaps) / static_cast<double>(samples);
  }
};

/// Scores `labelled` (columns named after the true markers, then any others) against the truth
/// of `take`: every output sample is matched to the input slot it was copied from.
inline LabelScore score_labelling(const CorruptedTake& take,
                                  const mocap::MarkerTrajectories& labelled) {
  LabelScore s;
  const std::size_t frames = take.points.frame_count();
  const std::size_t slots = take.points.markers.size();
  const std::size_t markers = take.names.size();
  std::vector<int> name_of_column(labelled.markers.size(), -1);
  for (std::size_t c = 0; c < labelled.markers.size(); ++c) {
    const auto it = std::find(take.names.begin(), take.names.end(), labelled.markers[c]);
    if (it != take.names.end()) name_of_column[c] = static_cast<int>(it - take.names.begin());
  }
  std::vector<int> last_wrong(markers, -1);  // the wrong name a marker carried last, if any
  std::vector<int> got(slots);
  for (std::size_t f = 0; f < frames; ++f) {
    std::fill(got.begin(), got.end(), -1);
    for (std::size_t c = 0; c < labelled.markers.size(); ++c) {
      if (name_of_column[c] < 0) continue;
      const math::Vec3& p = labelled.at(f, c);
      if (!finite3(p)) continue;
      for (std::size_t k = 0; k < slots; ++k) {
        if (got[k] < 0 && take.points.at(f, k) == p) {
          got[k] = name_of_column[c];
          break;
        }
      }
    }
    for (std::size_t k = 0; k < slots; ++k) {
      const int truth = take.truth[f * slots + k];
      if (truth == kEmpty) continue;
      if (truth == kGhost) {
        s.ghosts_labelled += got[k] >= 0 ? 1 : 0;
        continue;
      }
      ++s.samples;
      const auto m = static_cast<std::size_t>(truth);
      if (got[k] == truth) {
        ++s.correct;
        last_wrong[m] = -1;
      } else if (got[k] >= 0) {
        ++s.wrong;
        if (last_wrong[m] != got[k]) ++s.swaps;
        last_wrong[m] = got[k];
      }
    }
  }
  return s;
}

}  // namespace kinema::test
