#pragma once
/// @file
/// Marker inverse kinematics on an OpenSim model (skeleton::OsimModel), frame by frame: the
/// coordinates q that minimise OpenSim's IK objective
///   Σᵢ wᵢ ‖xᵢ − x̂ᵢ(q)‖² + Σ_c w_c (q_c − q̂_c)²
/// (xᵢ the measured marker i in ground, x̂ᵢ(q) the model's, wᵢ its weight; q̂_c a coordinate task's
/// target) subject to the model's constraints: locked coordinates stay at their value, clamped ones
/// within their range, enforced couplers hold (the solve runs over the independent coordinates, the
/// dependent ones follow through the coupler's function and its derivative), and, optionally, a
/// floor: contact points stay on or above a plane. Levenberg–Marquardt over the analytic Jacobians
/// (skeleton's osim_coordinate_motions); each step is a small convex QP (the damped Gauss–Newton
/// model under the linearised floor and the bounds) solved by an active set, so the floor is a
/// constraint inside the solve, not a clamp afterwards. A take is solved warm-started frame after
/// frame, the first from a start turned to face the markers, with a restart when the error jumps.
/// Ground frame of the model, metres, radians, seconds.
#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/skeleton/osim_model.hpp"

namespace kinema::fit {

/// A coordinate task: pulls q[coordinate] towards `target` (radians or metres) with `weight`.
struct IkCoordinateTask {
  skeleton::OsimCoordinateId coordinate{};
  double weight = 0.0;  ///< ≥ 0, per radian² or metre².
  double target = 0.0;
};

/// A point fixed in a body that must stay on or above the floor.
struct FloorContact {
  skeleton::OsimBodyId body{};
  math::Vec3 point_in_body = math::Vec3::Zero();  ///< Metres.
};

/// The floor plane {p : normal · p = height} in ground; contacts keep normal · p ≥ height.
struct FloorPlane {
  math::Vec3 normal = math::Vec3::UnitY();  ///< Unit, in ground: "up".
  double height = 0.0;                      ///< Metres along the normal.
  std::vector<FloorContact> contacts{};
};

/// Options of marker IK.
struct MarkerIkOptions {
  /// Per model marker, its weight (≥ 0; 0 leaves it out). Empty: every marker weighs 1.
  std::vector<double> marker_weights{};
  std::vector<IkCoordinateTask> coordinate_tasks{};
  std::optional<FloorPlane> floor{};
  int max_iterations = 100;  ///< Levenberg–Marquardt iterations per frame (> 0).
  /// Convergence: the step's largest change of a coordinate (radians or metres) below this, or
  /// an accepted step that lowers the objective by less than objective_tolerance times it (with
  /// every contact on or above the floor).
  double step_tolerance = 1e-7;
  double objective_tolerance = 1e-9;
  /// Restart guard of a take: a warm-started frame whose objective exceeds `restart_ratio` times
  /// the lowest objective of the `restart_window` frames before it (and `restart_floor`) is
  /// solved again from the default pose with the root joint's coordinates of the previous frame;
  /// the better of the two is kept. ≥ 1.
  /// The window catches a slow drift into a worse basin as well as a jump.
  double restart_ratio = 1.5;
  int restart_window = 10;      ///< Frames (≥ 1).
  double restart_floor = 1e-4;  ///< Objective below which no restart is tried (≥ 0).
  /// Temporal smoothing of a take (solve_marker_ik only; ≥ 0, 0: off): from its third frame on,
  /// every free coordinate adds acceleration_weight · (q_t − 2 q_{t−1} + q_{t−2})² to the frame's
  /// objective, the second difference over the window of the frame and the two solved before it
  /// (per radian² or metre²; causal, so it lags a fast motion slightly).
  double acceleration_weight = 0.0;

  /// Fails with kInvalidArgument naming the field: marker_weights neither empty nor one per model
  /// marker, a weight negative or not finite, a coordinate task on a coordinate the model lacks or
  /// with a negative or non-finite weight or target, a floor normal not unit (within 1e-6) or a
  /// height not finite, a contact on a body the model lacks or a point not finite, iterations not
  /// positive, tolerances not finite and positive, the restart settings out of range (ratio < 1,
  /// floor < 0, window < 1), or an acceleration_weight negative or not finite.
  [[nodiscard]] core::Result<void> validate(const skeleton::OsimModel& model) const;
};

/// The outcome of one frame.
struct MarkerIkFrame {
  double objective = 0.0;  ///< Σ wᵢ‖eᵢ‖² + Σ w_c (q_c − q̂_c)² at the solution.
  double total_squared_error = 0.0;  ///< Σ ‖eᵢ‖² over the weighted markers seen (m²), as OpenSim.
  double rms_error = 0.0;            ///< √(Σ‖eᵢ‖² / count) (m); 0 when no marker is seen.
  double max_error = 0.0;            ///< Largest ‖eᵢ‖ (m).
  std::size_t markers_used = 0;  ///< Weighted markers seen in the frame.
  int iterations = 0;
  bool converged = false;        ///< The step fell below step_tolerance within max_iterations.
  bool restarted = false;        ///< The restart guard re-solved it (see restart_ratio).
  std::size_t floor_active = 0;  ///< Contacts on the floor (within 1e-6 m) at the solution.
  double floor_violation = 0.0;  ///< Largest depth of a contact below the floor (m), ≥ 0.
};

namespace detail {
struct MarkerIkBuffers;  // src/fit/marker_ik.cpp
}  // namespace detail

/// The memory of marker IK on one model (docs/architecture.md, "one scratch convention"): made by
/// make_marker_ik_scratch, it makes every frame's solve allocation-free. Move-only; one per thread.
class MarkerIkScratch {
 public:
  MarkerIkScratch(MarkerIkScratch&&) noexcept;
  MarkerIkScratch& operator=(MarkerIkScratch&&) noexcept;
  MarkerIkScratch(const MarkerIkScratch&) = delete;
  MarkerIkScratch& operator=(const MarkerIkScratch&) = delete;
  ~MarkerIkScratch();

