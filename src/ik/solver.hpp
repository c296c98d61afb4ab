#pragma once
// Private to the ik module: the iterative solver behind solve_ik and the memory it works in.
//   solve.cpp           the public functions, set-up, evaluation, limits and the restart loop
//   jacobian_steps.cpp  transpose, pseudo-inverse, DLS, SDLS and Levenberg–Marquardt attempts
//   ccd.cpp             cyclic coordinate descent attempts
//   fabrik.cpp          FABRIK attempts
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <variant>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/SVD>

#include "kinema/ik/solve.hpp"
#include "kinema/math/random_rotation.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::ik::detail {

/// Everything a solve writes, kept between solves (what IkScratch owns). The vectors are resized
/// by Solver::prepare; make_ik_scratch allocates the per-joint and per-DOF ones up front.
struct IkBuffers {
  // The counts of the skeleton the scratch was made for (checked by solve_ik).
  std::size_t joint_count = 0;
  std::size_t position_count = 0;
  std::size_t dof_count = 0;

  std::vector<math::RigidTransform> world;
  std::vector<double> q, best, trial, start, step, lower, upper;
  std::vector<int> dofs, position_of_dof;
  std::vector<std::uint8_t> frozen;
  Eigen::MatrixXd jacobian, jacobian_trial, normal, projector, work;
  Eigen::VectorXd error, error_trial, weights, delta, gradient, rhs;
  Eigen::Matrix<double, 6, Eigen::Dynamic> block;
  Eigen::MatrixXd level_jacobian, projected;
  Eigen::VectorXd level_error, u_error, scaled, part, goal, temp, candidate, alternative;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd;
  Eigen::LLT<Eigen::MatrixXd> llt;
  // FABRIK: the joints of one target's chain, their points and the bone lengths between them.
  std::vector<skeleton::JointId> chain;
  std::vector<math::Vec3> points;
  std::vector<double> lengths;
  // Solver::prepare: which joints the targets move, and the per-row weights and levels.
  std::vector<std::uint8_t> moves;
  std::vector<double> row_weight, row_energy_scale;
  std::vector<int> row_level;
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// Why an attempt stopped.
enum class Stop { kConverged, kStationary, kStuck, kStalled, kBudget };

/// Turning a DOF by θ moves a point by R(θ) about the DOF's axis; with its Jacobian column
/// [linear; axis] (linear = axis × (p − o)) and the wanted displacement e, the squared distance to
/// the goal is minimised where a cos θ + b sin θ is largest: θ = atan2(b, a).
struct Harmonic {
  double a = 0.0;
  double b = 0.0;
};
[[nodiscard]] inline Harmonic point_harmonic(const math::Vec3& linear, const math::Vec3& axis,
                                             const math::Vec3& e) {
  const math::Vec3 perpendicular = linear.cross(axis);  // the point's offset from the axis
  return {perpendicular.squaredNorm() + e.dot(perpendicular), e.dot(linear)};
}

/// One solve: the targets, the options and the buffers, borrowed for the call.
class Solver {
 public:
  using Clock = std::chrono::steady_clock;

  Solver(const skeleton::Skeleton& s, std::span<const IkTarget> targets, const IkOptions& o,
         IkBuffers& w)
      : s_(s), targets_(targets), o_(o), w_(w), rng_(o.seed) {}

  IkResult run(std::span<double> q);

 private:
  // Set-up (solve.cpp).
  void prepare(std::span<const double> q);
  void collect_dofs();
  void prepare_box(std::span<const double> q);
  void prepare_rows();
  // Evaluation at a pose: FK, weighted residual into `error`, the largest unweighted errors.
  double evaluate(std::span<const double> q, Eigen::VectorXd& error, TargetError& worst);
  void fill_jacobian(std::span<const double> q, Eigen::MatrixXd& jacobian);
  bool within_tolerance(const TargetError& e) const {
    return e.position_m <= o_.position_tolerance_m &&
           e.orientation_rad <= o_.orientation_tolerance_rad;
  }
  // Steps and limits (solve.cpp).
  void apply(std::span<const double> q, const Eigen::VectorXd& delta, std::span<double> out);
  // The limits and the max_change box of the active scalar DOFs, cones included.
  void clamp_box(std::span<double> q) const;
  // Moves one DOF by `amount` (within the limits) and refreshes the world transforms.
  void step_one_dof(int dof, double amount);
  void randomise(std::span<double> q);
  // The attempt the method runs from w_.q; returns why it stopped.
  Stop attempt(TargetError& worst, double& energy);
  // The result for the best pose w_.best (the status from how its attempt ended).
  void report(Stop best_stop, IkResult& result);
  // True when a target holds a non-finite value or a zero orientation (no solve is attempted).
  bool has_degenerate_target() const;

