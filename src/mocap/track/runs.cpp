#include "kinema/mocap/track/runs.hpp"

#include <cmath>

#include "kinema/core/assert.hpp"

namespace kinema::mocap {

bool is_valid_sample(const math::Vec3& p) noexcept {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

namespace {
void check(const MarkerTrajectories& t, std::size_t marker) {
  KINEMA_ASSERT(marker < t.markers.size(), "marker index out of range");
  KINEMA_ASSERT(t.positions.size() == t.frame_count() * t.markers.size(),
                "positions must hold frames x markers entries");
}
}  // namespace

std::vector<FrameRange> valid_runs(const MarkerTrajectories& trajectories, std::size_t marker) {
  check(trajectories, marker);
  std::vector<FrameRange> runs;
  const std::size_t frames = trajectories.frame_count();
  std::size_t f = 0;
  while (f < frames) {
    while (f < frames && !is_valid_sample(trajectories.at(f, marker))) ++f;
    if (f == frames) break;
    const std::size_t first = f;
    while (f < frames && is_valid_sample(trajectories.at(f, marker))) ++f;
    runs.push_back({first, f});
  }
  return runs;
}

std::vector<Gap> gaps_of(const MarkerTrajectories& trajectories, std::size_t marker) {
  const std::vector<FrameRange> runs = valid_runs(trajectories, marker);
  const std::size_t frames = trajectories.frame_count();
  std::vector<Gap> gaps;
  if (frames == 0) return gaps;
  if (runs.empty()) {
    gaps.push_back({{0, frames}, true, true});
    return gaps;
  }
  if (runs.front().first > 0) gaps.push_back({{0, runs.front().first}, true, false});
  for (std::size_t i = 1; i < runs.size(); ++i)
    gaps.push_back({{runs[i - 1].end, runs[i].first}, false, false});
  if (runs.back().end < frames) gaps.push_back({{runs.back().end, frames}, false, true});
  return gaps;
}

std::size_t valid_sample_count(const MarkerTrajectories& trajectories, std::size_t marker) {
  check(trajectories, marker);
  std::size_t n = 0;
  for (std::size_t f = 0; f < trajectories.frame_count(); ++f)
    n += is_valid_sample(trajectories.at(f, marker)) ? 1 : 0;
  return n;
}

}  // namespace kinema::mocap
