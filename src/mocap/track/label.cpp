#include "kinema/mocap/track/label.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <string>

#include <Eigen/Eigenvalues>

#include "assignment.hpp"
#include "pieces.hpp"

#include "kinema/math/rigid_transform.hpp"
#include "kinema/mocap/track/clusters.hpp"
#include "kinema/mocap/track/runs.hpp"

namespace kinema::mocap {

core::Result<void> LabelOptions::validate() const {
  if (seed_stride < 1)
    return core::invalid_argument("LabelOptions::seed_stride must be at least 1");
  if (!(seed_accept_m > 0.0) || !std::isfinite(seed_accept_m))
    return core::invalid_argument("LabelOptions::seed_accept_m must be positive and finite");
  if (!(seed_majority > 0.5 && seed_majority <= 1.0))
    return core::invalid_argument("LabelOptions::seed_majority must be in (0.5, 1]");
  if (min_piece < 1) return core::invalid_argument("LabelOptions::min_piece must be at least 1");
  if (min_unnamed < 1)
    return core::invalid_argument("LabelOptions::min_unnamed must be at least 1");
  return core::ok();
}

namespace {

constexpr double kBig = 1e6;

struct Aligner {
  std::vector<math::Vec3> model;         // template positions (finite ones)
  std::vector<std::size_t> model_label;  // their labels
  math::Vec3 model_centroid = math::Vec3::Zero();
  math::Vec3 up = math::Vec3::UnitZ();  // the template's longest axis
  std::vector<math::Vec3> data;
  std::vector<std::uint32_t> data_piece;
  // ICP buffers
  std::vector<std::pair<double, std::size_t>> nearest;  // per model point: distance, data index
  std::vector<math::Vec3> from, to;
  std::vector<double> order;

  // The points of the pieces seen at frame `f` become the data (with their pieces); returns
  // how many there are. Both seeds (the template's pose and another pose) align to these.
  std::size_t gather(const detail::PieceSet& set, const detail::FrameIndex& index, std::size_t f) {
    data.clear();
    data_piece.clear();
    for (std::size_t e = index.frame_start[f]; e < index.frame_start[f + 1]; ++e) {
      const std::uint32_t piece = index.entries[e];
      data.push_back(set.at(set.pieces[piece], f));
      data_piece.push_back(piece);
    }
    return data.size();
  }

  // Nearest data point of each model point under `t`.
  void match(const math::RigidTransform& t) {
    nearest.resize(model.size());
    for (std::size_t i = 0; i < model.size(); ++i) {
      const math::Vec3 p = t.apply(model[i]);
      double best = std::numeric_limits<double>::infinity();
      std::size_t arg = 0;
      for (std::size_t j = 0; j < data.size(); ++j) {
        const double d = (data[j] - p).squaredNorm();
        if (d < best) {
          best = d;
          arg = j;
        }
      }
      nearest[i] = {std::sqrt(best), arg};
    }
  }

  // Trimmed ICP from `t`; returns the number of model points within `accept` at the end.
  std::size_t icp(math::RigidTransform& t, double accept, int iterations) {
    for (int it = 0; it < iterations; ++it) {
      match(t);
      order.clear();
      for (const auto& n : nearest) order.push_back(n.first);
      std::sort(order.begin(), order.end());
      const double cut = order[std::min(order.size() - 1, (order.size() * 7) / 10)];
      from.clear();
      to.clear();
      for (std::size_t i = 0; i < model.size(); ++i) {
        if (nearest[i].first > cut) continue;
        from.push_back(model[i]);
        to.push_back(data[nearest[i].second]);
      }
      if (from.size() < 3) break;
      const math::RigidFit fit = math::fit_rigid_transform(from, to);
      const double change = math::translation_distance(fit.b_from_a, t);
      t = fit.b_from_a;
      if (change < 1e-5 && it > 2) break;
    }
    match(t);
    std::size_t close = 0;
    for (const auto& n : nearest) close += n.first < accept ? 1 : 0;
    return close;
  }

