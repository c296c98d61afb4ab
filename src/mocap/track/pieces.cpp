#include "pieces.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <span>

#include "kinema/math/rigid_transform.hpp"

namespace kinema::mocap::detail {
namespace {

constexpr std::int32_t kNone = -1;

// The rigid structure of the labels as the current labelling shows it.
struct Model {
  std::size_t labels = 0;
  std::vector<std::int32_t> holder{};  // frames × labels: the piece holding a label at a frame
  std::vector<std::vector<std::uint32_t>> partners{};
  std::vector<double> pair_distance{};  // labels × labels: median distance
  std::vector<double> pair_spread{};    // labels × labels: 90th percentile of |d − median|
  // Per label: its position and its partners' at a reference frame (NaN where not seen), and
  // the 3-D tolerance of the rigid prediction they give (0: none).
  std::vector<std::array<math::Vec3, 9>> reference{};
  std::vector<double> tolerance_3d{};
};

void fill_holders(const PieceSet& set, Model& m) {
  m.holder.assign(set.frames * m.labels, kNone);
  for (std::size_t i = 0; i < set.pieces.size(); ++i) {
    const Piece& p = set.pieces[i];
    if (p.label < 0) continue;
    for (std::size_t f = p.first; f < p.end; ++f)
      m.holder[f * m.labels + static_cast<std::size_t>(p.label)] = static_cast<std::int32_t>(i);
  }
}

const math::Vec3* label_position(const PieceSet& set, const Model& m, std::size_t frame,
                                 std::size_t label) {
  const std::int32_t h = m.holder[frame * m.labels + label];
  return h < 0 ? nullptr : &set.at(set.pieces[static_cast<std::size_t>(h)], frame);
}

double median_of(std::span<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

struct Residual {
  double error = 0.0;  // RMS of the partners' distance deviations, each in units of its spread
  bool supported = false;
};

// How far `x` at `frame` lies from where label a's partners put it: the RMS over the partners
// seen at that frame of (distance − the pair's usual distance) / the pair's spread. Unsupported
// with fewer than two partners seen, or when piece `exclude` itself holds one of them.
// Where a rigid fit of label a's partners (reference frame → `frame`) puts the label, or nullopt
// with fewer than three of them seen there, or a degenerate or loose fit.
std::optional<math::Vec3> rigid_prediction(const PieceSet& set, const Model& m, std::size_t a,
                                           std::size_t frame) {
  const auto& ref = m.reference[a];
  if (!ref[0].allFinite()) return std::nullopt;
  std::array<math::Vec3, 8> from{};
  std::array<math::Vec3, 8> to{};
  std::size_t n = 0;
  for (std::size_t k = 0; k < m.partners[a].size() && n < from.size(); ++k) {
    const std::uint32_t b = m.partners[a][k];
    if (m.pair_spread[a * m.labels + b] > 0.005) continue;  // only tight partners fit rigidly
    const std::int32_t h = m.holder[frame * m.labels + b];
    if (h < 0 || !ref[1 + k].allFinite()) continue;
    from[n] = ref[1 + k];
    to[n] = set.at(set.pieces[static_cast<std::size_t>(h)], frame);
    ++n;
  }
  if (n < 3) return std::nullopt;
  const math::RigidFit fit =
      math::fit_rigid_transform(std::span(from.data(), n), std::span(to.data(), n));
  if (fit.degenerate || fit.rms_m > 0.005) return std::nullopt;
  return fit.b_from_a.apply(ref[0]);
}

Residual residual(const PieceSet& set, const Model& m, std::size_t a, std::size_t frame,
                  const math::Vec3& x, std::int32_t exclude, double spread_floor,
                  double accept = 0.0) {
  std::array<double, 16> deviations{};
  std::size_t n = 0;
  for (std::uint32_t b : m.partners[a]) {
    const std::int32_t h = m.holder[frame * m.labels + b];
    if (h == exclude) return {};
    if (h < 0 || n == deviations.size()) continue;
    const math::Vec3& now = set.at(set.pieces[static_cast<std::size_t>(h)], frame);
    deviations[n++] = std::abs((x - now).norm() - m.pair_distance[a * m.labels + b]) /
                      std::max(m.pair_spread[a * m.labels + b], spread_floor);
  }
  if (n < 2) return {};
  // The median partner (the upper one of an even count): a sample off its place is off for
  // all its partners, a partner that bends or is mislabelled at this frame sways only itself.
  const auto mid = deviations.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(deviations.begin(), mid, deviations.begin() + static_cast<std::ptrdiff_t>(n));
  double error = *mid;
  // Distances miss a displacement across the partners' directions; a rigid fit sees it.
  if (accept > 0.0 && m.tolerance_3d[a] > 0.0) {
    if (const auto p = rigid_prediction(set, m, a, frame))
      error = std::max(error, accept * (x - *p).norm() / m.tolerance_3d[a]);
  }
  return {error, true};
}

// Partners (the labels whose distance to a label spreads least) from the current labelling.
void learn(const PieceSet& set, Model& m, const GeometryOptions& o) {
  const std::size_t L = m.labels;
  fill_holders(set, m);
  const std::size_t stride = std::max<std::size_t>(1, set.frames / 400);
  std::vector<std::vector<double>> distances(L * L);
  for (std::size_t f = 0; f < set.frames; f += stride) {
    for (std::size_t a = 0; a < L; ++a) {
      const math::Vec3* pa = label_position(set, m, f, a);
      if (pa == nullptr) continue;
      for (std::size_t b = a + 1; b < L; ++b) {
        const math::Vec3* pb = label_position(set, m, f, b);
        if (pb != nullptr) distances[a * L + b].push_back((*pa - *pb).norm());
      }
    }
  }
  const std::size_t sampled = (set.frames + stride - 1) / stride;
  m.pair_distance.assign(L * L, 0.0);
  std::vector<double> spread(L * L, std::numeric_limits<double>::infinity());
  std::vector<double> deviation;
  for (std::size_t a = 0; a < L; ++a) {
    for (std::size_t b = a + 1; b < L; ++b) {
      auto& d = distances[a * L + b];
      // A pair seen together only briefly (a still moment) would look rigid: judge it over a
      // fair share of the take.
      if (d.size() < std::max(o.min_common, sampled / 4)) continue;
      const double med = median_of(d);
      deviation.clear();
      for (double v : d) deviation.push_back(std::abs(v - med));
      // The 90th percentile of the deviations: a pair still for half the take but moving in
      // the rest is not rigid (a median would call it so); a few mislabelled frames are ignored.
      auto at = deviation.begin() + static_cast<std::ptrdiff_t>((deviation.size() * 9) / 10);
      std::nth_element(deviation.begin(), at, deviation.end());
      const double s = *at;
      m.pair_distance[a * L + b] = m.pair_distance[b * L + a] = med;
      spread[a * L + b] = spread[b * L + a] = s;
    }
  }
  m.pair_spread = spread;
  m.partners.assign(L, {});
  for (std::size_t a = 0; a < L; ++a) {
    std::vector<std::uint32_t> candidates;
    for (std::size_t b = 0; b < L; ++b)
      if (b != a && spread[a * L + b] <= o.max_partner_spread_m)
        candidates.push_back(static_cast<std::uint32_t>(b));
    std::sort(candidates.begin(), candidates.end(), [&](std::uint32_t x, std::uint32_t y) {
      return spread[a * L + x] < spread[a * L + y];
    });
    if (candidates.size() > std::min<std::size_t>(o.max_partners, 8))
      candidates.resize(std::min<std::size_t>(o.max_partners, 8));
    m.partners[a] = candidates;
  }
  // Reference frames: where a label and most of its partners are seen.
  m.reference.assign(L, {});
  m.tolerance_3d.assign(L, 0.0);
  const math::Vec3 nan = math::Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  std::vector<double> errors;
  for (std::size_t a = 0; a < L; ++a) {
    m.reference[a].fill(nan);
    std::size_t best = set.frames;
    std::size_t best_count = 0;
    for (std::size_t f = 0; f < set.frames; f += stride) {
      if (label_position(set, m, f, a) == nullptr) continue;
      std::size_t count = 0;
      for (std::uint32_t b : m.partners[a]) count += label_position(set, m, f, b) != nullptr;
      if (best == set.frames || count > best_count) {
        best = f;
        best_count = count;
      }
    }
    if (best == set.frames || best_count < 3) continue;
    m.reference[a][0] = *label_position(set, m, best, a);
    for (std::size_t k = 0; k < m.partners[a].size(); ++k)
      if (const math::Vec3* p = label_position(set, m, best, m.partners[a][k]))
        m.reference[a][1 + k] = *p;
    errors.clear();
    for (std::size_t f = 0; f < set.frames; f += stride) {
      const math::Vec3* x = label_position(set, m, f, a);
      if (x == nullptr) continue;
      if (const auto p = rigid_prediction(set, m, a, f)) errors.push_back((*x - *p).norm());
    }
    if (errors.size() >= 10)
      m.tolerance_3d[a] = std::clamp(o.tolerance_3d_factor * median_of(errors),
                                     o.tolerance_3d_floor_m, o.tolerance_3d_ceiling_m);
  }
}

// Splits labelled pieces where their samples leave the label's prediction.
std::size_t split_inconsistent(PieceSet& set, Model& m, const GeometryOptions& o) {
  std::size_t splits = 0;
  const std::size_t count = set.pieces.size();
  std::vector<char> bad;
  for (std::size_t i = 0; i < count; ++i) {
    const Piece p = set.pieces[i];
    if (p.label < 0) continue;
    const auto a = static_cast<std::size_t>(p.label);
    bad.assign(p.size(), 0);
    std::size_t bad_count = 0;
    for (std::size_t f = p.first; f < p.end; ++f) {
      const Residual r = residual(set, m, a, f, set.at(p, f), static_cast<std::int32_t>(i),
                                  o.spread_floor_m, o.accept_threshold);
      if (r.supported && r.error > o.split_threshold) {
        bad[f - p.first] = 1;
        ++bad_count;
      }
    }
    if (std::getenv("KDEBUG4")) {
      static std::vector<double> all;
      static int calls = 0;
      for (std::size_t f = p.first; f < p.end; ++f) {
        auto r =
            residual(set, m, a, f, set.at(p, f), static_cast<std::int32_t>(i), o.spread_floor_m);
        if (r.supported) all.push_back(r.error);
      }
      if (++calls % 40 == 0) {
        std::sort(all.begin(), all.end());
        std::fprintf(stderr, "residuals n %zu p50 %.2f p99 %.2f p999 %.2f max %.2f\n", all.size(),
                     all[all.size() / 2], all[all.size() * 99 / 100], all[all.size() * 999 / 1000],
                     all.back());
        all.clear();
      }
    }
    if (bad_count == 0) continue;
    // Cut into stretches of equal badness; good stretches keep the label.
    std::size_t start = 0;
    bool first_piece = true;
    for (std::size_t k = 1; k <= p.size(); ++k) {
      if (k < p.size() && bad[k] == bad[start]) continue;
      Piece q = p;
      q.first = p.first + start;
      q.end = p.first + k;
      q.offset = p.offset + start;
      q.label = bad[start] ? kNone : p.label;
      if (first_piece) {
        set.pieces[i] = q;
        first_piece = false;
      } else {
        set.pieces.push_back(q);
        ++splits;
      }
      start = k;
    }
  }
  return splits;
}

struct Candidate {
  double key = 0.0;
  std::uint32_t piece = 0;
  std::int32_t label = kNone;
};

// Every piece's best consistent label, conflicts resolved greedily by cost.
bool assign(PieceSet& set, Model& m, const GeometryOptions& o) {
  const std::size_t L = m.labels;
  std::vector<Candidate> candidates;
  std::vector<double> scores;
  for (std::size_t i = 0; i < set.pieces.size(); ++i) {
    const Piece& p = set.pieces[i];
    const std::size_t samples = std::min(o.sample_frames, p.size());
    bool any_support = false;
    for (std::size_t a = 0; a < L; ++a) {
      scores.clear();
      bool reject = false;
      for (std::size_t k = 0; k < samples && !reject; ++k) {
        const std::size_t f = p.first + (samples == 1 ? 0 : k * (p.size() - 1) / (samples - 1));
        const Residual r = residual(set, m, a, f, set.at(p, f), static_cast<std::int32_t>(i),
                                    o.spread_floor_m, o.accept_threshold);
        if (!r.supported) continue;
        const double s = r.error / o.accept_threshold;
        scores.push_back(s);
        // One sample far off in the first few decides early (most labels are far away).
        if (scores.size() <= 2 && s > 6.0) reject = true;
      }
      if (scores.empty()) continue;
      any_support = true;
      if (reject || scores.size() < std::min<std::size_t>(3, samples)) continue;
      const double cost = median_of(scores);
      // A piece keeps a label it still fits before anything new is handed out (without this the
      // labelling can cycle between rounds).
      const double keep = static_cast<std::int32_t>(a) == p.label ? -2.0 : 0.0;
      if (cost <= 1.0)
        candidates.push_back({keep + cost + 0.5 / std::sqrt(static_cast<double>(p.size())),
                              static_cast<std::uint32_t>(i), static_cast<std::int32_t>(a)});
    }
    if (std::getenv("KDEBUG5") && p.size() >= 100 && p.label < 0) {
      double bestc = 1e9;
      std::size_t bl = 0, sup = 0;
      for (std::size_t a = 0; a < L; ++a) {
        scores.clear();
        for (std::size_t k = 0; k < samples; ++k) {
          const std::size_t f = p.first + (samples == 1 ? 0 : k * (p.size() - 1) / (samples - 1));
          const Residual r =
              residual(set, m, a, f, set.at(p, f), static_cast<std::int32_t>(i), o.spread_floor_m);
          if (r.supported) scores.push_back(r.error);
        }
        if (scores.empty()) continue;
        ++sup;
        double c = median_of(scores);
        if (c < bestc) {
          bestc = c;
          bl = a;
        }
      }
      std::fprintf(
          stderr,
          "piece %zu [%zu,%zu) unlabelled: best label %zu cost %.2f, %zu labels supported\n", i,
          p.first, p.end, bl, bestc, sup);
    }
    if (!any_support && p.label >= 0)
      candidates.push_back({2.0, static_cast<std::uint32_t>(i), p.label});
  }
  std::sort(candidates.begin(), candidates.end(), [&](const Candidate& x, const Candidate& y) {
    if (x.key != y.key) return x.key < y.key;
    return x.piece < y.piece;
  });
  std::vector<std::int32_t> labels(set.pieces.size(), kNone);
  std::vector<std::int32_t> taken(set.frames * L, kNone);
  for (const Candidate& c : candidates) {
    if (labels[c.piece] != kNone) continue;
    const Piece& p = set.pieces[c.piece];
    const auto a = static_cast<std::size_t>(c.label);
    bool free = true;
    for (std::size_t f = p.first; f < p.end && free; ++f) free = taken[f * L + a] == kNone;
    if (!free) continue;
    labels[c.piece] = c.label;
    for (std::size_t f = p.first; f < p.end; ++f)
      taken[f * L + a] = static_cast<std::int32_t>(c.piece);
  }
  bool changed = false;
  for (std::size_t i = 0; i < set.pieces.size(); ++i) {
    changed |= set.pieces[i].label != labels[i];
    set.pieces[i].label = labels[i];
  }
  return changed;
}

}  // namespace

GeometryStats relabel_by_geometry(PieceSet& set, std::size_t label_count,
                                  const GeometryOptions& options) {
  GeometryStats stats;
  if (label_count == 0) return stats;
  Model m;
  m.labels = label_count;
  for (std::size_t round = 0; round < options.rounds; ++round) {
    ++stats.rounds;
    learn(set, m, options);
    const std::size_t splits = split_inconsistent(set, m, options);
    stats.splits += splits;
    if (splits > 0) fill_holders(set, m);
    const bool changed = assign(set, m, options);
    if (std::getenv("KDEBUG")) {
      std::size_t n = 0, samples = 0, partners = 0;
      for (auto& p : set.pieces)
        if (p.label >= 0) {
          ++n;
          samples += p.size();
        }
      for (auto& pp : m.partners) partners += pp.size();
      if (round % 10 == 0) {
        fill_holders(set, m);
        for (std::size_t f = 0; f < set.frames; f += 100) {
          std::size_t c = 0;
          for (std::size_t a = 0; a < m.labels; ++a) c += m.holder[f * m.labels + a] >= 0;
          std::fprintf(stderr, "%zu ", c);
        }
        std::fprintf(stderr, "\n");
        if (round == 50) {
          std::size_t f = 1800;
          for (std::size_t a = 0; a < m.labels; ++a)
            if (m.holder[f * m.labels + a] < 0) {
              std::fprintf(stderr, "label %zu unheld; partners:", a);
              for (auto b : m.partners[a])
                std::fprintf(stderr, " %u%s(%.4f)", b, m.holder[f * m.labels + b] >= 0 ? "+" : "-",
                             m.pair_spread[a * m.labels + b]);
              std::fprintf(stderr, "\n");
            }
        }
      }
      std::fprintf(stderr, "round %zu: splits %zu, labelled %zu pieces %zu samples, partners %zu\n",
                   round, splits, n, samples, partners);
    }
    if (!changed && splits == 0) break;
  }
  return stats;
}

FrameIndex index_frames(const PieceSet& set) {
  FrameIndex index;
  index.frame_start.assign(set.frames + 1, 0);
  for (const Piece& p : set.pieces)
    for (std::size_t f = p.first; f < p.end; ++f) ++index.frame_start[f + 1];
  for (std::size_t f = 0; f < set.frames; ++f) index.frame_start[f + 1] += index.frame_start[f];
  index.entries.resize(index.frame_start[set.frames]);
  std::vector<std::size_t> fill(index.frame_start.begin(), index.frame_start.end() - 1);
  for (std::size_t i = 0; i < set.pieces.size(); ++i)
    for (std::size_t f = set.pieces[i].first; f < set.pieces[i].end; ++f)
      index.entries[fill[f]++] = static_cast<std::uint32_t>(i);
  return index;
}

}  // namespace kinema::mocap::detail

#include <cstdio>

#include "assignment.hpp"

namespace kinema::mocap::detail {
namespace {

struct Online {
  PieceSet& set;
  std::size_t labels;
  const OnlineOptions& o;
  std::vector<std::int32_t> holder;  // frames × labels (grows with labels)
  std::vector<std::size_t> last_frame;
  std::vector<math::Vec3> last_pos;
  std::vector<char> known;
  // Per label pair: Σ d, Σ d², count over the frames both are held (their rigidity so far).
  std::vector<double> sum_d, sum_d2;
  std::vector<std::uint32_t> count;

