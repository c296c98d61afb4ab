#pragma once
/// @file
/// Iterative inverse kinematics on any skeleton: targets for points on joints (world position
/// and/or world orientation, weighted, with priorities), solved for the pose vector q by one of
///   - Jacobian transpose (step size of Buss 2004, "Introduction to inverse kinematics ..."),
///   - pseudo-inverse (SVD, small singular values cut off),
///   - damped least squares with damping adapted to the smallest singular value
///     (Nakamura & Hanafusa 1986; Maciejewski & Klein 1988),
///   - selectively damped least squares (Buss & Kim 2005),
///   - Levenberg–Marquardt (Nielsen's damping update on the weighted squared error),
///   - cyclic coordinate descent (Wang & Chen 1991; each DOF turned by its exact 1-D optimum for
///     the weighted position and orientation error),
///   - FABRIK (Aristidou & Lasenby 2011) with per-joint bend cones, mapped back onto the joints.
///
/// Errors: position error |p − p*| (metres), orientation error the angle of R* Rᵀ (radians).
/// Joint limits always hold: each step is limit-aware (a DOF on a bound that the step would push
/// past is frozen and the step re-solved) and the pose is clamped after it. Every solve is
/// deterministic for a given seed, never returns NaN, and reports how it ended.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::ik {

/// A goal for a point on a joint. At least one of position and orientation should be set.
struct IkTarget {
  skeleton::JointId effector{};
  /// The controlled point, in the effector joint's frame (metres).
  math::Vec3 point_in_effector = math::Vec3::Zero();
  std::optional<math::Vec3> position{};     ///< World position of the point.
  std::optional<math::Quat> orientation{};  ///< World rotation world_from_effector.
  double position_weight = 1.0;             ///< Per metre.
  double orientation_weight = 1.0;          ///< Per radian (weights trade metres against radians).
  /// 0 is the highest. Lower priorities move only in the null space of higher ones (pinv, dls);
  /// the other methods scale the weights by 10⁻³ per level.
  int priority = 0;
};

/// The solvers.
enum class IkMethod { kTranspose, kPseudoInverse, kDls, kSdls, kLevenbergMarquardt, kCcd, kFabrik };

/// How a solve ended.
enum class IkStatus {
  kConverged,       ///< Every target within tolerance.
  kReachedClosest,  ///< Stopped at a stationary point of the error above tolerance (e.g.
                    ///< unreachable).
  kSingular,  ///< No step reduces the error and the Jacobian is rank-deficient (or zero: nothing
              ///< moves the target).
  kBudgetExhausted,  ///< Iterations or time ran out while still improving.
};

/// Options of a solve; every field has a default. validate() says whether a set of options fits
/// a skeleton; solve_ik takes that as a precondition.
struct IkOptions {
  IkMethod method = IkMethod::kLevenbergMarquardt;
  /// When valid, only joints on the path from `root` (included) to each effector move (nothing
  /// for an effector `root` is not an ancestor of); otherwise every joint from the effector's
  /// tree root down.
  skeleton::JointId root{};
  /// Explicit movable DOFs (velocity indices); when not empty it replaces `root`.
  std::span<const int> active_dofs{};
  double position_tolerance_m = 1e-6;       ///< Metres (skeleton units), ≥ 0.
  double orientation_tolerance_rad = 1e-6;  ///< Radians, ≥ 0.
  int max_iterations = 1000;                ///< Over all restarts, ≥ 0.
  /// Iterations before an attempt that has not converged restarts from a random pose; 0 picks
  /// 60 for pinv, dls, sdls and lm and no cap for transpose, ccd and fabrik (which restart only
  /// when they stall: less than 0.1 % progress in 10 iterations).
  int iterations_per_attempt = 0;
  int max_restarts = 40;  ///< ≥ 0.
  /// Wall-clock budget in seconds (0: none).
  double max_seconds = 0.0;
  std::uint64_t seed = 1;
  /// Largest step norm per iteration (radians/metres, > 0) for pinv, dls, transpose and the
  /// γ_max of sdls.
  double max_step = 0.7853981633974483;
  /// Base damping of dls (λ) and the starting λ of Levenberg–Marquardt (relative, ≥ 0).
  double damping = 1e-3;
  /// Null-space goals (pinv, dls, sdls, lm): pull towards `rest_pose` (position_count() values)
  /// and away from the middle-out of the limits; moves only where the targets leave freedom.
  std::span<const double> rest_pose{};
  double rest_weight = 0.0;             ///< ≥ 0.
  double limit_avoidance_weight = 0.0;  ///< ≥ 0.
  /// Animation: when not empty (dof_count() entries, radians/metres, each ≥ 0), each scalar DOF
  /// stays within ± max_change of the start pose (a joint velocity bound of max_change per frame).
  /// Ball and free joints are not bounded by it.
  std::span<const double> max_change{};

