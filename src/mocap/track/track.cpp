#include "kinema/mocap/track/track.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "assignment.hpp"
#include "pieces.hpp"

#include "kinema/mocap/track/runs.hpp"

namespace kinema::mocap {

core::Result<void> TrackOptions::validate() const {
  auto bad = [](std::string_view field, std::string_view rule) {
    return core::invalid_argument(fmt::format("TrackOptions::{} must be {}", field, rule));
  };
  if (max_gap < 1) return bad("max_gap", "at least 1 frame");
  if (min_length < 1) return bad("min_length", "at least 1 frame");
  if (min_trajectory < 1) return bad("min_trajectory", "at least 1 sample");
  if (!(measurement_noise_m > 0.0) || !std::isfinite(measurement_noise_m))
    return bad("measurement_noise_m", "positive and finite");
  if (!(gate_sigmas > 0.0) || !std::isfinite(gate_sigmas))
    return bad("gate_sigmas", "positive and finite");
  if (!(speed_gate_fraction >= 0.0) || !std::isfinite(speed_gate_fraction))
    return bad("speed_gate_fraction", "non-negative and finite");
  if (!(min_gate_m > 0.0) || !std::isfinite(min_gate_m))
    return bad("min_gate_m", "positive and finite");
  if (!(max_gate_m >= min_gate_m) || !std::isfinite(max_gate_m))
    return bad("max_gate_m", "finite and at least min_gate_m");
  if (!(neighbour_fraction > 0.0 && neighbour_fraction <= 0.5))
    return bad("neighbour_fraction", "in (0, 0.5]");
  return core::ok();
}

namespace {

constexpr std::int32_t kNone = -1;

// One live trajectory: an isotropic Kalman filter (one 3 × 3 covariance over position, velocity
// and acceleration shared by the three axes, since they have the same model and noise).
struct Live {
  std::int32_t fragment = kNone;
  math::Vec3 pos = math::Vec3::Zero();
  math::Vec3 vel = math::Vec3::Zero();
  math::Vec3 acc = math::Vec3::Zero();
  std::array<double, 9> cov{};  // row-major over (p, v, a)
  double q = 0.0;               // process noise (m²/s⁴ of acceleration per frame)
  std::uint32_t samples = 0;
  std::uint32_t missing = 0;
  math::Vec3 predicted = math::Vec3::Zero();
  double innovation_var = 0.0;  // per axis, m²
  double gate = 0.0;
};

struct Edge {
  std::uint32_t trajectory = 0;
  std::uint32_t point = 0;
  double cost = 0.0;
};

struct Fragment {
  std::size_t first = 0;
  std::size_t last = 0;
  std::size_t samples = 0;
};

}  // namespace

struct TrackScratch::Impl {
  std::vector<Live> live{};
  std::vector<Live> survivors{};
  std::vector<math::Vec3> points{};
  std::vector<std::size_t> point_source{};
  std::vector<Edge> edges{};
  std::vector<std::uint32_t> parent{};
  std::vector<std::int32_t> assigned_point{};       // per live trajectory
  std::vector<std::int32_t> assigned_trajectory{};  // per point
  std::vector<std::uint32_t> component_of{};
  std::vector<std::uint32_t> members{};
  std::vector<std::size_t> member_start{};
  std::vector<double> cost{};
  std::vector<std::size_t> column_of_row{};
  std::vector<std::int32_t> local_index{};
  detail::AssignmentBuffers assignment{};

  void reserve(std::size_t n) {
    live.reserve(4 * n);
    survivors.reserve(4 * n);
    points.reserve(n);
    point_source.reserve(n);
    edges.reserve(8 * n);
  }
};

TrackScratch::TrackScratch() : impl_(std::make_unique<Impl>()) {}
TrackScratch::~TrackScratch() = default;
TrackScratch::TrackScratch(TrackScratch&&) noexcept = default;
TrackScratch& TrackScratch::operator=(TrackScratch&&) noexcept = default;

TrackScratch make_track_scratch(std::size_t points_per_frame) {
  TrackScratch s;
  s.impl().reserve(points_per_frame);
  return s;
}

namespace {

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

struct Filter {
  double dt = 0.0;
  bool acceleration = false;
  double r2 = 0.0;  // measurement variance