  math::RigidTransform search(double accept, std::size_t& close) {
    math::Vec3 centroid = math::Vec3::Zero();
    for (const auto& d : data) centroid += d;
    centroid /= static_cast<double>(data.size());
    math::RigidTransform best;
    close = 0;
    constexpr int kTurns = 12;
    for (int k = 0; k < kTurns; ++k) {
      math::RigidTransform t;
      t.rotation = math::Quat(Eigen::AngleAxisd(2.0 * std::numbers::pi * k / kTurns, up));
      t.translation = centroid - t.rotation * model_centroid;
      const std::size_t c = icp(t, accept, 30);
      if (c > close) {
        close = c;
        best = t;
      }
    }
    return best;
  }
};

// A long piece still unlabelled (a marker whose label was never followed long enough to have
// partners of its own) takes the one label free over all of it whose template distances to the
// labels its rigid partners in the take carry (rigid_clusters of the tracked columns) agree:
// two or more within 1.5 cm and none off by more; no other free label may qualify.
void label_by_template_pairs(const MarkerTrajectories& tracked, const LabelTemplate& tmpl,
                             detail::PieceSet& set) {
  constexpr std::size_t kMinPiece = 30;
  constexpr double kAgree = 0.015;
  const std::size_t frames = set.frames;
  const std::size_t columns = tracked.markers.size();
  const std::size_t L = tmpl.labels.size();
  const auto rigid = rigid_clusters(
      tracked, {.max_spread_m = kAgree, .min_common = kMinPiece, .min_samples = kMinPiece});
  if (!rigid || rigid->pairs.empty()) return;
  std::vector<std::vector<std::pair<std::size_t, double>>> partners_of(columns);
  for (const RigidPair& p : rigid->pairs) {
    partners_of[p.a].emplace_back(p.b, p.mean_m);
    partners_of[p.b].emplace_back(p.a, p.mean_m);
  }
  std::vector<std::vector<std::uint32_t>> pieces_of(columns);
  std::vector<std::int32_t> held(frames * L, -1);
  std::vector<std::uint32_t> order;
  for (std::size_t i = 0; i < set.pieces.size(); ++i) {
    const detail::Piece& p = set.pieces[i];
    pieces_of[static_cast<std::size_t>(p.group)].push_back(static_cast<std::uint32_t>(i));
    if (p.label >= 0)
      for (std::size_t f = p.first; f < p.end; ++f)
        held[f * L + static_cast<std::size_t>(p.label)] = static_cast<std::int32_t>(i);
    else if (p.size() >= kMinPiece)
      order.push_back(static_cast<std::uint32_t>(i));
  }
  std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
    return set.pieces[x].size() > set.pieces[y].size();
  });
  std::vector<std::pair<std::size_t, double>> known;  // partner's label, mean distance
  for (const std::uint32_t i : order) {
    detail::Piece& p = set.pieces[i];
    // The label each rigid partner carries over this piece's frames (one label only).
    known.clear();
    for (const auto& [d, mean] : partners_of[static_cast<std::size_t>(p.group)]) {
      std::int32_t label = -1;
      std::size_t overlap = 0;
      bool mixed = false;
      for (const std::uint32_t k : pieces_of[d]) {
        const detail::Piece& q = set.pieces[k];
        const std::size_t from = std::max(p.first, q.first);
        const std::size_t to = std::min(p.end, q.end);
        if (q.label < 0 || to <= from) continue;
        if (label >= 0 && label != q.label) mixed = true;
        label = q.label;
        overlap += to - from;
      }
      if (!mixed && label >= 0 && overlap >= kMinPiece / 3)
        known.emplace_back(static_cast<std::size_t>(label), mean);
    }
    if (known.size() < 2) continue;
    std::size_t qualified = 0;
    std::size_t chosen = 0;
    for (std::size_t a = 0; a < L && qualified < 2; ++a) {
      if (!is_valid_sample(tmpl.positions[a])) continue;
      bool free = true;
      for (std::size_t f = p.first; f < p.end && free; ++f) free = held[f * L + a] < 0;
      if (!free) continue;
      std::size_t agree = 0;
      std::size_t disagree = 0;
      for (const auto& [b, mean] : known) {
        if (b == a || !is_valid_sample(tmpl.positions[b])) continue;
        const double d = (tmpl.positions[a] - tmpl.positions[b]).norm();
        (std::abs(d - mean) <= kAgree ? agree : disagree) += 1;
      }
      if (agree >= 2 && disagree == 0) {
        ++qualified;
        chosen = a;
      }
    }
    if (qualified != 1) continue;
    p.label = static_cast<std::int32_t>(chosen);
    for (std::size_t f = p.first; f < p.end; ++f)
      held[f * L + chosen] = static_cast<std::int32_t>(i);
  }
}

}  // namespace