  void hold(std::size_t piece, std::size_t label, bool accumulate = true) {
    Piece& p = set.pieces[piece];
    p.label = static_cast<std::int32_t>(label);
    for (std::size_t f = p.first; f < p.end; ++f) {
      holder[f * labels + label] = static_cast<std::int32_t>(piece);
      if (!accumulate || sum_d.empty()) continue;
      const math::Vec3& x = set.at(p, f);
      for (std::size_t b = 0; b < labels; ++b) {
        if (b == label) continue;
        const math::Vec3* q = at(f, b);
        if (q == nullptr) continue;
        add_pair(label, b, (x - *q).norm());
      }
    }
  }
  void add_pair(std::size_t a, std::size_t b, double d) {
    for (const std::size_t k : {a * labels + b, b * labels + a}) {
      sum_d[k] += d;
      sum_d2[k] += d * d;
      ++count[k];
    }
  }
  void compute_stats() {
    sum_d.assign(labels * labels, 0.0);
    sum_d2.assign(labels * labels, 0.0);
    count.assign(labels * labels, 0);
    for (std::size_t f = 0; f < set.frames; ++f)
      for (std::size_t a = 0; a < labels; ++a) {
        const math::Vec3* p = at(f, a);
        if (p == nullptr) continue;
        for (std::size_t b = a + 1; b < labels; ++b)
          if (const math::Vec3* q = at(f, b)) add_pair(a, b, (*p - *q).norm());
      }
  }
  double spread(std::size_t a, std::size_t b) const {
    const std::size_t k = a * labels + b;
    if (count.empty() || count[k] < o.min_common) return std::numeric_limits<double>::infinity();
    const double n = count[k];
    const double mean = sum_d[k] / n;
    return std::sqrt(std::max(0.0, sum_d2[k] / n - mean * mean));
  }
  const math::Vec3* at(std::size_t frame, std::size_t label) const {
    const std::int32_t h = holder[frame * labels + label];
    return h < 0 ? nullptr : &set.at(set.pieces[static_cast<std::size_t>(h)], frame);
  }
  void add_label() {
    std::vector<std::int32_t> grown(set.frames * (labels + 1), kNone);
    for (std::size_t f = 0; f < set.frames; ++f)
      for (std::size_t a = 0; a < labels; ++a) grown[f * (labels + 1) + a] = holder[f * labels + a];
    holder = std::move(grown);
    auto grow = [&](auto& v) {
      std::remove_reference_t<decltype(v)> g((labels + 1) * (labels + 1), 0);
      for (std::size_t a = 0; a < labels; ++a)
        for (std::size_t b = 0; b < labels; ++b) g[a * (labels + 1) + b] = v[a * labels + b];
      v = std::move(g);
    };
    grow(sum_d);
    grow(sum_d2);
    grow(count);
    ++labels;
    last_frame.push_back(0);
    last_pos.push_back(math::Vec3::Zero());
    known.push_back(0);
  }