  void predict(Live& t) const {
    const bool coasting = t.missing > 0;
    if (coasting) {
      // An unseen marker's velocity is stale: damp it rather than extrapolate far.
      t.vel *= 0.7;
      t.acc.setZero();
    }
    const double h2 = 0.5 * dt * dt;
    t.pos += t.vel * dt + t.acc * h2;
    t.vel += t.acc * dt;
    // F = [1 dt h2; 0 1 dt; 0 0 1] (constant acceleration) or without its acceleration terms.
    const double f01 = dt;
    const double f02 = acceleration ? h2 : 0.0;
    const double f12 = acceleration ? dt : 0.0;
    const double f22 = acceleration ? 1.0 : 0.0;
    const std::array<double, 9>& p = t.cov;
    // FP
    std::array<double, 9> fp{};
    for (int j = 0; j < 3; ++j) {
      fp[0 * 3 + j] = p[0 * 3 + j] + f01 * p[1 * 3 + j] + f02 * p[2 * 3 + j];
      fp[1 * 3 + j] = p[1 * 3 + j] + f12 * p[2 * 3 + j];
      fp[2 * 3 + j] = f22 * p[2 * 3 + j];
    }
    // FPFᵀ + q G Gᵀ, G = (h2, dt, 1) (or (h2, dt, 0)).
    const std::array<double, 3> g{h2, dt, acceleration ? 1.0 : 0.0};
    std::array<double, 9> out{};
    for (int i = 0; i < 3; ++i) {
      out[i * 3 + 0] = fp[i * 3 + 0] + f01 * fp[i * 3 + 1] + f02 * fp[i * 3 + 2];
      out[i * 3 + 1] = fp[i * 3 + 1] + f12 * fp[i * 3 + 2];
      out[i * 3 + 2] = f22 * fp[i * 3 + 2];
      for (int j = 0; j < 3; ++j)
        out[i * 3 + j] += t.q * g[static_cast<std::size_t>(i)] * g[static_cast<std::size_t>(j)];
    }
    t.cov = out;
    t.predicted = t.pos;
    t.innovation_var = t.cov[0] + r2;
  }