  // The Jacobian methods (jacobian_steps.cpp).
  void freeze_outward(std::span<const double> q, const Eigen::VectorXd& delta,
                      Eigen::MatrixXd& jacobian);
  void null_space_goal(std::span<const double> q, Eigen::VectorXd& z) const;
  void step_transpose(const Eigen::MatrixXd& j, const Eigen::VectorXd& e, Eigen::VectorXd& delta);
  void step_svd(const Eigen::MatrixXd& j, const Eigen::VectorXd& e, Eigen::VectorXd& delta,
                bool damped, std::span<const double> q, bool level_zero_only = false);
  void step_sdls(const Eigen::MatrixXd& j, const Eigen::VectorXd& e, Eigen::VectorXd& delta,
                 std::span<const double> q);
  void clamp_norm(Eigen::VectorXd& delta) const {
    const double norm = delta.norm();
    if (norm > o_.max_step) delta *= o_.max_step / norm;
  }
  bool rank_deficient(const Eigen::MatrixXd& j);
  // One attempt from w_.q; returns why it stopped. `iterations` counts over attempts.
  Stop attempt_jacobian(TargetError& worst, double& energy);
  // The method's step at w_.q with limit-aware re-solves (DOFs pushed past a bound frozen).
  void limit_aware_step();
  // Backtracks the step (or, with strict priorities, the better of the full step and the highest
  // level's alone); falls back to a gradient step. True when the energy fell.
  bool accept_step(double& energy, TargetError& worst);
  Stop attempt_lm(TargetError& worst, double& energy);
  // A backtracked Jacobian-transpose step from w_.q (error and Jacobian current); on return the
  // world, error and Jacobian belong to w_.q again. True when it lowered the energy.
  bool gradient_step(double& energy, TargetError& worst);
  // Tries w_.q ⊕ delta, halving delta up to `halvings` times, and keeps the first pose with a
  // lower energy (w_.q, error, energy, worst updated). On failure w_.world holds the last trial.
  bool descend(Eigen::VectorXd& delta, int halvings, double& energy, TargetError& worst);

  // Coordinate descent (ccd.cpp).
  Stop attempt_ccd(TargetError& worst, double& energy);
  // The exact 1-D optimum of the weighted error along DOF `dof` (0 when it moves no target).
  double ccd_amount(int dof);

  // FABRIK (fabrik.cpp).
  Stop attempt_fabrik(TargetError& worst, double& energy);
  // One target's chain into w_.chain, root first; the index of its last movable joint (the
  // "hand"), or chain.size() when nothing on it moves.
  std::size_t fabrik_chain(const IkTarget& t);
  // The backward and forward passes on w_.points (bend cones at ball joints).
  void fabrik_passes(const math::Vec3& goal);
  // Turns the chain's joints, root first, so that each bone points at the passes' next point.
  void fabrik_map_onto_joints(const IkTarget& t);

  // Progress over windows of 10 iterations: an attempt whose energy fell by less than 0.01 %, or
  // by less than the ratio with a relative gradient < 1e-3, is stationary (a local minimum or an
  // unreachable target's closest point); one that fell by less than the ratio while its gradient
  // did not halve either is stalled.
  struct Window {
    double energy = kInf;
    double stationarity = kInf;
    int count = 0;
  };
  std::optional<Stop> window_check(Window& window, double energy, double stationarity,
                                   double ratio) const {
    if (window.count++ == 0) {
      window.energy = energy;
      window.stationarity = stationarity;
      return std::nullopt;
    }
    if (window.count <= 10) return std::nullopt;
    const bool slow = energy > ratio * window.energy;
    const bool flat = stationarity > 0.5 * window.stationarity;
    const double drop = window.energy > 0.0 ? (window.energy - energy) / window.energy : 0.0;
    window = {energy, stationarity, 1};
    // Practically no progress (an unreachable target's error creeping towards its minimum near a
    // stretched, singular pose) counts as stationary whatever the gradient says.
    if (drop < 1e-4) return Stop::kStationary;
    if (slow && stationarity < 1e-3) return Stop::kStationary;
    if (slow && flat) return Stop::kStalled;
    return std::nullopt;
  }
  // ‖Jᵀe‖ / (‖J‖ ‖e‖): the cosine-like measure of how far from stationary the error is (0 at a
  // stationary point whatever the error's size, as at an unreachable target).
  double relative_gradient() const {
    const double scale = w_.jacobian.norm() * w_.error.norm();
    return scale > 0.0 ? w_.gradient.norm() / scale : 0.0;
  }
  bool out_of_budget() const {
    if (iterations_ >= o_.max_iterations) return true;
    if (o_.max_seconds > 0.0 && (iterations_ & 3) == 0) {
      return std::chrono::duration<double>(Clock::now() - started_).count() > o_.max_seconds;
    }
    return false;
  }
  // The checks opening every iteration of an attempt: converged, out of budget, attempt over;
  // otherwise counts the iteration.
  std::optional<Stop> begin_iteration(int local, const TargetError& worst) {
    if (within_tolerance(worst)) return Stop::kConverged;
    if (out_of_budget()) return Stop::kBudget;
    if (local >= attempt_length_) return Stop::kStalled;
    ++iterations_;
    return std::nullopt;
  }
  // A joint whose rotation can be set whole (ball, free, three rotation channels).
  bool turns_freely(skeleton::JointId j) const {
    const auto& a = s_.joint(j).articulation;
    if (std::holds_alternative<skeleton::BallJoint>(a) ||
        std::holds_alternative<skeleton::FreeJoint>(a))
      return true;
    if (const auto* c = std::get_if<skeleton::ChannelJoint>(&a)) {
      int rotations = 0;
      for (const auto& ch : c->channels)
        rotations += ch.kind == skeleton::ChannelKind::kRotation ? 1 : 0;
      return rotations == 3;
    }
    return false;
  }
  // The relative gradient at w_.q (world and error current), for the methods that do not form
  // the Jacobian themselves.
  double stationarity() {
    fill_jacobian(w_.q, w_.jacobian);
    w_.gradient.noalias() = w_.jacobian.transpose() * w_.error;
    return relative_gradient();
  }

  const skeleton::Skeleton& s_;
  std::span<const IkTarget> targets_;
  const IkOptions& o_;
  IkBuffers& w_;
  math::SplitMix64 rng_;
  Clock::time_point started_{};
  int iterations_ = 0;
  int rows_ = 0;
  int levels_ = 1;
  // Strict priorities: the energy that accepts steps and ranks restarts weighs level ℓ by 10⁻⁶ˡ
  // (w_.row_energy_scale), so a lower level never buys its progress with a higher level's error.
  bool strict_priorities_ = false;
  int attempt_length_ = 60;
};

}  // namespace kinema::ik::detail