core::Result<LabelResult> label_markers(const MarkerTrajectories& tracked,
                                        const LabelTemplate& label_template,
                                        const LabelOptions& options) {
  if (auto ok = options.validate(); !ok) return ok.error();
  if (auto ok = tracked.validate(); !ok) return ok.error();
  if (auto ok = label_template.validate(); !ok) return ok.error();
  const std::size_t frames = tracked.frame_count();
  const std::size_t columns = tracked.markers.size();
  const std::size_t L = label_template.labels.size();

  // Pieces: the runs of every column.
  detail::PieceSet set;
  set.frames = frames;
  std::size_t input_points = 0;
  for (std::size_t c = 0; c < columns; ++c) {
    for (const FrameRange& run : valid_runs(tracked, c)) {
      detail::Piece p;
      p.first = run.first;
      p.end = run.end;
      p.offset = set.positions.size();
      p.group = static_cast<std::int32_t>(c);
      for (std::size_t f = run.first; f < run.end; ++f) {
        set.positions.push_back(tracked.at(f, c));
        set.sources.push_back(f * columns + c);
      }
      input_points += run.size();
      set.pieces.push_back(p);
    }
  }
  LabelResult result;
  result.pieces = set.pieces.size();

  // Seeds: votes of the whole-body template alignment.
  Aligner aligner;
  for (std::size_t a = 0; a < L; ++a) {
    if (!is_valid_sample(label_template.positions[a])) continue;
    aligner.model.push_back(label_template.positions[a]);
    aligner.model_label.push_back(a);
    aligner.model_centroid += label_template.positions[a];
  }
  aligner.model_centroid /= static_cast<double>(aligner.model.size());
  {
    math::Mat3 cov = math::Mat3::Zero();
    for (const auto& p : aligner.model)
      cov += (p - aligner.model_centroid) * (p - aligner.model_centroid).transpose();
    Eigen::SelfAdjointEigenSolver<math::Mat3> eig(cov);
    aligner.up = eig.eigenvectors().col(2);
  }
  const detail::FrameIndex index = detail::index_frames(set);
  std::vector<std::uint32_t> votes(set.pieces.size() * L, 0);
  std::vector<std::uint32_t> vote_total(set.pieces.size(), 0);
  math::RigidTransform alignment;
  bool aligned = false;
  std::vector<double> cost;
  std::vector<std::size_t> column_of_row;
  detail::AssignmentBuffers buffers;
  const std::size_t n_model = aligner.model.size();
  std::size_t best_frame = 0;
  std::size_t best_matches = 0;
  math::RigidTransform best_alignment;
  for (std::size_t f = 0; f < frames; f += options.seed_stride) {
    if (aligner.gather(set, index, f) < 3) continue;
    std::size_t close = 0;
    if (aligned) close = aligner.icp(alignment, options.seed_accept_m, 15);
    if (!aligned || 2 * close < std::min(n_model, aligner.data.size())) {
      alignment = aligner.search(options.seed_accept_m, close);
      aligned = 2 * close >= std::min(n_model, aligner.data.size());
      if (!aligned) continue;
    }
    // One-to-one matching of the aligned template and the frame's points.
    const std::size_t nd = aligner.data.size();
    const std::size_t n = std::max(n_model, nd);
    cost.assign(n * n, kBig);
    for (std::size_t i = 0; i < n_model; ++i) {
      const math::Vec3 p = alignment.apply(aligner.model[i]);
      for (std::size_t j = 0; j < nd; ++j) {
        const double d = (aligner.data[j] - p).norm();
        if (d < 3.0 * options.seed_accept_m) cost[i * n + j] = d * d;
      }
    }
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        if (i >= n_model || j >= nd)
          cost[i * n + j] = 9.0 * options.seed_accept_m * options.seed_accept_m;
    column_of_row.resize(n);
    detail::solve_assignment(cost, n, column_of_row, buffers);
    std::size_t matches = 0;
    for (std::size_t i = 0; i < n_model; ++i) {
      const std::size_t j = column_of_row[i];
      if (j >= nd || cost[i * n + j] >= options.seed_accept_m * options.seed_accept_m) continue;
      ++matches;
    }
    if (matches > best_matches) {
      best_matches = matches;
      best_frame = f;
      best_alignment = alignment;
      std::fill(votes.begin(), votes.end(), 0U);
      std::fill(vote_total.begin(), vote_total.end(), 0U);
      for (std::size_t i = 0; i < n_model; ++i) {
        const std::size_t j = column_of_row[i];
        if (j >= nd || cost[i * n + j] >= options.seed_accept_m * options.seed_accept_m) continue;
        const std::uint32_t piece = aligner.data_piece[j];
        ++votes[piece * L + aligner.model_label[i]];
        ++vote_total[piece];
      }
    }
  }
  // A template in another pose (a static trial for a walk): no frame matches most of it within
  // seed_accept_m. Then every `seed_stride`-th frame is tried at every turn about the
  // template's longest axis, matched within 3 × seed_accept_m, and a template marker's match
  // counts only where the take's rigid pairs (rigid_clusters of the tracked columns) keep the
  // template's distances: one or more agree (within 1.5 cm) and none disagrees. Rigid segments
  // keep their shape whatever the pose; a half turn (left for right, front for back) changes
  // the pelvis's distances, so the frame and turn keeping the most matches win.
  if (4 * best_matches < 3 * n_model) {
    const std::size_t common = std::clamp<std::size_t>(frames / 4, 2, 30);
    const auto rigid = rigid_clusters(
        tracked, {.max_spread_m = 0.015, .min_common = common, .min_samples = common});
    std::vector<double> rigid_mean(columns * columns, std::numeric_limits<double>::quiet_NaN());
    if (rigid)
      for (const RigidPair& p : rigid->pairs)
        rigid_mean[p.a * columns + p.b] = rigid_mean[p.b * columns + p.a] = p.mean_m;
    constexpr double kAgree = 0.015;
    const double within = 3.0 * options.seed_accept_m;
    std::size_t best_kept = 0;
    std::vector<std::int32_t> matched(n_model, -1);  // data index per model point
    std::vector<char> keep(n_model, 0);
    // Every frame and turn that keeps matches: its kept (piece, label) pairs.
    std::vector<std::size_t> candidate_kept, candidate_start;
    std::vector<std::pair<std::uint32_t, std::size_t>> candidate_seeds;
    std::size_t best_candidate = 0;
    for (std::size_t f = 0; f < frames; f += options.seed_stride) {
      if (aligner.gather(set, index, f) < 3) continue;
      math::Vec3 centroid = math::Vec3::Zero();
      for (const auto& d : aligner.data) centroid += d;
      centroid /= static_cast<double>(aligner.data.size());
      const std::size_t nd = aligner.data.size();
      const std::size_t n = std::max(n_model, nd);
      constexpr int kTurns = 12;
      for (int k = 0; k < kTurns; ++k) {
        math::RigidTransform t;
        t.rotation = math::Quat(Eigen::AngleAxisd(2.0 * std::numbers::pi * k / kTurns, aligner.up));
        t.translation = centroid - t.rotation * aligner.model_centroid;
        (void)aligner.icp(t, within, 30);
        cost.assign(n * n, kBig);
        for (std::size_t i = 0; i < n_model; ++i) {
          const math::Vec3 p = t.apply(aligner.model[i]);
          for (std::size_t j = 0; j < nd; ++j) {
            const double d = (aligner.data[j] - p).norm();
            if (d < within) cost[i * n + j] = d * d;
          }
        }
        for (std::size_t i = 0; i < n; ++i)
          for (std::size_t j = 0; j < n; ++j)
            if (i >= n_model || j >= nd) cost[i * n + j] = within * within;
        column_of_row.resize(n);
        detail::solve_assignment(cost, n, column_of_row, buffers);
        for (std::size_t i = 0; i < n_model; ++i) {
          const std::size_t j = column_of_row[i];
          matched[i] =
              j < nd && cost[i * n + j] < within * within ? static_cast<std::int32_t>(j) : -1;
        }
        std::size_t kept = 0;
        for (std::size_t i = 0; i < n_model; ++i) {
          keep[i] = 0;
          if (matched[i] < 0) continue;
          const auto ci = static_cast<std::size_t>(
              set.pieces[aligner.data_piece[static_cast<std::size_t>(matched[i])]].group);
          std::size_t agree = 0;
          std::size_t disagree = 0;
          for (std::size_t q = 0; q < n_model; ++q) {
            if (q == i || matched[q] < 0) continue;
            const auto cq = static_cast<std::size_t>(
                set.pieces[aligner.data_piece[static_cast<std::size_t>(matched[q])]].group);
            const double usual = rigid_mean[ci * columns + cq];
            if (!std::isfinite(usual)) continue;
            const double d = (aligner.model[i] - aligner.model[q]).norm();
            (std::abs(usual - d) <= kAgree ? agree : disagree) += 1;
          }
          // Two rigid partners pin a marker; one only (a two-marker segment, whose ends
          // swapped keep their distance) where it also lies near the template's place.
          const bool close = cost[i * n + static_cast<std::size_t>(matched[i])] <
                             options.seed_accept_m * options.seed_accept_m;
          keep[i] = disagree == 0 && (agree >= 2 || (agree == 1 && close)) ? 1 : 0;
          kept += keep[i];
        }
        if (kept == 0) continue;
        const std::size_t candidate = candidate_kept.size();
        candidate_kept.push_back(kept);
        candidate_start.push_back(candidate_seeds.size());
        for (std::size_t i = 0; i < n_model; ++i)
          if (keep[i])
            candidate_seeds.emplace_back(aligner.data_piece[static_cast<std::size_t>(matched[i])],
                                         aligner.model_label[i]);
        if (kept > best_kept) {
          best_kept = kept;
          best_candidate = candidate;
          best_frame = f;
          best_alignment = t;
        }
      }
    }
    // The pieces' votes: every frame and turn keeping at least half as many as the best (a
    // segment posed like the template's in one frame, another segment in another).
    if (best_kept > best_matches) {
      std::fill(votes.begin(), votes.end(), 0U);
      std::fill(vote_total.begin(), vote_total.end(), 0U);
      candidate_start.push_back(candidate_seeds.size());
      for (std::size_t c = 0; c < candidate_kept.size(); ++c) {
        if (2 * candidate_kept[c] < best_kept && c != best_candidate) continue;
        for (std::size_t k = candidate_start[c]; k < candidate_start[c + 1]; ++k) {
          const auto [piece, label] = candidate_seeds[k];
          ++votes[piece * L + label];
          ++vote_total[piece];
        }
      }
    }
  }
  {
    struct Seed {
      std::uint32_t votes;
      std::uint32_t piece;
      std::uint32_t label;
    };
    std::vector<Seed> seeds;
    for (std::size_t i = 0; i < set.pieces.size(); ++i) {
      if (vote_total[i] == 0) continue;
      std::size_t best = 0;
      for (std::size_t a = 1; a < L; ++a)
        if (votes[i * L + a] > votes[i * L + best]) best = a;
      if (votes[i * L + best] < options.seed_majority * vote_total[i]) continue;
      seeds.push_back(
          {votes[i * L + best], static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(best)});
    }
    std::sort(seeds.begin(), seeds.end(),
              [](const Seed& x, const Seed& y) { return x.votes > y.votes; });
    std::vector<std::int32_t> taken(frames * L, -1);
    for (const Seed& s : seeds) {
      detail::Piece& p = set.pieces[s.piece];
      bool free = true;
      for (std::size_t f = p.first; f < p.end && free; ++f) free = taken[f * L + s.label] < 0;
      if (!free) continue;
      p.label = static_cast<std::int32_t>(s.label);
      for (std::size_t f = p.first; f < p.end; ++f) taken[f * L + s.label] = 0;
    }
  }
  // Carry the seed frame's labels along the trajectories and across their gaps.
  std::vector<math::Vec3> seed_positions(
      L, math::Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  // A label unseen at the seed frame starts where its template neighbours that are seen there
  // put it (a local rigid fit: the whole-body alignment is only as good as the pose's likeness).
  {
    std::vector<const math::Vec3*> seen_at_seed(L, nullptr);
    for (const detail::Piece& p : set.pieces)
      if (p.label >= 0 && p.first <= best_frame && best_frame < p.end)
        seen_at_seed[static_cast<std::size_t>(p.label)] = &set.at(p, best_frame);
    std::vector<std::pair<double, std::size_t>> near;
    std::vector<math::Vec3> from, to;
    for (std::size_t i = 0; i < n_model; ++i) {
      const std::size_t a = aligner.model_label[i];
      if (seen_at_seed[a] != nullptr) continue;
      near.clear();
      for (std::size_t k = 0; k < n_model; ++k) {
        const std::size_t b = aligner.model_label[k];
        if (seen_at_seed[b] != nullptr)
          near.emplace_back((aligner.model[k] - aligner.model[i]).squaredNorm(), k);
      }
      std::sort(near.begin(), near.end());
      from.clear();
      to.clear();
      for (std::size_t k = 0; k < std::min<std::size_t>(4, near.size()); ++k) {
        from.push_back(aligner.model[near[k].second]);
        to.push_back(*seen_at_seed[aligner.model_label[near[k].second]]);
      }
      const math::RigidFit fit = math::fit_rigid_transform(from, to);
      seed_positions[a] = from.size() >= 3 && !fit.degenerate
                              ? fit.b_from_a.apply(aligner.model[i])
                              : best_alignment.apply(aligner.model[i]);
    }
  }
  detail::OnlineOptions online;
  online.geometry_gate_m = 0.015;
  online.geometry_refine_m = 0.06;
  online.geometry_shape_partners = 6;
  online.geometry_extend = true;
  online.geometry_rounds = 10;
  std::size_t splits = 0;
  (void)detail::label_online(set, L, best_frame, seed_positions, online, &splits);
  result.swaps_repaired = splits;
  label_by_template_pairs(tracked, label_template, set);
  for (detail::Piece& p : set.pieces)
    if (p.size() < options.min_piece) p.label = -1;

  // Output: the template's names, then one T column per input column with unlabelled pieces
  // (of min_unnamed samples or more in all).
  std::vector<std::int32_t> unnamed_of(columns, -1);
  std::vector<std::string> names = label_template.labels;
  std::vector<std::size_t> label_samples(L, 0);
  std::vector<std::size_t> unnamed_samples(columns, 0);
  for (const detail::Piece& p : set.pieces)
    if (p.label < 0) unnamed_samples[static_cast<std::size_t>(p.group)] += p.size();
  for (const detail::Piece& p : set.pieces) {
    if (p.label >= 0) {
      label_samples[static_cast<std::size_t>(p.label)] += p.size();
      continue;
    }
    if (unnamed_samples[static_cast<std::size_t>(p.group)] < options.min_unnamed) continue;
    auto& u = unnamed_of[static_cast<std::size_t>(p.group)];
    if (u < 0) {
      u = static_cast<std::int32_t>(names.size());
      names.push_back(fmt::format("T{}", names.size() - L + 1));
    }
  }
  // A template name may already be taken by a T… name: keep the template's, rename ours.
  MarkerTrajectories out = make_trajectories(names, frames, tracked.frame_rate);
  out.times = tracked.times;
  std::size_t named_points = 0;
  for (const detail::Piece& p : set.pieces) {
    if (p.label < 0 && unnamed_of[static_cast<std::size_t>(p.group)] < 0) continue;  // left out
    const std::size_t c =
        p.label >= 0 ? static_cast<std::size_t>(p.label)
                     : static_cast<std::size_t>(unnamed_of[static_cast<std::size_t>(p.group)]);
    for (std::size_t f = p.first; f < p.end; ++f) out.at(f, c) = set.at(p, f);
    if (p.label >= 0) named_points += p.size();
  }
  for (std::size_t a = 0; a < L; ++a) result.labelled += label_samples[a] > 0 ? 1 : 0;
  result.unnamed = names.size() - L;
  result.unlabelled_points = input_points - named_points;
  result.trajectories = std::move(out);
  return result;
}

}  // namespace kinema::mocap