  double mean(std::size_t a, std::size_t b) const {
    const std::size_t k = a * labels + b;
    return count[k] == 0 ? 0.0 : sum_d[k] / count[k];
  }
  // The upper median, over a's rigid partners seen at `frame`, of |distance − usual| / spread;
  // negative when no rigid partner is seen.
  double distance_residual(std::size_t a, std::size_t frame, const math::Vec3& x,
                           std::size_t* seen = nullptr) const {
    std::array<double, 64> dev{};
    std::size_t n = 0;
    for (std::size_t b = 0; b < labels && n < dev.size(); ++b) {
      if (b == a) continue;
      const double s = spread(a, b);
      if (!(s <= o.rigid_spread_m)) continue;
      const math::Vec3* q = at(frame, b);
      if (q == nullptr) continue;
      dev[n++] = std::abs((x - *q).norm() - mean(a, b)) / std::max(s, 0.002);
    }
    if (seen != nullptr) *seen = n;
    if (n == 0) return -1.0;
    const auto mid = dev.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(dev.begin(), mid, dev.begin() + static_cast<std::ptrdiff_t>(n));
    return *mid;
  }

  // Label a's predicted position at `frame` from its last sighting; `rigid` when three or more
  // rigid partners carried it.
  math::Vec3 predict(std::size_t a, std::size_t frame, bool& rigid) const {
    rigid = false;
    const std::size_t then = last_frame[a];
    std::array<std::pair<double, std::size_t>, 64> near{};
    std::size_t n = 0;
    // The labels most rigidly tied to a (smallest spread of their distance so far), else the
    // nearest ones.
    for (std::size_t b = 0; b < labels && n < near.size(); ++b) {
      if (b == a) continue;
      const math::Vec3* p0 = at(then, b);
      if (p0 == nullptr || at(frame, b) == nullptr) continue;
      const double s = spread(a, b);
      near[n++] = {s <= o.rigid_spread_m ? s - 1.0 : (*p0 - last_pos[a]).squaredNorm(), b};
    }
    const std::size_t k = std::min(n, o.neighbours);
    std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k),
                      near.begin() + static_cast<std::ptrdiff_t>(n));
    if (k == 0) return last_pos[a];
    std::array<math::Vec3, 16> from{};
    std::array<math::Vec3, 16> to{};
    math::Vec3 shift = math::Vec3::Zero();
    for (std::size_t i = 0; i < k; ++i) {
      from[i] = *at(then, near[i].second);
      to[i] = *at(frame, near[i].second);
      shift += to[i] - from[i];
    }
    if (k >= 3) {
      const math::RigidFit fit =
          math::fit_rigid_transform(std::span(from.data(), k), std::span(to.data(), k));
      if (!fit.degenerate) {
        rigid = near[2].first < 0.0;  // the three closest-tied are rigid partners
        return fit.b_from_a.apply(last_pos[a]);
      }
    }
    return last_pos[a] + shift / static_cast<double>(k);
  }