  void update(Live& t, const math::Vec3& z, double q_min, double q_max) const {
    const math::Vec3 nu = z - t.pos;
    const double s = t.cov[0] + r2;
    const std::array<double, 3> k{t.cov[0] / s, t.cov[3] / s, t.cov[6] / s};
    t.pos += k[0] * nu;
    t.vel += k[1] * nu;
    if (acceleration) t.acc += k[2] * nu;
    const std::array<double, 3> row0{t.cov[0], t.cov[1], t.cov[2]};
    for (std::size_t i = 0; i < 3; ++i)
      for (std::size_t j = 0; j < 3; ++j) t.cov[i * 3 + j] -= k[i] * row0[j];
    // Covariance matching: nudge the process noise so that the innovations' spread matches
    // the filter's own prediction of it (a slow geometric step; bounded).
    if (t.samples >= 3) {
      const double ratio = std::clamp(nu.squaredNorm() / (3.0 * s), 0.1, 10.0);
      t.q = std::clamp(t.q * std::pow(ratio, 0.5), q_min, q_max);
    }
    t.missing = 0;
    ++t.samples;
  }
};

}  // namespace

core::Result<TrackResult> track_markers(const MarkerTrajectories& points,
                                        const TrackOptions& options, TrackScratch& scratch) {
  if (auto ok = options.validate(); !ok) return ok.error();
  if (auto ok = points.validate(); !ok) return ok.error();
  TrackScratch::Impl& s = scratch.impl();
  const std::size_t frames = points.frame_count();
  const std::size_t slots = points.markers.size();
  s.reserve(slots);
  s.live.clear();

  const double dt = 1.0 / points.frame_rate;
  const Filter filter{dt, options.model == MotionModel::kConstantAcceleration,
                      options.measurement_noise_m * options.measurement_noise_m};
  // Process noise bounds and a take-wide estimate that new trajectories start from.
  // (A low floor lets a filter grow so smooth in a quiet stretch that it lags the next burst.)
  const double q_min = options.model == MotionModel::kConstantAcceleration ? 1e5 : 1e3;
  const double q_max = options.model == MotionModel::kConstantAcceleration ? 1e10 : 1e7;
  double q_take = options.model == MotionModel::kConstantAcceleration ? 1e6 : 1e4;
  double q_sum = 0.0;
  std::size_t q_count = 0;
  constexpr double kInitialSpeed = 1.0;   // m/s, a birth's velocity uncertainty
  constexpr double kInitialAccel = 20.0;  // m/s²

  TrackResult result;
  result.frames = frames;
  std::vector<std::int32_t> owner(points.positions.size(), kNone);
  std::vector<Fragment> fragments;
  fragments.reserve(slots * 4);

  for (std::size_t f = 0; f < frames; ++f) {
    s.points.clear();
    s.point_source.clear();
    for (std::size_t k = 0; k < slots; ++k) {
      const math::Vec3& p = points.positions[f * slots + k];
      if (!is_valid_sample(p)) continue;
      s.points.push_back(p);
      s.point_source.push_back(f * slots + k);
    }
    result.points += s.points.size();
    const std::size_t T = s.live.size();
    const std::size_t P = s.points.size();
    for (Live& t : s.live) filter.predict(t);
    // Gates: the innovation's spread plus a share of the speed, capped by the nearest neighbour.
    for (std::size_t i = 0; i < T; ++i) {
      Live& t = s.live[i];
      double nearest2 = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < T; ++j)
        // Other markers: trajectories seen last frame and past the ghost length (a tentative
        // one beside a marker would shrink the marker's gate and break it).
        if (j != i && s.live[j].missing == 0 && s.live[j].samples >= options.min_length)
          nearest2 = std::min(nearest2, (s.live[j].predicted - t.predicted).squaredNorm());
      double gate = options.gate_sigmas * std::sqrt(t.innovation_var) +
                    options.speed_gate_fraction * t.vel.norm() * dt;
      gate = std::clamp(gate, options.min_gate_m, options.max_gate_m);
      if (std::isfinite(nearest2))
        gate = std::min(gate, options.neighbour_fraction * std::sqrt(nearest2));
      t.gate = gate;
    }
    s.edges.clear();
    for (std::size_t i = 0; i < T; ++i) {
      const Live& t = s.live[i];
      const double g2 = t.gate * t.gate;
      for (std::size_t j = 0; j < P; ++j) {
        const double d2 = (s.points[j] - t.predicted).squaredNorm();
        if (d2 < g2)
          s.edges.push_back(
              {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), d2 / g2});
      }
    }
    s.assigned_point.assign(T, kNone);
    s.assigned_trajectory.assign(P, kNone);
    // Connected components of the gated pairs; each solved on its own.
    const std::size_t nodes = T + P;
    s.parent.resize(nodes);
    for (std::size_t n = 0; n < nodes; ++n) s.parent[n] = static_cast<std::uint32_t>(n);
    for (const Edge& e : s.edges) {
      const std::uint32_t a = find_root(s.parent, e.trajectory);
      const std::uint32_t b = find_root(s.parent, static_cast<std::uint32_t>(T + e.point));
      if (a != b) s.parent[a] = b;
    }
    // Degree-one pairs (the common case) directly; the rest by Kuhn–Munkres per component.
    s.component_of.assign(nodes, 0);
    for (const Edge& e : s.edges) ++s.component_of[find_root(s.parent, e.trajectory)];
    bool any_shared = false;
    for (const Edge& e : s.edges) {
      if (s.component_of[find_root(s.parent, e.trajectory)] == 1) {
        s.assigned_point[e.trajectory] = static_cast<std::int32_t>(e.point);
        s.assigned_trajectory[e.point] = static_cast<std::int32_t>(e.trajectory);
      } else {
        any_shared = true;
      }
    }
    if (any_shared) {
      // Gather members of each multi-edge component.
      s.local_index.assign(nodes, kNone);
      s.member_start.clear();
      s.members.clear();
      for (std::size_t root = 0; root < nodes; ++root) {
        if (find_root(s.parent, static_cast<std::uint32_t>(root)) != root ||
            s.component_of[root] <= 1)
          continue;
        s.members.clear();
        for (std::size_t n = 0; n < nodes; ++n)
          if (find_root(s.parent, static_cast<std::uint32_t>(n)) == root)
            s.members.push_back(static_cast<std::uint32_t>(n));
        std::size_t nt = 0;
        std::size_t np = 0;
        for (std::uint32_t n : s.members) {
          if (n < T)
            s.local_index[n] = static_cast<std::int32_t>(nt++);
          else
            s.local_index[n] = static_cast<std::int32_t>(np++);
        }
        const std::size_t N = nt + np;
        constexpr double kForbidden = 1e6;
        constexpr double kMiss = 0.5;
        s.cost.assign(N * N, kForbidden);
        for (std::size_t i = 0; i < nt; ++i) s.cost[i * N + np + i] = kMiss;
        for (std::size_t j = 0; j < np; ++j) {
          s.cost[(nt + j) * N + j] = kMiss;
          for (std::size_t i = 0; i < nt; ++i) s.cost[(nt + j) * N + np + i] = 0.0;
        }
        std::vector<std::uint32_t>& ids = s.members;
        for (const Edge& e : s.edges) {
          if (find_root(s.parent, e.trajectory) != root) continue;
          const auto i = static_cast<std::size_t>(s.local_index[e.trajectory]);
          const auto j = static_cast<std::size_t>(s.local_index[T + e.point]);
          s.cost[i * N + j] = e.cost;
        }
        s.column_of_row.resize(N);
        detail::solve_assignment(s.cost, N, s.column_of_row, s.assignment);
        // Map back: the k-th trajectory / point of the component in member order.
        std::size_t ti = 0;
        for (std::uint32_t n : ids) {
          if (n >= T) continue;
          const std::size_t col = s.column_of_row[ti++];
          if (col >= np) continue;
          if (s.cost[(ti - 1) * N + col] >= kForbidden) continue;
          // The col-th point of the component.
          std::size_t pj = 0;
          for (std::uint32_t m : ids) {
            if (m < T) continue;
            if (pj++ == col) {
              s.assigned_point[n] = static_cast<std::int32_t>(m - T);
              s.assigned_trajectory[m - T] = static_cast<std::int32_t>(n);
              break;
            }
          }
        }
      }
    }
    // Updates, coasting, deaths.
    s.survivors.clear();
    for (std::size_t i = 0; i < T; ++i) {
      Live& t = s.live[i];
      const std::int32_t j = s.assigned_point[i];
      if (j >= 0) {
        filter.update(t, s.points[static_cast<std::size_t>(j)], q_min, q_max);
        owner[s.point_source[static_cast<std::size_t>(j)]] = t.fragment;
        Fragment& fr = fragments[static_cast<std::size_t>(t.fragment)];
        fr.last = f;
        ++fr.samples;
        s.survivors.push_back(t);
        continue;
      }
      ++t.missing;
      // A tentative trajectory (still shorter than a ghost's limit) dies at its first miss.
      const bool tentative = t.samples < options.min_length;
      if (tentative || t.missing > options.max_gap) {
        if (!tentative) {
          ++result.deaths;
          q_sum += t.q;
          ++q_count;
          q_take = q_sum / static_cast<double>(q_count);
        }
        continue;
      }
      s.survivors.push_back(t);
    }
    for (std::size_t j = 0; j < P; ++j) {
      if (s.assigned_trajectory[j] >= 0) continue;
      Live t;
      t.fragment = static_cast<std::int32_t>(fragments.size());
      fragments.push_back({f, f, 1});
      owner[s.point_source[j]] = t.fragment;
      t.pos = s.points[j];
      t.cov = {filter.r2,
               0.0,
               0.0,
               0.0,
               kInitialSpeed * kInitialSpeed,
               0.0,
               0.0,
               0.0,
               filter.acceleration ? kInitialAccel * kInitialAccel : 0.0};
      t.q = q_take;
      t.samples = 1;
      s.survivors.push_back(t);
      ++result.births;
    }
    std::swap(s.live, s.survivors);
  }

  // Pieces: each kept fragment's runs, samples contiguous in frame order.
  std::vector<std::int32_t> kept_index(fragments.size(), kNone);
  std::vector<std::size_t> fragment_offset;
  std::vector<std::size_t> fragment_samples;  // per kept fragment
  std::size_t total = 0;
  for (std::size_t i = 0; i < fragments.size(); ++i) {
    if (fragments[i].samples < std::min(options.min_length, options.min_trajectory)) {
      ++result.ghost_trajectories;
      continue;
    }
    kept_index[i] = static_cast<std::int32_t>(fragment_offset.size());
    fragment_samples.push_back(fragments[i].samples);
    fragment_offset.push_back(total);
    total += fragments[i].samples;
  }
  detail::PieceSet set;
  set.frames = frames;
  set.positions.resize(total);
  set.sources.resize(total);
  std::vector<std::size_t> sample_frame(total);
  {
    std::vector<std::size_t> fill = fragment_offset;
    for (std::size_t idx = 0; idx < owner.size(); ++idx) {
      if (owner[idx] < 0) continue;
      const std::int32_t k = kept_index[static_cast<std::size_t>(owner[idx])];
      if (k < 0) continue;
      const std::size_t at = fill[static_cast<std::size_t>(k)]++;
      set.positions[at] = points.positions[idx];
      set.sources[at] = idx;
      sample_frame[at] = idx / slots;
    }
    for (std::size_t k = 0; k < fragment_offset.size(); ++k) {
      const std::size_t begin = fragment_offset[k];
      const std::size_t end = fill[k];
      std::size_t run = begin;
      for (std::size_t at = begin + 1; at <= end; ++at) {
        if (at < end && sample_frame[at] == sample_frame[at - 1] + 1) continue;
        detail::Piece p;
        p.first = sample_frame[run];
        p.end = sample_frame[at - 1] + 1;
        p.offset = run;
        p.group = static_cast<std::int32_t>(k);
        set.pieces.push_back(p);
        run = at;
      }
    }
  }
  result.pieces = set.pieces.size();

  // Identities: each fragment its own, or re-identified by cluster geometry. Fragments shorter
  // than min_length (kept only when min_trajectory allows them, for a labeller to judge) keep
  // their own identity: re-identification never joins them.
  std::vector<detail::Piece> short_pieces;
  if (options.min_trajectory < options.min_length) {
    std::vector<detail::Piece> long_pieces;
    for (const detail::Piece& p : set.pieces) {
      const std::size_t samples = fragment_samples[static_cast<std::size_t>(p.group)];
      (samples < options.min_length ? short_pieces : long_pieces).push_back(p);
    }
    set.pieces = std::move(long_pieces);
  }
  std::size_t labels = 0;
  if (!options.reidentify) {
    set.pieces.insert(set.pieces.end(), short_pieces.begin(), short_pieces.end());
    for (detail::Piece& p : set.pieces) p.label = p.group;
    labels = fragment_offset.size();
  } else {
    // Seed: the pieces seen at the frame where most are seen together; then identities are
    // carried along pieces and across gaps by the rigid partners (label_online).
    std::vector<std::size_t> count(frames, 0);
    for (const detail::Piece& p : set.pieces)
      for (std::size_t f = p.first; f < p.end; ++f) ++count[f];
    if (!count.empty()) {
      const auto frame =
          static_cast<std::size_t>(std::max_element(count.begin(), count.end()) - count.begin());
      for (detail::Piece& p : set.pieces)
        if (p.first <= frame && frame < p.end) p.label = static_cast<std::int32_t>(labels++);
      detail::OnlineOptions online;
      online.create_labels = true;
      online.max_gap = options.max_gap;
      std::size_t splits = 0;
      labels = detail::label_online(set, labels, frame, {}, online, &splits);
      result.swaps_repaired = splits;
    }
    set.pieces.insert(set.pieces.end(), short_pieces.begin(), short_pieces.end());
    // Whatever is left: its own trajectory per fragment.
    std::vector<std::int32_t> label_of_group(fragment_offset.size(), kNone);
    for (detail::Piece& p : set.pieces) {
      if (p.label >= 0) continue;
      auto& g = label_of_group[static_cast<std::size_t>(p.group)];
      if (g < 0) g = static_cast<std::int32_t>(labels++);
      p.label = g;
    }
  }
  // Columns in order of first appearance.
  std::vector<std::size_t> first_seen(labels, frames);
  std::vector<std::size_t> piece_count(labels, 0);
  std::vector<std::size_t> sample_count(labels, 0);
  for (const detail::Piece& p : set.pieces) {
    const auto l = static_cast<std::size_t>(p.label);
    first_seen[l] = std::min(first_seen[l], p.first);
    ++piece_count[l];
    sample_count[l] += p.size();
  }
  // Identities too short to be a marker are ghosts: not reported.
  for (std::size_t l = 0; l < labels; ++l) {
    if (piece_count[l] > 0 && sample_count[l] < options.min_trajectory) {
      piece_count[l] = 0;
      ++result.ghost_trajectories;
    }
  }
  std::vector<std::size_t> order(labels);
  for (std::size_t l = 0; l < labels; ++l) order[l] = l;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return first_seen[a] < first_seen[b]; });
  std::vector<std::size_t> column_of(labels, 0);
  std::vector<std::string> names;
  for (std::size_t l : order) {
    if (piece_count[l] == 0) continue;
    column_of[l] = names.size();
    names.push_back(fmt::format("T{}", names.size() + 1));
    result.reidentified += piece_count[l] - 1;
  }
  MarkerTrajectories out = make_trajectories(names, frames, points.frame_rate);
  out.times = points.times;
  std::size_t reported = 0;
  for (const detail::Piece& p : set.pieces) {
    if (piece_count[static_cast<std::size_t>(p.label)] == 0) continue;
    const std::size_t c = column_of[static_cast<std::size_t>(p.label)];
    for (std::size_t f = p.first; f < p.end; ++f) out.at(f, c) = set.at(p, f);
    reported += p.size();
  }
  result.unlabelled_points = result.points - reported;
  result.trajectories = std::move(out);
  return result;
}

core::Result<TrackResult> track_markers(const MarkerTrajectories& points,
                                        const TrackOptions& options) {
  TrackScratch scratch = make_track_scratch(points.markers.size());
  return track_markers(points, options, scratch);
}

}  // namespace kinema::mocap
