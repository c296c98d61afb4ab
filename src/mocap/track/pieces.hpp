#pragma once
// Pieces of trajectories and their labelling by rigid-cluster geometry, shared by tracking
// (re-identification, swap repair) and template labelling. Private to mocap/track.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "kinema/math/types.hpp"

namespace kinema::mocap::detail {

/// Consecutive frames [first, end) of one marker as the tracker followed it, without a break;
/// positions at offset … offset + size − 1 of PieceSet::positions.
struct Piece {
  std::size_t first = 0;
  std::size_t end = 0;
  std::size_t offset = 0;
  std::int32_t label = -1;  ///< −1: none.
  std::int32_t group = -1;  ///< The trajectory (tracker column) it came from.
  [[nodiscard]] std::size_t size() const noexcept { return end - first; }
};

struct PieceSet {
  std::size_t frames = 0;
  std::vector<Piece> pieces{};
  std::vector<math::Vec3> positions{};  ///< Metres, pieces' samples in frame order.
  std::vector<std::size_t> sources{};   ///< Per sample: its index in the input's positions.
  [[nodiscard]] const math::Vec3& at(const Piece& p, std::size_t frame) const {
    return positions[p.offset + (frame - p.first)];
  }
};

/// Pieces of `set` present at each frame: indices in [frame_start[f], frame_start[f + 1]) of
/// `entries`.
struct FrameIndex {
  std::vector<std::size_t> frame_start{};
  std::vector<std::uint32_t> entries{};
};
[[nodiscard]] FrameIndex index_frames(const PieceSet& set);

}  // namespace kinema::mocap::detail

namespace kinema::mocap::detail {

struct OnlineOptions {
  double gate_m = 0.02;  ///< A returning marker may start this far from its prediction …
  double gate_per_frame_m = 0.0005;  ///< … plus this per frame it was unseen …
  double max_gate_m = 0.035;         ///< … at most this, and never past half the nearest other's.
  double loose_gate_m = 0.08;        ///< Gate of a prediction without three rigid partners …
  double max_distance_residual = 6.0;     ///< Near a prediction: not against partners' distances.
  double strong_distance_residual = 2.5;  ///< Within the loose gate: partners' distances agree.
  /// Frames two labels must be seen together before their distance's spread counts (a still
  /// moment makes any pair look rigid).
  std::size_t min_common = 150;
  /// After the passes, an unlabelled piece takes a free label whose rigid partners' distances
  /// it keeps this well (median over its frames); 0: no such fill.
  double fill_residual = 2.5;
  /// A labelled sample whose rigid partners' distances disagree more is split away (swap
  /// repair); 0: no splitting.
  double split_residual = 10.0;
  /// Then a piece of `exclusion_min_piece` frames or more still unlabelled takes a free label
  /// whose four least-spread partners it keeps within this mean distance deviation (metres);
  /// 0: no such fill.
  double exclusion_m = 0.08;
  std::size_t exclusion_min_piece = 30;
  /// Pieces shorter than this are taken only right at a prediction (ghosts are short-lived).
  std::size_t short_piece = 12;
  std::size_t neighbours = 4;  ///< Labelled markers whose rigid motion carries a prediction.
  double rigid_spread_m = 0.01;
  double loose_spread_m = 0.02;  ///< … and, for a label with too few of those, this.   ///< Labels
                                 ///< whose distance spreads less are preferred for it.
  /// Finally, a sample still unlabelled takes a label missing at its frame when it lies within
  /// this of where the label's rigid partners seen there put it (Kabsch from the nearest frame,
  /// within `geometry_search`, where the label and they are seen), each is the other's nearest,
  /// and nothing else lies within `geometry_unique_m` of either; 0: no such pass.
  double geometry_gate_m = 0.0;
  double geometry_unique_m = 0.03;
  std::size_t geometry_search = 400;
  double geometry_rms_m = 0.010;    ///< The partners' fit must be this good …
  double geometry_spread_m = 0.03;  ///< … and their distances to the label spread less.
  /// Where the prediction misses, it is moved (damped Gauss–Newton) to where the label's
  /// distances to `geometry_shape_partners` or more rigid partners seen there are kept best, by
  /// less than this, and tried again; 0: never.
  double geometry_refine_m = 0.0;
  std::size_t geometry_shape_partners = 6;  ///< Five let ghosts in on another corruption seed.
  /// Each round, labels are also continued along their own tracks from their ends (constant
  /// velocity; a sample within `geometry_gate_m` plus this share of the last step, at most
  /// `extend_max_gate_m`, unique within `geometry_unique_m`, not against the partners'
  /// distances).
  bool geometry_extend = false;
  double extend_gate_per_step = 0.2;
  double extend_max_gate_m = 0.025;
  std::size_t geometry_rounds = 2;  ///< The pass repeats (newly labelled samples help) this often.
  /// A label held for fewer than `short_piece` samples, unseen for longer than this, is not
  /// taken by nearness to its prediction alone.
  std::size_t stale_gap = 60;
  std::size_t max_gap = 1000000;  ///< Labels unseen longer are not resumed.
  bool create_labels = false;     ///< An unmatched piece of `min_new` samples starts a label.
  std::size_t min_new = 1;
};

/// Carries labels from `seed_frame` forward and backward in time: a labelled piece keeps its
/// label while it lasts; a piece that starts (in the direction of the pass) takes a free label
/// whose predicted position it starts near: the label's last position moved by the rigid fit of
/// its nearest labelled neighbours between the label's last frame and now (Kuhn–Munkres over
/// starting pieces and free labels). `seed_positions[a]` (NaN: none) is where label a is at the
/// seed frame when no piece holds it there. Returns the labels' count (it grows when
/// `create_labels`).
std::size_t label_online(PieceSet& set, std::size_t label_count, std::size_t seed_frame,
                         const std::vector<math::Vec3>& seed_positions,
                         const OnlineOptions& options, std::size_t* splits = nullptr);

}  // namespace kinema::mocap::detail
