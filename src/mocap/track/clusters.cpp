#include "kinema/mocap/track/clusters.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "kinema/mocap/track/runs.hpp"

namespace kinema::mocap {

core::Result<void> RigidClusterOptions::validate() const {
  auto bad = [](std::string_view field, std::string_view rule) {
    return core::invalid_argument(fmt::format("RigidClusterOptions::{} must be {}", field, rule));
  };
  if (!(max_spread_m > 0.0) || !std::isfinite(max_spread_m))
    return bad("max_spread_m", "positive and finite");
  if (min_common < 2) return bad("min_common", "at least 2 frames");
  if (min_samples < 1) return bad("min_samples", "at least 1 sample");
  if (max_frames < 1) return bad("max_frames", "at least 1 frame");
  return core::ok();
}

core::Result<RigidClusters> rigid_clusters(const MarkerTrajectories& trajectories,
                                           const RigidClusterOptions& options) {
  if (auto ok = options.validate(); !ok) return ok.error();
  if (auto ok = trajectories.validate(); !ok) return ok.error();
  const std::size_t frames = trajectories.frame_count();
  const std::size_t columns = trajectories.markers.size();
  // The markers considered (enough samples), by their column.
  std::vector<std::size_t> column_of;
  for (std::size_t c = 0; c < columns; ++c)
    if (valid_sample_count(trajectories, c) >= options.min_samples) column_of.push_back(c);
  const std::size_t m = column_of.size();
  RigidClusters out;
  if (m < 2 || frames == 0) return out;

  // Σ d, Σ d², count per pair over the sampled frames.
  std::vector<double> sum(m * m, 0.0), sum2(m * m, 0.0);
  std::vector<std::size_t> count(m * m, 0);
  const std::size_t step = std::max<std::size_t>(1, frames / options.max_frames);
  std::vector<std::size_t> seen;
  for (std::size_t f = 0; f < frames; f += step) {
    ++out.frames_sampled;
    seen.clear();
    for (std::size_t i = 0; i < m; ++i)
      if (is_valid_sample(trajectories.at(f, column_of[i]))) seen.push_back(i);
    for (std::size_t x = 0; x < seen.size(); ++x) {
      const math::Vec3& p = trajectories.at(f, column_of[seen[x]]);
      for (std::size_t y = x + 1; y < seen.size(); ++y) {
        const double d = (p - trajectories.at(f, column_of[seen[y]])).norm();
        const std::size_t k = seen[x] * m + seen[y];
        sum[k] += d;
        sum2[k] += d * d;
        ++count[k];
      }
    }
  }
  constexpr double kNotRigid = std::numeric_limits<double>::infinity();
  std::vector<double> spread(m * m, kNotRigid);  // symmetric; rigid pairs only
  std::vector<std::size_t> rigid_index;          // i * m + j (i < j), by increasing spread
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t j = i + 1; j < m; ++j) {
      const std::size_t k = i * m + j;
      if (count[k] < options.min_common) continue;
      const double n = static_cast<double>(count[k]);
      const double mean = sum[k] / n;
      const double s = std::sqrt(std::max(0.0, sum2[k] / n - mean * mean));
      if (!(s <= options.max_spread_m)) continue;
      spread[k] = spread[j * m + i] = s;
      rigid_index.push_back(k);
      out.pairs.push_back({column_of[i], column_of[j], mean, s, count[k]});
    }
  }
  std::sort(rigid_index.begin(), rigid_index.end(),
            [&](std::size_t x, std::size_t y) { return spread[x] < spread[y]; });

  // Complete linkage: clusters as member lists, merged along the rigid pairs by spread.
  std::vector<std::size_t> cluster_of(m);
  std::iota(cluster_of.begin(), cluster_of.end(), 0);
  std::vector<std::vector<std::size_t>> members(m);
  for (std::size_t i = 0; i < m; ++i) members[i] = {i};
  for (const std::size_t k : rigid_index) {
    const std::size_t ca = cluster_of[k / m];
    const std::size_t cb = cluster_of[k % m];
    if (ca == cb) continue;
    bool all_rigid = true;
    for (const std::size_t x : members[ca])
      for (const std::size_t y : members[cb])
        all_rigid = all_rigid && spread[x * m + y] < kNotRigid;
    if (!all_rigid) continue;
    for (const std::size_t y : members[cb]) cluster_of[y] = ca;
    members[ca].insert(members[ca].end(), members[cb].begin(), members[cb].end());
    members[cb].clear();
  }
  for (std::vector<std::size_t>& group : members) {
    if (group.size() < 2) continue;
    std::sort(group.begin(), group.end());
    RigidCluster c;
    for (const std::size_t i : group) c.markers.push_back(column_of[i]);
    for (const RigidPair& p : out.pairs)
      if (std::binary_search(c.markers.begin(), c.markers.end(), p.a) &&
          std::binary_search(c.markers.begin(), c.markers.end(), p.b))
        c.pairs.push_back(p);
    out.clusters.push_back(std::move(c));
  }
  std::sort(
      out.clusters.begin(), out.clusters.end(),
      [](const RigidCluster& x, const RigidCluster& y) { return x.markers[0] < y.markers[0]; });
  return out;
}

}  // namespace kinema::mocap
