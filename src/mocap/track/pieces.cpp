#include "pieces.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>

#include "assignment.hpp"

#include "kinema/math/rigid_transform.hpp"

namespace kinema::mocap::detail {
namespace {

constexpr std::int32_t kNone = -1;

double median_of(std::span<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace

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

namespace kinema::mocap::detail {
namespace {

// Cuts piece `index` of `set` into its runs of equal `value_at` (one value per sample): the
// first run keeps the index, the others are appended, all unlabelled; `on_run(piece, value)` is
// called for each. `value_at` must not alias set.pieces.
template <class Value, class OnRun>
void split_into_runs(PieceSet& set, std::size_t index, const std::vector<Value>& value_at,
                     OnRun&& on_run) {
  const Piece p = set.pieces[index];  // a copy: push_back may move the pieces
  std::size_t start = 0;
  for (std::size_t k = 1; k <= p.size(); ++k) {
    if (k < p.size() && value_at[k] == value_at[start]) continue;
    Piece q = p;
    q.first = p.first + start;
    q.end = p.first + k;
    q.offset = p.offset + start;
    q.label = kNone;
    std::size_t at = index;
    if (start > 0) {
      at = set.pieces.size();
      set.pieces.push_back(q);
    } else {
      set.pieces[index] = q;
    }
    on_run(at, value_at[start]);
    start = k;
  }
}

struct Online {
  PieceSet& set;
  std::size_t labels;
  const OnlineOptions& o;
  std::size_t stride;                // label columns reserved (≥ labels)
  std::size_t stats_step;            // the pair statistics sample every this-many-th frame
  std::vector<std::int32_t> holder;  // frames × stride
  std::vector<std::size_t> held;     // per label: samples held (stretches cut away subtracted)
  std::vector<std::size_t> last_frame;
  std::vector<math::Vec3> last_pos;
  std::vector<char> known;
  // Per label pair: Σ d, Σ d², count over the frames both are held (their rigidity so far).
  std::vector<double> sum_d, sum_d2;
  std::vector<std::uint32_t> count;
  std::vector<math::Vec3> reference;  // every label's position at the seed frame (NaN: unknown)

  void hold(std::size_t piece, std::size_t label, bool accumulate = true) {
    Piece& p = set.pieces[piece];
    p.label = static_cast<std::int32_t>(label);
    held[label] += p.size();
    for (std::size_t f = p.first; f < p.end; ++f) {
      holder[f * stride + label] = static_cast<std::int32_t>(piece);
      if (!accumulate || sum_d.empty() || f % stats_step != 0) continue;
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
    for (const std::size_t k : {a * stride + b, b * stride + a}) {
      sum_d[k] += d;
      sum_d2[k] += d * d;
      ++count[k];
    }
  }
  void compute_stats() {
    sum_d.assign(stride * stride, 0.0);
    sum_d2.assign(stride * stride, 0.0);
    count.assign(stride * stride, 0);
    for (std::size_t f = 0; f < set.frames; f += stats_step)
      for (std::size_t a = 0; a < labels; ++a) {
        const math::Vec3* p = at(f, a);
        if (p == nullptr) continue;
        for (std::size_t b = a + 1; b < labels; ++b)
          if (const math::Vec3* q = at(f, b)) add_pair(a, b, (*p - *q).norm());
      }
  }
  double spread(std::size_t a, std::size_t b) const {
    const std::size_t k = a * stride + b;
    // A short take cannot wait for min_common frames.
    const std::size_t needed = std::min(o.min_common, std::max<std::size_t>(20, set.frames / 4));
    if (count.empty() || count[k] * stats_step < needed)
      return std::numeric_limits<double>::infinity();
    const double n = count[k];
    const double mean = sum_d[k] / n;
    return std::sqrt(std::max(0.0, sum_d2[k] / n - mean * mean));
  }
  const math::Vec3* at(std::size_t frame, std::size_t label) const {
    const std::int32_t h = holder[frame * stride + label];
    return h < 0 ? nullptr : &set.at(set.pieces[static_cast<std::size_t>(h)], frame);
  }
  // Columns are reserved up front (`stride`), so a new label costs nothing; running out (splits
  // made more pieces than reserved) doubles them.
  void restride(std::size_t wider) {
    std::vector<std::int32_t> h(set.frames * wider, kNone);
    for (std::size_t f = 0; f < set.frames; ++f)
      for (std::size_t a = 0; a < labels; ++a) h[f * wider + a] = holder[f * stride + a];
    holder = std::move(h);
    auto widen = [&](auto& v) {
      std::remove_reference_t<decltype(v)> g(wider * wider, 0);
      if (!v.empty())
        for (std::size_t a = 0; a < labels; ++a)
          for (std::size_t b = 0; b < labels; ++b) g[a * wider + b] = v[a * stride + b];
      v = std::move(g);
    };
    widen(sum_d);
    widen(sum_d2);
    widen(count);
    stride = wider;
  }
  void add_label() {
    if (labels == stride) restride(2 * stride + 1);
    ++labels;
    last_frame.push_back(0);
    held.push_back(0);
    last_pos.push_back(math::Vec3::Zero());
    known.push_back(0);
  }

  double mean(std::size_t a, std::size_t b) const {
    const std::size_t k = a * stride + b;
    return count[k] == 0 ? 0.0 : sum_d[k] / count[k];
  }
  // The upper median, over a's rigid partners seen at `frame`, of |distance − usual| / spread;
  // negative when no rigid partner is seen.
  double distance_residual(std::size_t a, std::size_t frame, const math::Vec3& x,
                           std::size_t* seen = nullptr) const {
    if (cached) return cached_residual(a, frame, x, seen);
    std::array<double, 64> dev{};
    std::size_t n = 0;
    // Rigid partners first; a label with fewer than two of them seen (a marker on a joint, like
    // a knee) is judged by its looser partners too, each in units of its own spread.
    for (const double limit : {o.rigid_spread_m, o.loose_spread_m}) {
      n = 0;
      for (std::size_t b = 0; b < labels && n < dev.size(); ++b) {
        if (b == a) continue;
        const double s = spread(a, b);
        if (!(s <= limit)) continue;
        const math::Vec3* q = at(frame, b);
        if (q == nullptr) continue;
        dev[n++] = std::abs((x - *q).norm() - mean(a, b)) / std::max(s, 0.002);
      }
      if (n >= 2) break;
    }
    if (seen != nullptr) *seen = n;
    if (n == 0) return -1.0;
    const auto mid = dev.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(dev.begin(), mid, dev.begin() + static_cast<std::ptrdiff_t>(n));
    return *mid;
  }

  // The pair statistics' partners, frozen: while they do not change (between compute_stats and
  // the next hold that accumulates), distance_residual reads each label's partners from here
  // instead of scanning every label (the same result, in the same order).
  struct Partner {
    std::uint32_t label;
    double mean;
    double scale;  // max(spread, 2 mm)
    bool rigid;
  };
  std::vector<Partner> partner_list;
  std::vector<std::size_t> partner_start;  // per label, into partner_list; labels + 1
  bool cached = false;

  void freeze_partners() {
    partner_list.clear();
    partner_start.assign(labels + 1, 0);
    for (std::size_t a = 0; a < labels; ++a) {
      partner_start[a] = partner_list.size();
      for (std::size_t b = 0; b < labels; ++b) {
        if (b == a) continue;
        const double s = spread(a, b);
        if (!(s <= o.loose_spread_m)) continue;
        partner_list.push_back(
            {static_cast<std::uint32_t>(b), mean(a, b), std::max(s, 0.002), s <= o.rigid_spread_m});
      }
    }
    partner_start[labels] = partner_list.size();
    cached = true;
  }

  double cached_residual(std::size_t a, std::size_t frame, const math::Vec3& x,
                         std::size_t* seen) const {
    std::array<double, 64> dev{};
    std::size_t n = 0;
    for (const bool rigid_only : {true, false}) {
      n = 0;
      for (std::size_t k = partner_start[a]; k < partner_start[a + 1] && n < dev.size(); ++k) {
        const Partner& q = partner_list[k];
        if (rigid_only && !q.rigid) continue;
        const math::Vec3* y = at(frame, q.label);
        if (y == nullptr) continue;
        dev[n++] = std::abs((x - *y).norm() - q.mean) / q.scale;
      }
      if (n >= 2) break;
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

  // Pieces still unlabelled take a free label whose rigid partners' distances they keep over
  // most of their frames (many frames of evidence, where a pass judged one).
  bool fill_by_shape() {
    struct ShapeCandidate {
      double cost;
      std::uint32_t piece;
      std::uint32_t label;
    };
    std::vector<ShapeCandidate> candidates;
    std::vector<double> scores;
    freeze_partners();  // until the first hold below
    for (std::size_t i = 0; i < set.pieces.size(); ++i) {
      const Piece& p = set.pieces[i];
      if (p.label >= 0 || p.size() < std::max(o.min_new, o.short_piece)) continue;
      const std::size_t samples = std::min<std::size_t>(24, p.size());
      for (std::size_t a = 0; a < labels; ++a) {
        bool free = true;
        for (std::size_t f = p.first; f < p.end && free; ++f) free = holder[f * stride + a] < 0;
        if (!free) continue;
        scores.clear();
        for (std::size_t k = 0; k < samples; ++k) {
          const std::size_t f = p.first + (samples == 1 ? 0 : k * (p.size() - 1) / (samples - 1));
          std::size_t seen = 0;
          const double r = distance_residual(a, f, set.at(p, f), &seen);
          if (seen >= 2) scores.push_back(r);
        }
        if (scores.size() < std::max<std::size_t>(3, samples / 2)) continue;
        const double cost = median_of(scores);
        if (cost <= o.fill_residual)
          candidates.push_back(
              {cost, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(a)});
      }
    }
    cached = false;
    std::sort(candidates.begin(), candidates.end(),
              [](const ShapeCandidate& x, const ShapeCandidate& y) { return x.cost < y.cost; });
    bool any = false;
    for (const ShapeCandidate& c : candidates) {
      const Piece& p = set.pieces[c.piece];
      if (p.label >= 0) continue;
      bool free = true;
      for (std::size_t f = p.first; f < p.end && free; ++f) free = holder[f * stride + c.label] < 0;
      if (!free) continue;
      hold(c.piece, c.label);
      any = true;
    }
    return any;
  }

  // A long piece still unlabelled (ghosts are short) takes a label that is free over all of it
  // and whose least-spread partners it keeps roughly at their usual distances (mean deviation
  // over its frames ≤ `exclusion_m`): the marker of a label lost long ago, found by elimination.
  void fill_by_exclusion() {
    struct Option {
      double cost;
      std::uint32_t piece;
      std::uint32_t label;
    };
    std::vector<Option> options;
    std::vector<double> scores;
    std::vector<std::pair<double, std::size_t>> partners;
    for (std::size_t i = 0; i < set.pieces.size(); ++i) {
      const Piece& p = set.pieces[i];
      if (p.label >= 0 || p.size() < o.exclusion_min_piece) continue;
      const std::size_t samples = std::min<std::size_t>(24, p.size());
      for (std::size_t a = 0; a < labels; ++a) {
        bool free = true;
        for (std::size_t f = p.first; f < p.end && free; ++f) free = holder[f * stride + a] < 0;
        if (!free) continue;
        // Partners by spread; a label never followed long enough has none, and then its
        // nearest labels at the seed frame stand in, at their distances there.
        partners.clear();
        bool by_reference = false;
        for (std::size_t b = 0; b < labels; ++b) {
          const double sp = b == a ? std::numeric_limits<double>::infinity() : spread(a, b);
          if (std::isfinite(sp)) partners.emplace_back(sp, b);
        }
        if (partners.size() < 3 && a < reference.size() && reference[a].allFinite()) {
          partners.clear();
          by_reference = true;
          for (std::size_t b = 0; b < reference.size(); ++b)
            if (b != a && reference[b].allFinite())
              partners.emplace_back((reference[b] - reference[a]).norm(), b);
        }
        if (partners.size() < 3) continue;
        std::sort(partners.begin(), partners.end());
        scores.clear();
        for (std::size_t k = 0; k < samples; ++k) {
          const std::size_t f = p.first + (samples == 1 ? 0 : k * (p.size() - 1) / (samples - 1));
          double sum = 0.0;
          std::size_t n = 0;
          for (std::size_t q = 0; q < partners.size() && n < 4; ++q) {
            const math::Vec3* x = at(f, partners[q].second);
            if (x == nullptr) continue;
            const double usual = by_reference ? partners[q].first : mean(a, partners[q].second);
            sum += std::abs((set.at(p, f) - *x).norm() - usual);
            ++n;
          }
          if (n >= 3) scores.push_back(sum / static_cast<double>(n));
        }
        if (scores.size() < samples / 2) continue;
        const double cost = median_of(scores);
        if (cost <= o.exclusion_m)
          options.push_back({cost, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(a)});
      }
    }
    std::sort(options.begin(), options.end(),
              [](const Option& x, const Option& y) { return x.cost < y.cost; });
    for (const Option& c : options) {
      const Piece& p = set.pieces[c.piece];
      if (p.label >= 0) continue;
      bool free = true;
      for (std::size_t f = p.first; f < p.end && free; ++f) free = holder[f * stride + c.label] < 0;
      if (free) hold(c.piece, c.label);
    }
  }

  // Swap repair: a labelled piece whose distances to its label's rigid partners jump is cut at
  // the jump; the stretches that disagree lose the label (and may take another later).
  std::size_t split_inconsistent() {
    freeze_partners();  // its holds do not accumulate
    std::size_t splits = 0;
    const std::size_t count_before = set.pieces.size();
    std::vector<char> bad;
    for (std::size_t i = 0; i < count_before; ++i) {
      const Piece p = set.pieces[i];
      if (p.label < 0) continue;
      const auto a = static_cast<std::size_t>(p.label);
      bad.assign(p.size(), 0);
      std::size_t bad_count = 0;
      for (std::size_t f = p.first; f < p.end; ++f) {
        std::size_t seen = 0;
        const double r = distance_residual(a, f, set.at(p, f), &seen);
        if (seen >= 2 && r > o.split_residual) {
          bad[f - p.first] = 1;
          ++bad_count;
        }
      }
      if (bad_count == 0) continue;
      for (std::size_t f = p.first; f < p.end; ++f) holder[f * stride + a] = kNone;
      held[a] -= p.size();
      split_into_runs(set, i, bad, [&](std::size_t piece, char is_bad) {
        if (!is_bad) hold(piece, a, false);
      });
      splits += bad[0] == 0 || bad_count < p.size() ? 1 : 0;
    }
    cached = false;
    return splits;
  }

  // Where label a is at `frame` by its rigid partners seen there: the Kabsch fit of up to six
  // least-spread partners between the nearest frame (either side, within `geometry_search`)
  // where a and three or more of them are seen, and now, applied to a's position then. The
  // partners of spread ≤ `rigid_spread_m` are fitted alone first (a leg marker of 3 cm spread
  // beside three pelvis markers of 2 mm would spoil the pelvis's fit), then all up to
  // `geometry_spread_m`. False when no such frame is found or the partners do not move rigidly
  // (fit RMS over `geometry_rms_m` with the least rigid ones dropped down to three).
  bool predict_by_partners(std::size_t a, std::size_t frame, math::Vec3& out,
                           std::vector<std::pair<double, std::size_t>>& partners) const {
    partners.clear();
    for (std::size_t b = 0; b < labels; ++b) {
      if (b == a || at(frame, b) == nullptr) continue;
      const double s = spread(a, b);
      if (s <= o.geometry_spread_m) partners.emplace_back(s, b);
    }
    if (partners.size() < 3) return false;
    std::sort(partners.begin(), partners.end());
    std::array<math::Vec3, 6> from{};
    std::array<math::Vec3, 6> to{};
    for (std::size_t step = 1; step <= o.geometry_search; ++step) {
      for (const int side : {-1, 1}) {
        if (side < 0 ? step > frame : frame + step >= set.frames) continue;
        const std::size_t r = side < 0 ? frame - step : frame + step;
        const math::Vec3* then = at(r, a);
        if (then == nullptr) continue;
        // The partners of rigid spread first (they fit best), then all of them.
        bool fitted = false;
        for (const double limit : {o.rigid_spread_m, o.geometry_spread_m}) {
          std::size_t n = 0;
          for (std::size_t k = 0; k < partners.size() && n < from.size(); ++k) {
            if (partners[k].first > limit) break;
            const math::Vec3* q = at(r, partners[k].second);
            if (q == nullptr) continue;
            from[n] = *q;
            to[n] = *at(frame, partners[k].second);
            ++n;
          }
          if (n < 3) continue;
          fitted = true;
          // The partner that moved least rigidly with the others is left out while more than
          // three remain and the fit is poor.
          for (;;) {
            const math::RigidFit fit =
                math::fit_rigid_transform(std::span(from.data(), n), std::span(to.data(), n));
            if (fit.degenerate) break;
            if (fit.rms_m <= o.geometry_rms_m) {
              out = fit.b_from_a.apply(*then);
              return true;
            }
            if (n == 3) break;
            std::size_t worst = 0;
            double worst_d = -1.0;
            for (std::size_t k = 0; k < n; ++k) {
              const double d = (fit.b_from_a.apply(from[k]) - to[k]).squaredNorm();
              if (d > worst_d) {
                worst_d = d;
                worst = k;
              }
            }
            --n;
            std::swap(from[worst], from[n]);
            std::swap(to[worst], to[n]);
          }
        }
        if (fitted) return false;
      }
    }
    return false;
  }

  // `x` moved (Gauss–Newton, damped) to where label a's distances to its rigid partners seen at
  // `frame` are kept best, each in units of its spread; false (x unchanged) with fewer than
  // `geometry_shape_partners` of them or a move of `geometry_refine_m` or more. Distances pin a
  // point along the partners' directions only: across them the damping leaves x where it was.
  bool refine_by_distances(std::size_t a, std::size_t frame, math::Vec3& x) const {
    std::array<const math::Vec3*, 64> y{};
    std::array<double, 64> mean{}, w{};
    std::size_t n = 0;
    for (std::size_t k = partner_start[a]; k < partner_start[a + 1] && n < y.size(); ++k) {
      const Partner& q = partner_list[k];
      if (!q.rigid) continue;
      const math::Vec3* p = at(frame, q.label);
      if (p == nullptr) continue;
      y[n] = p;
      mean[n] = q.mean;
      w[n] = 1.0 / (q.scale * q.scale);
      ++n;
    }
    if (n < o.geometry_shape_partners) return false;
    math::Vec3 z = x;
    for (int it = 0; it < 8; ++it) {
      math::Mat3 h = math::Mat3::Zero();
      math::Vec3 g = math::Vec3::Zero();
      double wsum = 0.0;
      for (std::size_t k = 0; k < n; ++k) {
        const math::Vec3 d = z - *y[k];
        const double len = d.norm();
        if (len < 1e-6) continue;
        const math::Vec3 u = d / len;
        h += w[k] * u * u.transpose();
        g += w[k] * (len - mean[k]) * u;
        wsum += w[k];
      }
      h += 0.05 * wsum * math::Mat3::Identity();
      const math::Vec3 step = h.ldlt().solve(-g);
      z += step;
      if (step.norm() < 1e-5) break;
    }
    if (!z.allFinite() || !((z - x).norm() < o.geometry_refine_m)) return false;
    x = z;
    return true;
  }

  // Final pass: at every frame, every label missing there is predicted by its rigid partners
  // (predict_by_partners), and an unlabelled sample takes it when each is the other's nearest,
  // within `geometry_gate_m`, with no other candidate on either side within
  // `geometry_unique_m`, and the sample keeps the label's partners' distances. Where that fails,
  // the same is tried once more with the predictions moved to keep the partners' distances
  // (refine_by_distances; the others' unmoved where they cannot be). Pieces are cut around the
  // samples taken. Returns the samples labelled.
  std::size_t relabel_by_geometry() {
    const FrameIndex index = index_frames(set);
    std::vector<Decision> decisions;
    std::vector<std::pair<double, std::size_t>> partners;
    std::vector<std::uint32_t> candidates;
    std::vector<math::Vec3> predicted, refined;
    std::vector<std::size_t> predicted_label;
    freeze_partners();  // the decisions hold nothing until they are all made
    for (std::size_t f = 0; f < set.frames; ++f) {
      candidates.clear();
      for (std::size_t e = index.frame_start[f]; e < index.frame_start[f + 1]; ++e)
        if (set.pieces[index.entries[e]].label < 0) candidates.push_back(index.entries[e]);
      if (candidates.empty()) continue;
      predicted.clear();
      refined.clear();
      predicted_label.clear();
      for (std::size_t a = 0; a < labels; ++a) {
        if (at(f, a) != nullptr) continue;
        math::Vec3 x;
        if (!predict_by_partners(a, f, x, partners)) continue;
        predicted.push_back(x);
        if (!(o.geometry_refine_m > 0.0) || !refine_by_distances(a, f, x))
          x = math::Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
        refined.push_back(x);
        predicted_label.push_back(a);
      }
      if (predicted.empty()) continue;
      auto nearest = [](std::size_t n, const auto& distance, double& d1, double& d2) {
        std::size_t arg = 0;
        d1 = d2 = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < n; ++k) {
          const double d = distance(k);
          if (d < d1) {
            d2 = d1;
            d1 = d;
            arg = k;
          } else if (d < d2) {
            d2 = d;
          }
        }
        return arg;
      };
      // The predictions, or (second try) the refined ones where there are.
      auto where = [&](std::size_t k, bool second) -> const math::Vec3& {
        return second && refined[k].allFinite() ? refined[k] : predicted[k];
      };
      for (std::size_t j = 0; j < predicted.size(); ++j) {
        for (const bool second : {false, true}) {
          if (second && !refined[j].allFinite()) break;
          const math::Vec3& to = where(j, second);
          double d1 = 0.0;
          double d2 = 0.0;
          const std::size_t i = nearest(
              candidates.size(),
              [&](std::size_t k) { return (set.at(set.pieces[candidates[k]], f) - to).norm(); }, d1,
              d2);
          const math::Vec3& x = set.at(set.pieces[candidates[i]], f);
          if (!(d1 < o.geometry_gate_m) || d2 < o.geometry_unique_m) continue;
          double e1 = 0.0;
          double e2 = 0.0;
          const std::size_t back = nearest(
              predicted.size(), [&](std::size_t k) { return (x - where(k, second)).norm(); }, e1,
              e2);
          if (back != j || e2 < o.geometry_unique_m) continue;
          std::size_t seen = 0;
          const double r = distance_residual(predicted_label[j], f, x, &seen);
          if (seen < 2 || r < 0.0 || r > o.strong_distance_residual) continue;
          decisions.push_back({candidates[i], static_cast<std::uint32_t>(f),
                               static_cast<std::uint32_t>(predicted_label[j])});
          break;
        }
      }
    }
    cached = false;
    return apply_decisions(decisions);
  }

  // Continues every label from its ends along its own track, forward and backward: at a frame
  // where it is missing next to two (or one) held frames, the unlabelled sample nearest its
  // constant-velocity extrapolation takes it when it lies within `geometry_gate_m` (plus
  // `extend_gate_per_step` times the last step, at most `extend_max_gate_m`), no other point
  // lies within `geometry_unique_m`, and its distances to the label's partners do not
  // contradict (two or more seen, median within `max_distance_residual` spreads); the walk goes
  // on from the sample taken. Returns the samples labelled.
  std::size_t extend_by_track() {
    const FrameIndex index = index_frames(set);
    std::vector<Decision> decisions;
    freeze_partners();
    for (std::size_t a = 0; a < labels; ++a) {
      for (const int dir : {1, -1}) {
        // The last two positions along the walk (held or taken).
        math::Vec3 x1 = math::Vec3::Zero();
        math::Vec3 x2 = math::Vec3::Zero();
        int have = 0;
        for (std::size_t k = 0; k < set.frames; ++k) {
          const std::size_t f = dir > 0 ? k : set.frames - 1 - k;
          if (const math::Vec3* p = at(f, a)) {
            x2 = x1;
            x1 = *p;
            have = std::min(have + 1, 2);
            continue;
          }
          if (have == 0) continue;
          const math::Vec3 pred = have == 2 ? (2.0 * x1 - x2).eval() : x1;
          double d1 = std::numeric_limits<double>::infinity();
          double d2 = d1;
          std::uint32_t arg = 0;
          for (std::size_t e = index.frame_start[f]; e < index.frame_start[f + 1]; ++e) {
            const std::uint32_t piece = index.entries[e];
            const double d = (set.at(set.pieces[piece], f) - pred).norm();
            if (set.pieces[piece].label >= 0) {
              d2 = std::min(d2, d);  // a labelled point this near: not unique
              continue;
            }
            if (d < d1) {
              d2 = d1;
              d1 = d;
              arg = piece;
            } else if (d < d2) {
              d2 = d;
            }
          }
          std::size_t seen = 0;
          // A fast marker's extrapolation misses by more: the gate grows with its step.
          const double step = have == 2 ? (x1 - x2).norm() : 0.0;
          const double gate =
              std::min(o.geometry_gate_m + o.extend_gate_per_step * step, o.extend_max_gate_m);
          const math::Vec3* x = d1 < gate ? &set.at(set.pieces[arg], f) : nullptr;
          const double r = x != nullptr ? distance_residual(a, f, *x, &seen) : -1.0;
          if (x == nullptr || d2 < o.geometry_unique_m || seen < 2 || r < 0.0 ||
              r > o.max_distance_residual) {
            have = 0;
            continue;
          }
          decisions.push_back({arg, static_cast<std::uint32_t>(f), static_cast<std::uint32_t>(a)});
          x2 = x1;
          x1 = *x;
          have = std::min(have + 1, 2);
        }
      }
    }
    cached = false;
    // A sample both walks of one label took is one decision; where they took different samples
    // at a frame, neither is kept.
    std::sort(decisions.begin(), decisions.end(), [](const Decision& x, const Decision& y) {
      return x.label != y.label ? x.label < y.label
                                : (x.frame != y.frame ? x.frame < y.frame : x.piece < y.piece);
    });
    decisions.erase(std::unique(decisions.begin(), decisions.end(),
                                [](const Decision& x, const Decision& y) {
                                  return x.piece == y.piece && x.frame == y.frame &&
                                         x.label == y.label;
                                }),
                    decisions.end());
    std::size_t kept = 0;
    for (std::size_t d = 0; d < decisions.size();) {
      std::size_t e = d + 1;
      while (e < decisions.size() && decisions[e].label == decisions[d].label &&
             decisions[e].frame == decisions[d].frame)
        ++e;
      if (e == d + 1) decisions[kept++] = decisions[d];
      d = e;
    }
    decisions.resize(kept);
    return apply_decisions(decisions);
  }

  struct Decision {
    std::uint32_t piece;
    std::uint32_t frame;
    std::uint32_t label;
  };
  // Cuts the pieces around the samples decided and holds them (a sample two labels chose takes
  // neither); returns the samples labelled.
  std::size_t apply_decisions(std::vector<Decision>& decisions) {
    std::sort(decisions.begin(), decisions.end(), [](const Decision& x, const Decision& y) {
      return x.piece != y.piece ? x.piece < y.piece : x.frame < y.frame;
    });
    // A sample two labels chose takes neither.
    std::size_t kept = 0;
    for (std::size_t d = 0; d < decisions.size();) {
      std::size_t e = d + 1;
      while (e < decisions.size() && decisions[e].piece == decisions[d].piece &&
             decisions[e].frame == decisions[d].frame)
        ++e;
      if (e == d + 1) decisions[kept++] = decisions[d];
      d = e;
    }
    decisions.resize(kept);
    std::vector<std::int32_t> label_at;
    for (std::size_t d = 0; d < decisions.size();) {
      const std::uint32_t piece = decisions[d].piece;
      const Piece p = set.pieces[piece];
      label_at.assign(p.size(), kNone);
      for (; d < decisions.size() && decisions[d].piece == piece; ++d)
        label_at[decisions[d].frame - p.first] = static_cast<std::int32_t>(decisions[d].label);
      // Runs of one decision (none included) become pieces; the first keeps the index.
      split_into_runs(set, piece, label_at, [&](std::size_t at, std::int32_t label) {
        if (label >= 0) hold(at, static_cast<std::size_t>(label), false);
      });
    }
    return decisions.size();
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
    std::vector<std::size_t> cut_at;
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
      cut_at.assign(n * n, 0);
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
          std::size_t seen = 0;
          const double r = distance_residual(a, frame, set.at(p, frame), &seen);
          // Very near the prediction, only a clear disagreement of the distances vetoes.
          // A label held for less than a ghost's length (a seed on a piece of a frame or two),
          // unseen for longer than an occlusion, is predicted by neighbours that need not move
          // with it: its prediction has drifted, and nearness to it is no evidence.
          const bool sure =
              rigid_prediction_of[j] != 0 || gap <= o.stale_gap || held[a] >= o.short_piece;
          const bool near_ok = sure && ((d < tight && r <= o.max_distance_residual) ||
                                        (d < 0.5 * tight && r <= 2.5 * o.max_distance_residual));
          // Three or more rigid partners' distances pin a position (up to a mirror image)
          // wherever a poor prediction put it; two only near it.
          const bool shape_ok = r >= 0.0 && r <= o.strong_distance_residual &&
                                (seen >= 3 || (seen == 2 && d < loose));
          // A short piece (a ghost's length) needs to start right at the prediction.
          const bool short_piece = p.size() < o.short_piece;
          const bool short_ok =
              d < 0.5 * tight && seen >= 2 && r >= 0.0 && r <= o.strong_distance_residual;
          if (short_piece ? !short_ok : (!near_ok && !shape_ok)) continue;
          const double gate = near_ok ? tight : std::max(loose, d + 1e-9);
          // The label must be free over the piece up to now and from now on as far as it
          // goes; where another piece holds it further on, this piece is cut there.
          bool free_so_far = true;
          std::size_t cut = forward ? p.end : p.first;
          if (forward) {
            for (std::size_t g = p.first; g <= frame && free_so_far; ++g)
              free_so_far = holder[g * stride + a] < 0;
            for (std::size_t g = frame + 1; g < p.end; ++g)
              if (holder[g * stride + a] >= 0) {
                cut = g;
                break;
              }
          } else {
            for (std::size_t g = frame; g < p.end && free_so_far; ++g)
              free_so_far = holder[g * stride + a] < 0;
            for (std::size_t g = frame; g-- > p.first;)
              if (holder[g * stride + a] >= 0) {
                cut = g + 1;
                break;
              }
          }
          if (!free_so_far) continue;
          const bool whole = forward ? cut == p.end : cut == p.first;
          const double rr = std::max(r, 0.0) / o.max_distance_residual;
          cost[i * n + j] = 0.5 * (d / gate) * (d / gate) + 0.5 * rr * rr + (whole ? 0.0 : 0.05);
          cut_at[i * n + j] = cut;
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
        if (j < nf && cost[i * n + j] < kForbidden) {
          // Cut where another piece holds the label; the rest stays unlabelled.
          const std::size_t cut = cut_at[i * n + j];
          Piece& p = set.pieces[starting[i]];
          if (forward && cut < p.end) {
            Piece rest = p;
            rest.first = cut;
            rest.offset = p.offset + (cut - p.first);
            p.end = cut;
            set.pieces.push_back(rest);
          } else if (!forward && cut > p.first) {
            Piece rest = p;
            rest.end = cut;
            p.offset += cut - p.first;
            p.first = cut;
            set.pieces.push_back(rest);
          }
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
                         const OnlineOptions& options, std::size_t* splits) {
  std::size_t ignored = 0;
  if (splits == nullptr) splits = &ignored;
  const std::size_t stride = label_count + (options.create_labels ? set.pieces.size() + 1 : 0);
  // Pair statistics over at most ~1,500 frames of a long take (they describe rigidity, which
  // needs many poses, not every frame).
  const std::size_t stats_step = std::max<std::size_t>(1, set.frames / 1500);
  Online on{set, label_count, options, stride, stats_step, {}, {}, {},   {},
            {},  {},          {},      {},     {},         {}, {}, false};
  on.holder.assign(set.frames * stride, kNone);
  on.held.assign(label_count, 0);
  on.last_frame.assign(label_count, seed_frame);
  on.last_pos.assign(label_count, math::Vec3::Zero());
  on.known.assign(label_count, 0);
  for (std::size_t i = 0; i < set.pieces.size(); ++i)
    if (set.pieces[i].label >= 0) on.hold(i, static_cast<std::size_t>(set.pieces[i].label), false);
  on.compute_stats();
  on.reference.assign(label_count, math::Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  for (std::size_t a = 0; a < label_count; ++a) {
    if (const math::Vec3* p = on.at(seed_frame, a))
      on.reference[a] = *p;
    else if (a < seed_positions.size())
      on.reference[a] = seed_positions[a];
  }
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
    if (options.split_residual > 0.0) *splits += on.split_inconsistent();
    if (options.fill_residual > 0.0) on.fill_by_shape();
    if (options.exclusion_m > 0.0) on.fill_by_exclusion();
  }
  if (options.geometry_gate_m > 0.0)
    for (std::size_t repeat = 0; repeat < options.geometry_rounds; ++repeat) {
      std::size_t taken = on.relabel_by_geometry();
      if (options.geometry_extend) taken += on.extend_by_track();
      if (taken == 0) break;
    }
  return on.labels;
}

}  // namespace kinema::mocap::detail