  /// The buffers (for the solver in src/fit; opaque elsewhere).
  [[nodiscard]] detail::MarkerIkBuffers& buffers() noexcept { return *buffers_; }

 private:
  explicit MarkerIkScratch(std::unique_ptr<detail::MarkerIkBuffers> buffers) noexcept;
  friend MarkerIkScratch make_marker_ik_scratch(const skeleton::OsimModel& model,
                                                const MarkerIkOptions& options);
  std::unique_ptr<detail::MarkerIkBuffers> buffers_;
};

/// A scratch for solves on `model` with `options` (the free coordinates, the constraint rows and
/// the Jacobian sized now). Precondition: options.validate(model) succeeds.
[[nodiscard]] MarkerIkScratch make_marker_ik_scratch(const skeleton::OsimModel& model,
                                                     const MarkerIkOptions& options);

/// Solves one frame. `markers_in_ground`: per model marker its measured position (metres, ground;
/// NaN, or weight 0, leaves it out). `q`: in, the start (a warm start: the previous frame's
/// solution); out, the solution, with locked coordinates at their value (q's own entries), clamped
/// ones in range and couplers applied. Preconditions (KINEMA_ASSERT): spans sized to the model,
/// `scratch` made for this model and options. Never fails: a frame with no marker keeps the
/// coordinate tasks' optimum from the start; MarkerIkFrame says whether it converged. Cost per
/// iteration: one FK, the coordinate motions, one 3 × n Jacobian per marker and a dense k × k
/// solve per active-set step (k free coordinates). No allocation.
MarkerIkFrame solve_marker_ik_frame(const skeleton::OsimModel& model,
                                    std::span<const math::Vec3> markers_in_ground,
                                    std::span<double> q, const MarkerIkOptions& options,
                                    MarkerIkScratch& scratch);

/// A solved take.
struct MarkerIkTake {
  std::vector<std::size_t> frames{};  ///< The trajectories' frame of each solved frame.
  std::vector<double> times{};        ///< Seconds, per solved frame.
  /// Row-major: times.size() × coordinates (radians, metres).
  std::vector<double> q{};
  std::vector<MarkerIkFrame> reports{};  ///< Per solved frame.
  /// Row-major: times.size() × model markers, every model marker in ground at the solution.
  std::vector<math::Vec3> model_markers{};
  std::size_t restarts = 0;  ///< Frames the restart guard re-solved.
  /// Model markers with a weight that no data column names (left out of every frame).
  std::vector<std::string> unmatched_markers{};
};

/// Solves every frame of `trajectories` whose time lies in `time_range` (seconds, inclusive, half
/// a frame of slack; all frames when empty): data columns matched to model markers by name
/// (match_markers), the first frame from the root start, then each from the previous one, with
/// the restart guard. The root start: the default pose with the root joint's rotation nearest the
/// model's up tried at eight headings (π/4 apart), the root joint alone fitted for each, the best
/// kept (the default pose when the root has no such rotation). Fails with kInvalidArgument when the
/// trajectories or the options do not validate, no weighted model marker has a data column, or no
/// frame lies in the range.
[[nodiscard]] core::Result<MarkerIkTake> solve_marker_ik(
    const skeleton::OsimModel& model, const mocap::MarkerTrajectories& trajectories,
    const MarkerIkOptions& options,
    std::optional<std::pair<double, double>> time_range = std::nullopt);

/// The model's "up": −gravity, normalised (Y for OpenSim models); +Y when gravity is zero.
[[nodiscard]] math::Vec3 model_up(const skeleton::OsimModel& model) noexcept;

/// The default contact points: every model marker fixed (through its frame) to a foot body — a
/// body whose name starts with "calcn", "toes" or "foot" (case-insensitive), as OpenSim's models
/// name them — at its place in that body. Empty when the model has none.
[[nodiscard]] std::vector<FloorContact> default_floor_contacts(const skeleton::OsimModel& model);

/// A floor fitted to the data ("auto"): normal `up`, height the lowest up-coordinate of the foot
/// markers (the model markers default_floor_contacts uses) seen in trajectories' frames
/// [first_frame, end_frame) — a static trial or a take's first frames —, with those markers as the
/// contacts. Fails with kInvalidArgument when the model has no foot marker, the range is empty or
/// out of the take, or no foot marker is seen there.
[[nodiscard]] core::Result<FloorPlane> fit_floor(const skeleton::OsimModel& model,
                                                 const mocap::MarkerTrajectories& trajectories,
                                                 std::size_t first_frame, std::size_t end_frame,
                                                 const math::Vec3& up);

}  // namespace kinema::fit