  void pass(std::size_t seed, bool forward) {
    // Labels' last sightings at the seed.
    for (std::size_t a = 0; a < labels; ++a) {
      if (const math::Vec3* p = at(seed, a)) {
        last_frame[a] = seed;
        last_pos[a] = *p;
        known[a] = 1;
      }
    }
    std::vector<std::uint32_t> starting;
    std::vector<std::size_t> free;
    std::vector<math::Vec3> predicted;
    std::vector<char> rigid_prediction_of;
    std::vector<double> cost;
    std::vector<std::size_t> column_of_row;
    AssignmentBuffers buffers;
    const std::ptrdiff_t step = forward ? 1 : -1;
    for (auto f = static_cast<std::ptrdiff_t>(seed);
         f >= 0 && f < static_cast<std::ptrdiff_t>(set.frames); f += step) {
      const auto frame = static_cast<std::size_t>(f);
      const auto previous =
          static_cast<std::size_t>(f == static_cast<std::ptrdiff_t>(seed) ? f : f - step);
      // Sightings of the previous frame.
      for (std::size_t a = 0; a < labels && frame != seed; ++a) {
        if (const math::Vec3* p = at(previous, a)) {
          last_frame[a] = previous;
          last_pos[a] = *p;
          known[a] = 1;
        }
      }
      starting.clear();
      for (std::size_t i = 0; i < set.pieces.size(); ++i) {
        const Piece& p = set.pieces[i];
        if (p.label >= 0) continue;
        // Every unlabelled piece seen now: one missed where it began may be recognised later.
        if (p.first <= frame && frame < p.end) starting.push_back(static_cast<std::uint32_t>(i));
      }
      if (starting.empty()) continue;
      free.clear();
      predicted.clear();
      rigid_prediction_of.clear();
      for (std::size_t a = 0; a < labels; ++a) {
        if (!known[a] || at(frame, a) != nullptr) continue;
        const std::size_t gap = forward ? frame - last_frame[a] : last_frame[a] - frame;
        if (gap > o.max_gap) continue;
        // The label must stay free for the whole piece it would take: checked at assignment.
        free.push_back(a);
        bool is_rigid = false;
        predicted.push_back(predict(a, frame, is_rigid));
        rigid_prediction_of.push_back(is_rigid ? 1 : 0);
      }
      const std::size_t ns = starting.size();
      const std::size_t nf = free.size();
      const std::size_t n = ns + nf;
      constexpr double kForbidden = 1e6;
      cost.assign(n * n, kForbidden);
      for (std::size_t j = 0; j < nf; ++j) {
        const std::size_t a = free[j];
        const std::size_t gap = forward ? frame - last_frame[a] : last_frame[a] - frame;
        // Near the prediction (tight gate) and not against the rigid partners' distances, or
        // further (loose gate) when two or more rigid partners' distances agree well.
        double tight =
            std::min(o.gate_m + o.gate_per_frame_m * static_cast<double>(gap), o.max_gate_m);
        double loose = o.loose_gate_m;
        // Never past half the distance to the nearest other marker seen now.
        for (std::size_t b = 0; b < labels; ++b) {
          if (const math::Vec3* q = at(frame, b)) {
            tight = std::min(tight, 0.5 * (*q - predicted[j]).norm());
            loose = std::min(loose, 0.5 * (*q - predicted[j]).norm());
          }
        }
        for (std::size_t i = 0; i < ns; ++i) {
          const Piece& p = set.pieces[starting[i]];
          const double d = (set.at(p, frame) - predicted[j]).norm();
          if (d >= std::max(tight, loose)) continue;
          std::size_t seen = 0;
          const double r = distance_residual(a, frame, set.at(p, frame), &seen);
          // Very near the prediction, only a clear disagreement of the distances vetoes.
          const bool near_ok = (d < tight && r <= o.max_distance_residual) ||
                               (d < 0.5 * tight && r <= 2.5 * o.max_distance_residual);
          const bool shape_ok =
              d < loose && seen >= 2 && r >= 0.0 && r <= o.strong_distance_residual;
          if (!near_ok && !shape_ok) continue;
          const double gate = near_ok ? tight : loose;
          bool stays_free = true;
          for (std::size_t g = p.first; g < p.end && stays_free; ++g)
            stays_free = holder[g * labels + a] < 0;
          const double rr = std::max(r, 0.0) / o.max_distance_residual;
          if (stays_free) cost[i * n + j] = 0.5 * (d / gate) * (d / gate) + 0.5 * rr * rr;
        }
      }
      for (std::size_t i = 0; i < ns; ++i) cost[i * n + nf + i] = 1.0;
      for (std::size_t j = 0; j < nf; ++j) {
        cost[(ns + j) * n + j] = 1.0;
        for (std::size_t i = 0; i < ns; ++i) cost[(ns + j) * n + nf + i] = 0.0;
      }
      column_of_row.resize(n);
      solve_assignment(cost, n, column_of_row, buffers);
      for (std::size_t i = 0; i < ns; ++i) {
        const std::size_t j = column_of_row[i];
        if (std::getenv("KDEBUG6") && !(j < nf && cost[i * n + j] < kForbidden) &&
            set.pieces[starting[i]].size() >= 30) {
          double bd = 1e9;
          std::size_t bj = 0;
          for (std::size_t q = 0; q < nf; ++q) {
            double d = (set.at(set.pieces[starting[i]], frame) - predicted[q]).norm();
            if (d < bd) {
              bd = d;
              bj = q;
            }
          }
          std::fprintf(
              stderr,
              "%s f %zu piece size %zu unmatched: %zu free, nearest pred %.4f (label %zu gap %zu "
              "rigid %d r %.2f)\n",
              forward ? "fwd" : "bwd", frame, set.pieces[starting[i]].size(), nf, bd,
              nf ? free[bj] : 0,
              nf ? (forward ? frame - last_frame[free[bj]] : last_frame[free[bj]] - frame) : 0,
              nf ? int(rigid_prediction_of[bj]) : -1,
              nf ? distance_residual(free[bj], frame, set.at(set.pieces[starting[i]], frame))
                 : -2.0);
        }
        if (j < nf && cost[i * n + j] < kForbidden) {
          hold(starting[i], free[j]);
        } else if (o.create_labels && set.pieces[starting[i]].size() >= o.min_new) {
          add_label();
          hold(starting[i], labels - 1);
          known[labels - 1] = 0;
        }
      }
    }
  }
};

}  // namespace