  /// Checks the options against `skeleton`: finite, non-negative tolerances, weights, damping and
  /// time budget; a positive finite max_step; non-negative iteration and restart counts;
  /// active_dofs within dof_count(); rest_pose empty or position_count() finite values;
  /// max_change empty or dof_count() values ≥ 0. Fails with kInvalidArgument naming the field.
  [[nodiscard]] core::Result<void> validate(const skeleton::Skeleton& skeleton) const;
};

/// The outcome of a solve.
struct IkResult {
  IkStatus status = IkStatus::kBudgetExhausted;
  int iterations = 0;  ///< Over all attempts.
  int restarts = 0;
  double position_error_m = 0.0;       ///< Largest over the targets, metres (skeleton units).
  double orientation_error_rad = 0.0;  ///< Largest over the targets, radians.
  /// The target Jacobian is rank-deficient at the final pose (tested for unconverged solves;
  /// false for converged ones).
  bool singular = false;
};

namespace detail {
struct IkBuffers;  // src/ik/solver.hpp
}  // namespace detail

/// The memory of iterative solves on one skeleton (the convention of docs/architecture.md, "API
/// shape": opaque, sized from the model, made by make_ik_scratch). Reusing it across solves of
/// that skeleton with the same target layout (the count of position and orientation targets and
/// the movable DOFs) makes every iteration and every solve after the first allocation-free (one
/// priority level; FABRIK's per-attempt chain buffers and strict multi-level SVDs of different
/// sizes still allocate). Move-only; one scratch per thread.
class IkScratch {
 public:
  IkScratch(IkScratch&&) noexcept;
  IkScratch& operator=(IkScratch&&) noexcept;
  IkScratch(const IkScratch&) = delete;
  IkScratch& operator=(const IkScratch&) = delete;
  ~IkScratch();

 private:
  explicit IkScratch(std::unique_ptr<detail::IkBuffers> buffers) noexcept;
  friend IkScratch make_ik_scratch(const skeleton::Skeleton& skeleton);
  friend IkResult solve_ik(const skeleton::Skeleton& skeleton, std::span<const IkTarget> targets,
                           std::span<double> q, const IkOptions& options, IkScratch& scratch);
  std::unique_ptr<detail::IkBuffers> buffers_;
};

/// A scratch for solves on `skeleton`: its per-joint and per-DOF buffers allocated now, the
/// Jacobian-sized ones on the first solve of a target layout. Cost: O(joints + DOFs) memory.
[[nodiscard]] IkScratch make_ik_scratch(const skeleton::Skeleton& skeleton);

/// Solves for q (in: the start pose, also the warm start in animation; out: the best pose found,
/// within limits). Preconditions (KINEMA_ASSERT): q.size() == position_count(), every effector a
/// valid joint, weights finite and ≥ 0, options.validate(skeleton) succeeds, `scratch` made by
/// make_ik_scratch for this skeleton (or one with the same joint, value and DOF counts).
/// Non-finite target values give kSingular and leave q unchanged.
/// Cost per iteration: one forward kinematics and one Jacobian (O(joints + targets · DOFs)) plus a
/// dense solve in the active DOFs (O(n³) for SVD-based methods).
IkResult solve_ik(const skeleton::Skeleton& skeleton, std::span<const IkTarget> targets,
                  std::span<double> q, const IkOptions& options, IkScratch& scratch);
/// The same with a scratch of its own (allocates on every call: pass a scratch in loops).
IkResult solve_ik(const skeleton::Skeleton& skeleton, std::span<const IkTarget> targets,
                  std::span<double> q, const IkOptions& options = {});

/// Position and orientation error of one target at pose world transforms `world`.
struct TargetError {
  double position_m = 0.0;       ///< Metres (0 without a position target).
  double orientation_rad = 0.0;  ///< Radians (0 without an orientation target).
};
[[nodiscard]] TargetError target_error(std::span<const math::RigidTransform> world,
                                       const IkTarget& target);

/// "converged", "reached_closest", "singular", "budget_exhausted".
[[nodiscard]] std::string_view to_string(IkStatus status) noexcept;
/// The inverse of to_string(IkStatus); fails with kParse listing the names.
[[nodiscard]] core::Result<IkStatus> parse_ik_status(std::string_view name);
/// "transpose", "pinv", "dls", "sdls", "lm", "ccd", "fabrik".
[[nodiscard]] std::string_view to_string(IkMethod method) noexcept;
/// The inverse of to_string(IkMethod); fails with kParse listing the names.
[[nodiscard]] core::Result<IkMethod> parse_ik_method(std::string_view name);

}  // namespace kinema::ik