std::size_t label_online(PieceSet& set, std::size_t label_count, std::size_t seed_frame,
                         const std::vector<math::Vec3>& seed_positions,
                         const OnlineOptions& options) {
  Online on{set, label_count, options, {}, {}, {}, {}, {}, {}, {}};
  on.holder.assign(set.frames * label_count, kNone);
  on.last_frame.assign(label_count, seed_frame);
  on.last_pos.assign(label_count, math::Vec3::Zero());
  on.known.assign(label_count, 0);
  for (std::size_t i = 0; i < set.pieces.size(); ++i)
    if (set.pieces[i].label >= 0) on.hold(i, static_cast<std::size_t>(set.pieces[i].label), false);
  on.compute_stats();
  auto reset = [&] {
    for (std::size_t a = 0; a < on.labels; ++a) {
      on.known[a] = 0;
      on.last_frame[a] = seed_frame;
      if (a < seed_positions.size() && seed_positions[a].allFinite()) {
        on.last_pos[a] = seed_positions[a];
        on.known[a] = 1;
      }
    }
  };
  for (int repeat = 0; repeat < 3; ++repeat) {
    reset();
    on.pass(seed_frame, true);
    reset();
    on.pass(seed_frame, false);
    on.compute_stats();
  }
  return on.labels;
}

}  // namespace kinema::mocap::detail
