#include "kinema/ik/solve.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "pose_edit.hpp"
#include "random_pose.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/math/axis_angle.hpp"
#include "kinema/math/random_rotation.hpp"
#include "kinema/math/swing_twist.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/jacobian.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::ik {
namespace {

using math::Quat;
using math::Vec3;
using skeleton::JointId;
using skeleton::Skeleton;
using Clock = std::chrono::steady_clock;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Why an attempt stopped.
enum class Stop { kConverged, kStationary, kStuck, kStalled, kBudget };

// Turning a DOF by θ moves a point by R(θ) about the DOF's axis; with its Jacobian column
// [linear; axis] (linear = axis × (p − o)) and the wanted displacement e, the squared distance to
// the goal is minimised where a cos θ + b sin θ is largest: θ = atan2(b, a).
struct Harmonic {
  double a = 0.0;
  double b = 0.0;
};
Harmonic point_harmonic(const Vec3& linear, const Vec3& axis, const Vec3& e) {
  const Vec3 perpendicular = linear.cross(axis);  // the point's offset from the axis
  return {perpendicular.squaredNorm() + e.dot(perpendicular), e.dot(linear)};
}

class Solver {
 public:
  Solver(const Skeleton& s, std::span<const IkTarget> targets, const IkOptions& o, IkScratch& w)
      : s_(s), targets_(targets), o_(o), w_(w), rng_(o.seed) {}

  IkResult run(std::span<double> q);

 private:
  // Set-up.
  void prepare(std::span<const double> q);
  void collect_dofs();
  // Evaluation at w_.q: FK, weighted residual into `error`, the largest unweighted errors.
  double evaluate(std::span<const double> q, Eigen::VectorXd& error, TargetError& worst);
  void fill_jacobian(std::span<const double> q, Eigen::MatrixXd& jacobian);
  bool within_tolerance(const TargetError& e) const {
    return e.position <= o_.position_tolerance && e.orientation <= o_.orientation_tolerance;
  }
  // Steps.
  void apply(std::span<const double> q, const Eigen::VectorXd& delta, std::span<double> out);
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
  // One attempt from w_.q; returns why it stopped. `iterations` counts over attempts.
  Stop attempt_jacobian(TargetError& worst, double& energy);
  Stop attempt_lm(TargetError& worst, double& energy);
  // A backtracked Jacobian-transpose step from w_.q (error and Jacobian current); on return the
  // world, error and Jacobian belong to w_.q again. True when it lowered the energy.
  bool gradient_step(double& energy, TargetError& worst);
  // Tries w_.q ⊕ delta, halving delta up to `halvings` times, and keeps the first pose with a
  // lower energy (w_.q, error, energy, worst updated). On failure w_.world holds the last trial.
  bool descend(Eigen::VectorXd& delta, int halvings, double& energy, TargetError& worst);
  Stop attempt_ccd(TargetError& worst, double& energy);
  Stop attempt_fabrik(TargetError& worst, double& energy);
  bool out_of_budget() const {
    if (iterations_ >= o_.max_iterations) return true;
    if (o_.max_seconds > 0.0 && (iterations_ & 3) == 0) {
      return std::chrono::duration<double>(Clock::now() - started_).count() > o_.max_seconds;
    }
    return false;
  }
  void randomise(std::span<double> q);
  // The checks opening every iteration of an attempt: converged, out of budget, attempt over;
  // otherwise counts the iteration.
  std::optional<Stop> begin_iteration(int local, const TargetError& worst) {
    if (within_tolerance(worst)) return Stop::kConverged;
    if (out_of_budget()) return Stop::kBudget;
    if (local >= attempt_length_) return Stop::kStalled;
    ++iterations_;
    return std::nullopt;
  }
  // The limits and the max_change box of the active scalar DOFs, cones included.
  void clamp_box(std::span<double> q) const;
  // Moves one DOF by `amount` (within the limits) and refreshes the world transforms.
  void step_one_dof(int dof, double amount);
  // A joint whose rotation can be set whole (ball, free, three rotation channels).
  bool turns_freely(JointId j) const {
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

  const Skeleton& s_;
  std::span<const IkTarget> targets_;
  const IkOptions& o_;
  IkScratch& w_;
  math::SplitMix64 rng_;
  Clock::time_point started_{};
  int iterations_ = 0;
  int rows_ = 0;
  int levels_ = 1;
  std::vector<double> row_weight_{};
  std::vector<int> row_level_{};
  // Strict priorities: the energy that accepts steps and ranks restarts weighs level ℓ by 10⁻⁶ˡ,
  // so a lower level never buys its progress with a higher level's error.
  std::vector<double> row_energy_scale_{};
  bool strict_priorities_ = false;
  int attempt_length_ = 60;
};

void Solver::collect_dofs() {
  auto& dofs = w_.dofs;
  dofs.clear();
  if (!o_.active_dofs.empty()) {
    dofs.assign(o_.active_dofs.begin(), o_.active_dofs.end());
  } else {
    std::vector<std::uint8_t> moves(s_.joint_count(), 0);
    for (const IkTarget& t : targets_) {
      // A root that is not an ancestor of the effector leaves this target nothing to move.
      if (o_.root.valid() && !s_.is_ancestor(o_.root, t.effector)) continue;
      for (JointId j = t.effector; j.valid(); j = s_.parent(j)) {
        moves[j.index()] = 1;
        if (o_.root.valid() && j == o_.root) break;
      }
    }
    for (std::size_t k = 0; k < moves.size(); ++k) {
      if (!moves[k]) continue;
      const JointId j{static_cast<std::int32_t>(k)};
      for (int d = 0; d < s_.dof_count(j); ++d) dofs.push_back(s_.dof_begin(j) + d);
    }
  }
  std::sort(dofs.begin(), dofs.end());
  dofs.erase(std::unique(dofs.begin(), dofs.end()), dofs.end());
}

void Solver::prepare(std::span<const double> q) {
  collect_dofs();
  const auto n = static_cast<Eigen::Index>(w_.dofs.size());
  w_.world.resize(s_.joint_count());
  w_.q.assign(q.begin(), q.end());
  w_.best = w_.q;
  w_.trial = w_.q;
  w_.start = w_.q;
  w_.step.assign(s_.dof_count(), 0.0);
  // Scalar DOFs: where their value sits in q, and their box (limits ∩ max_change around the start).
  w_.position_of_dof.assign(s_.dof_count(), -1);
  w_.lower.assign(s_.dof_count(), -kInf);
  w_.upper.assign(s_.dof_count(), kInf);
  const auto limits = s_.dof_limits();
  for (std::size_t k = 0; k < s_.joint_count(); ++k) {
    const JointId j{static_cast<std::int32_t>(k)};
    const auto& a = s_.joint(j).articulation;
    if (std::holds_alternative<skeleton::BallJoint>(a) ||
        std::holds_alternative<skeleton::FreeJoint>(a))
      continue;
    for (int d = 0; d < s_.dof_count(j); ++d) {
      const auto dof = static_cast<std::size_t>(s_.dof_begin(j) + d);
      const int at = s_.position_begin(j) + d;
      w_.position_of_dof[dof] = at;
      w_.lower[dof] = limits[dof].lower;
      w_.upper[dof] = limits[dof].upper;
      if (!o_.max_change.empty()) {
        w_.lower[dof] =
            std::max(w_.lower[dof], q[static_cast<std::size_t>(at)] - o_.max_change[dof]);
        w_.upper[dof] =
            std::min(w_.upper[dof], q[static_cast<std::size_t>(at)] + o_.max_change[dof]);
      }
    }
  }
  w_.frozen.assign(static_cast<std::size_t>(n), 0);
  // Rows: 3 per position target, 3 per orientation target; weights √w so that the squared
  // residual carries w, scaled by 10⁻³ per priority level where priorities are not strict.
  strict_priorities_ = o_.method == IkMethod::kPseudoInverse || o_.method == IkMethod::kDls;
  rows_ = 0;
  row_weight_.clear();
  row_level_.clear();
  row_energy_scale_.clear();
  int lowest = 0;
  for (const IkTarget& t : targets_) lowest = std::max(lowest, t.priority);
  levels_ = lowest + 1;
  for (const IkTarget& t : targets_) {
    const double scale = strict_priorities_ ? 1.0 : std::pow(1e-3, t.priority);
    for (int r = 0; r < (t.position ? 3 : 0); ++r) {
      row_weight_.push_back(std::sqrt(t.position_weight * scale));
      row_level_.push_back(t.priority);
    }
    for (int r = 0; r < (t.orientation ? 3 : 0); ++r) {
      row_weight_.push_back(std::sqrt(t.orientation_weight * scale));
      row_level_.push_back(t.priority);
    }
    rows_ += (t.position ? 3 : 0) + (t.orientation ? 3 : 0);
    row_energy_scale_.resize(static_cast<std::size_t>(rows_),
                             strict_priorities_ ? std::pow(1e-6, t.priority) : 1.0);
  }
  // Attempt length: the Newton-like methods restart after 60 iterations without converging; the
  // first-order ones (transpose, CCD, FABRIK) run until they stall.
  const bool first_order = o_.method == IkMethod::kTranspose || o_.method == IkMethod::kCcd ||
                           o_.method == IkMethod::kFabrik;
  attempt_length_ = o_.iterations_per_attempt > 0 ? o_.iterations_per_attempt
                    : first_order                 ? o_.max_iterations
                                                  : 60;
  w_.error.resize(rows_);
  w_.error_trial.resize(rows_);
  w_.jacobian.resize(rows_, n);
  w_.jacobian_trial.resize(rows_, n);
  w_.block.resize(6, n);
  w_.delta.resize(n);
  w_.gradient.resize(n);
  w_.rhs.resize(n);
  w_.normal.resize(n, n);
  w_.projector.resize(n, n);
}

double Solver::evaluate(std::span<const double> q, Eigen::VectorXd& error, TargetError& worst) {
  skeleton::forward_kinematics(s_, q, w_.world);
  worst = {};
  Eigen::Index row = 0;
  for (const IkTarget& t : targets_) {
    const math::RigidTransform& x = w_.world[t.effector.index()];
    if (t.position) {
      const Vec3 e = *t.position - x.apply(t.point_in_effector);
      error.segment<3>(row) = e;
      worst.position = std::max(worst.position, e.norm());
      row += 3;
    }
    if (t.orientation) {
      Quat d = *t.orientation * x.rotation.conjugate();
      if (d.w() < 0.0) d.coeffs() = -d.coeffs();
      const Vec3 e = math::rotvec_from_quat(d.normalized());
      error.segment<3>(row) = e;
      worst.orientation = std::max(worst.orientation, e.norm());
      row += 3;
    }
  }
  double energy = 0.0;
  for (Eigen::Index r = 0; r < rows_; ++r) {
    error[r] *= row_weight_[static_cast<std::size_t>(r)];
    energy += row_energy_scale_[static_cast<std::size_t>(r)] * error[r] * error[r];
  }
  return 0.5 * energy;
}

void Solver::fill_jacobian(std::span<const double> q, Eigen::MatrixXd& jacobian) {
  Eigen::Index row = 0;
  for (const IkTarget& t : targets_) {
    skeleton::jacobian(s_, q, w_.world, t.effector, t.point_in_effector, w_.dofs, w_.block);
    if (t.position) {
      jacobian.middleRows<3>(row) = w_.block.topRows<3>();
      row += 3;
    }
    if (t.orientation) {
      jacobian.middleRows<3>(row) = w_.block.bottomRows<3>();
      row += 3;
    }
  }
  for (Eigen::Index r = 0; r < rows_; ++r)
    jacobian.row(r) *= row_weight_[static_cast<std::size_t>(r)];
}

void Solver::apply(std::span<const double> q, const Eigen::VectorXd& delta, std::span<double> out) {
  std::fill(w_.step.begin(), w_.step.end(), 0.0);
  for (std::size_t k = 0; k < w_.dofs.size(); ++k) {
    const double v = delta[static_cast<Eigen::Index>(k)];
    w_.step[static_cast<std::size_t>(w_.dofs[k])] = std::isfinite(v) ? v : 0.0;
  }
  skeleton::integrate(s_, q, w_.step, 1.0, out);
  clamp_box(out);
}

void Solver::clamp_box(std::span<double> q) const {
  skeleton::clamp_to_limits(s_, q);
  for (const int dof : w_.dofs) {
    const int at = w_.position_of_dof[static_cast<std::size_t>(dof)];
    if (at < 0) continue;
    auto& v = q[static_cast<std::size_t>(at)];
    v = std::clamp(v, w_.lower[static_cast<std::size_t>(dof)],
                   w_.upper[static_cast<std::size_t>(dof)]);
  }
}

void Solver::step_one_dof(int dof, double amount) {
  std::fill(w_.step.begin(), w_.step.end(), 0.0);
  w_.step[static_cast<std::size_t>(dof)] = amount;
  skeleton::integrate(s_, w_.q, w_.step, 1.0, w_.q);
  clamp_box(w_.q);
  skeleton::forward_kinematics(s_, w_.q, w_.world);
}

// A DOF on a bound whose step would push it further out is frozen (its column zeroed), so the other
// DOFs take up the motion instead of the step being clipped away.
void Solver::freeze_outward(std::span<const double> q, const Eigen::VectorXd& delta,
                            Eigen::MatrixXd& jacobian) {
  for (std::size_t k = 0; k < w_.dofs.size(); ++k) {
    const auto dof = static_cast<std::size_t>(w_.dofs[k]);
    const int at = w_.position_of_dof[dof];
    if (at < 0) continue;
    const double v = q[static_cast<std::size_t>(at)];
    const double d = delta[static_cast<Eigen::Index>(k)];
    const double slack = 1e-12 * (1.0 + std::abs(v));
    if ((d < 0.0 && v <= w_.lower[dof] + slack) || (d > 0.0 && v >= w_.upper[dof] - slack)) {
      w_.frozen[k] = 1;
    }
  }
  for (std::size_t k = 0; k < w_.dofs.size(); ++k) {
    if (w_.frozen[k]) jacobian.col(static_cast<Eigen::Index>(k)).setZero();
  }
}

void Solver::null_space_goal(std::span<const double> q, Eigen::VectorXd& z) const {
  z.setZero(static_cast<Eigen::Index>(w_.dofs.size()));
  for (std::size_t k = 0; k < w_.dofs.size(); ++k) {
    const auto dof = static_cast<std::size_t>(w_.dofs[k]);
    const int at = w_.position_of_dof[dof];
    if (at < 0 || w_.frozen[k]) continue;
    const double v = q[static_cast<std::size_t>(at)];
    double pull = 0.0;
    if (o_.rest_weight > 0.0 && !o_.rest_pose.empty())
      pull += o_.rest_weight * (o_.rest_pose[static_cast<std::size_t>(at)] - v);
    const double lo = s_.dof_limits()[dof].lower;
    const double hi = s_.dof_limits()[dof].upper;
    if (o_.limit_avoidance_weight > 0.0 && std::isfinite(lo) && std::isfinite(hi) && hi > lo) {
      // −∇ of ((v − mid) / half-range)², scaled by half-range so the pull is in the DOF's units.
      pull += o_.limit_avoidance_weight * 2.0 * (0.5 * (lo + hi) - v) / (0.5 * (hi - lo));
    }
    z[static_cast<Eigen::Index>(k)] = pull;
  }
}

void Solver::step_transpose(const Eigen::MatrixXd& j, const Eigen::VectorXd& e,
                            Eigen::VectorXd& delta) {
  delta.noalias() = j.transpose() * e;
  Eigen::VectorXd& jje = w_.temp;
  jje.noalias() = j * delta;
  const double denominator = jje.squaredNorm();
  delta *= denominator > 0.0 ? e.dot(jje) / denominator : 0.0;
  clamp_norm(delta);
}

// Pseudo-inverse (damped = false) or damped least squares, with strict priorities: level ℓ works in
// the null space of levels < ℓ (Siciliano & Slotine 1991), then the null-space goal in what
// remains.
void Solver::step_svd(const Eigen::MatrixXd& j, const Eigen::VectorXd& e, Eigen::VectorXd& delta,
                      bool damped, std::span<const double> q, bool level_zero_only) {
  const auto n = static_cast<Eigen::Index>(w_.dofs.size());
  delta.setZero(n);
  w_.projector.setIdentity(n, n);
  for (int level = 0; level < levels_; ++level) {
    int count = 0;
    for (int r = 0; r < rows_; ++r)
      count += row_level_[static_cast<std::size_t>(r)] == level ? 1 : 0;
    if (count == 0) continue;
    Eigen::MatrixXd& jl = w_.level_jacobian;
    Eigen::VectorXd& el = w_.level_error;
    jl.resize(count, n);
    el.resize(count);
    for (int r = 0, i = 0; r < rows_; ++r) {
      if (row_level_[static_cast<std::size_t>(r)] != level) continue;
      jl.row(i) = j.row(r);
      el[i] = e[r];
      ++i;
    }
    if (level > 0 && level_zero_only) break;
    el -= jl * delta;
    w_.projected.noalias() = jl * w_.projector;
    const Eigen::MatrixXd& jp = w_.projected;
    w_.svd.compute(jp, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const auto& sigma = w_.svd.singularValues();
    const double sigma_max = sigma.size() > 0 ? sigma[0] : 0.0;
    if (sigma_max <= 0.0) continue;
    const double sigma_min = sigma[sigma.size() - 1];
    double lambda2 = 0.0;
    if (damped) {
      // Damping grows as the smallest singular value falls below a threshold near a singularity.
      const double base = o_.damping * sigma_max;
      const double threshold = 0.02 * sigma_max;
      lambda2 = base * base;
      if (sigma_min < threshold) {
        const double r = sigma_min / threshold;
        lambda2 += (1.0 - r * r) * threshold * threshold;
      }
    }
    Eigen::VectorXd& ue = w_.u_error;
    ue.noalias() = w_.svd.matrixU().transpose() * el;
    Eigen::VectorXd& scaled = w_.scaled;
    scaled.resize(sigma.size());
    Eigen::Index rank = 0;
    for (Eigen::Index i = 0; i < sigma.size(); ++i) {
      const bool kept = sigma[i] > 1e-10 * sigma_max;
      rank += kept ? 1 : 0;
      scaled[i] = !kept    ? 0.0
                  : damped ? sigma[i] / (sigma[i] * sigma[i] + lambda2) * ue[i]
                           : ue[i] / sigma[i];
    }
    // Each level's part is clamped on its own, so a large lower-level step cannot shrink the
    // higher level's part when the sum is clamped.
    Eigen::VectorXd& part = w_.part;
    part.noalias() = w_.svd.matrixV() * scaled;
    clamp_norm(part);
    delta += part;
    const auto v = w_.svd.matrixV().leftCols(rank);
    w_.projector.noalias() -= v * v.transpose();
  }
  if (o_.rest_weight > 0.0 || o_.limit_avoidance_weight > 0.0) {
    Eigen::VectorXd& z = w_.goal;
    null_space_goal(q, z);
    delta.noalias() += w_.projector * z;
  }
  clamp_norm(delta);
}

// Buss & Kim 2005: each singular direction's step is clamped by how far it would move the
// effectors relative to what it achieves; rows come in 3-row blocks (a position or an orientation).
void Solver::step_sdls(const Eigen::MatrixXd& j, const Eigen::VectorXd& e, Eigen::VectorXd& delta,
                       std::span<const double> q) {
  const auto n = static_cast<Eigen::Index>(w_.dofs.size());
  const double gamma_max = o_.max_step;
  w_.svd.compute(j, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sigma = w_.svd.singularValues();
  const auto& u = w_.svd.matrixU();
  const auto& v = w_.svd.matrixV();
  delta.setZero(n);
  const Eigen::Index blocks = rows_ / 3;
  // ρ_jl = ‖J_lj‖, the norm of column j's 3-row block l.
  Eigen::VectorXd& column_block_sum = w_.temp;
  column_block_sum.setZero(n);
  for (Eigen::Index c = 0; c < n; ++c) {
    for (Eigen::Index b = 0; b < blocks; ++b) column_block_sum[c] += j.block<3, 1>(3 * b, c).norm();
  }
  const double sigma_max = sigma.size() > 0 ? sigma[0] : 0.0;
  Eigen::Index rank = 0;
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {
    if (sigma[i] <= 1e-10 * sigma_max || sigma_max <= 0.0) continue;
    ++rank;
    const double alpha = u.col(i).dot(e);
    double big_n = 0.0;
    for (Eigen::Index b = 0; b < blocks; ++b) big_n += u.col(i).segment<3>(3 * b).norm();
    double big_m = 0.0;
    for (Eigen::Index c = 0; c < n; ++c) big_m += std::abs(v(c, i)) * column_block_sum[c];
    big_m /= sigma[i];
    const double gamma = std::min(1.0, big_n / big_m) * gamma_max;
    Eigen::VectorXd& phi = w_.part;
    phi.noalias() = (alpha / sigma[i]) * v.col(i);
    const double largest = phi.cwiseAbs().maxCoeff();
    if (largest > gamma) phi *= gamma / largest;
    delta += phi;
  }
  if (o_.rest_weight > 0.0 || o_.limit_avoidance_weight > 0.0) {
    Eigen::VectorXd& z = w_.goal;
    null_space_goal(q, z);
    const auto basis = v.leftCols(rank);
    delta += z - basis * (basis.transpose() * z);
  }
  const double largest = delta.size() > 0 ? delta.cwiseAbs().maxCoeff() : 0.0;
  if (largest > gamma_max) delta *= gamma_max / largest;
}

bool Solver::rank_deficient(const Eigen::MatrixXd& j) {
  if (j.size() == 0) return true;
  w_.svd.compute(j);
  const auto& sigma = w_.svd.singularValues();
  const Eigen::Index full = std::min(j.rows(), j.cols());
  if (sigma.size() < full || sigma[0] <= 0.0) return true;
  return sigma[full - 1] < 1e-6 * sigma[0];
}

// Shared loop of transpose, pinv, dls and sdls: a step, then backtracking (halving) until the
// error falls, so every accepted iterate improves.
Stop Solver::attempt_jacobian(TargetError& worst, double& energy) {
  energy = evaluate(w_.q, w_.error, worst);
  Window window;
  const double stall_ratio = o_.method == IkMethod::kTranspose ? 0.999 : 0.9;
  for (int local = 0;; ++local) {
    if (const auto stop = begin_iteration(local, worst)) return *stop;
    fill_jacobian(w_.q, w_.jacobian);
    std::fill(w_.frozen.begin(), w_.frozen.end(), 0);
    w_.gradient.noalias() = w_.jacobian.transpose() * w_.error;
    const double stationarity = relative_gradient();
    if (stationarity <= 1e-9) return Stop::kStationary;
    for (int pass = 0; pass < 3; ++pass) {
      switch (o_.method) {
        case IkMethod::kTranspose:
          step_transpose(w_.jacobian, w_.error, w_.delta);
          break;
        case IkMethod::kSdls:
          step_sdls(w_.jacobian, w_.error, w_.delta, w_.q);
          break;
        default:
          step_svd(w_.jacobian, w_.error, w_.delta, o_.method == IkMethod::kDls, w_.q);
          break;
      }
      const auto frozen_before = std::count(w_.frozen.begin(), w_.frozen.end(), std::uint8_t{1});
      freeze_outward(w_.q, w_.delta, w_.jacobian);
      if (std::count(w_.frozen.begin(), w_.frozen.end(), std::uint8_t{1}) == frozen_before) break;
    }
    // Backtracking on the method's step; where it fails (a pseudo-inverse step blown up near a
    // singularity) the gradient (transpose) step, so a descent direction is always tried. With
    // strict priorities the highest level's step alone competes with the full step: a lower
    // level's null-space step is only first-order harmless and may spoil the higher level.
    bool improved = false;
    auto backtrack = [&](Eigen::VectorXd& delta) { return descend(delta, 12, energy, worst); };
    if (strict_priorities_ && levels_ > 1) {
      Eigen::VectorXd& first = w_.candidate;
      Eigen::VectorXd& alone = w_.alternative;
      first = w_.delta;
      step_svd(w_.jacobian, w_.error, alone, o_.method == IkMethod::kDls, w_.q, true);
      TargetError ignored;
      apply(w_.q, first, w_.trial);
      const double full_energy = evaluate(w_.trial, w_.error_trial, ignored);
      apply(w_.q, alone, w_.trial);
      const double alone_energy = evaluate(w_.trial, w_.error_trial, ignored);
      if (alone_energy < full_energy) std::swap(first, alone);
      improved = backtrack(first) || backtrack(alone);
    } else {
      improved = backtrack(w_.delta);
    }
    if (!improved) {
      fill_jacobian(w_.q, w_.jacobian);
      step_transpose(w_.jacobian, w_.error, w_.delta);
      improved = backtrack(w_.delta);
    }
    if (!improved) {
      evaluate(w_.q, w_.error, worst);  // restore world transforms of the kept pose
      return Stop::kStuck;
    }
    // Progress is judged on the unscaled error, so a lower priority level's progress counts.
    if (const auto stop =
            window_check(window, 0.5 * w_.error.squaredNorm(), stationarity, stall_ratio))
      return *stop;
  }
}

bool Solver::descend(Eigen::VectorXd& delta, int halvings, double& energy, TargetError& worst) {
  TargetError trial_worst;
  for (int halving = 0; halving < halvings; ++halving) {
    apply(w_.q, delta, w_.trial);
    const double trial_energy = evaluate(w_.trial, w_.error_trial, trial_worst);
    if (std::isfinite(trial_energy) && trial_energy < energy) {
      std::swap(w_.q, w_.trial);
      w_.error.swap(w_.error_trial);
      energy = trial_energy;
      worst = trial_worst;
      return true;
    }
    delta *= 0.5;
  }
  return false;
}

bool Solver::gradient_step(double& energy, TargetError& worst) {
  step_transpose(w_.jacobian, w_.error, w_.delta);
  const bool improved = descend(w_.delta, 8, energy, worst);
  if (!improved) evaluate(w_.q, w_.error, worst);
  fill_jacobian(w_.q, w_.jacobian);
  return improved;
}

// Levenberg–Marquardt with Nielsen's (1999) damping update, scaled by the diagonal of JᵀJ.
Stop Solver::attempt_lm(TargetError& worst, double& energy) {
  const auto n = static_cast<Eigen::Index>(w_.dofs.size());
  energy = evaluate(w_.q, w_.error, worst);
  fill_jacobian(w_.q, w_.jacobian);
  double mu = -1.0;
  double nu = 2.0;
  Window window;
  Eigen::LLT<Eigen::MatrixXd>& llt = w_.llt;
  for (int local = 0;; ++local) {
    if (const auto stop = begin_iteration(local, worst)) return *stop;
    std::fill(w_.frozen.begin(), w_.frozen.end(), 0);
    w_.gradient.noalias() = w_.jacobian.transpose() * w_.error;
    const double stationarity = relative_gradient();
    if (stationarity <= 1e-9) return Stop::kStationary;
    w_.normal.noalias() =
        w_.jacobian.transpose().lazyProduct(w_.jacobian);  // tiny: no GEMM blocking
    const double diagonal_max = w_.normal.diagonal().maxCoeff();
    if (!(diagonal_max > 0.0)) return Stop::kStuck;
    if (mu < 0.0) mu = o_.damping * diagonal_max;
    for (int pass = 0; pass < 3; ++pass) {
      w_.projector = w_.normal;
      for (Eigen::Index k = 0; k < n; ++k) {
        w_.projector(k, k) += mu * std::max(w_.normal(k, k), 1e-9 * diagonal_max);
      }
      llt.compute(w_.projector);
      w_.delta = llt.solve(w_.gradient);
      const auto frozen_before = std::count(w_.frozen.begin(), w_.frozen.end(), std::uint8_t{1});
      freeze_outward(w_.q, w_.delta, w_.jacobian);
      if (std::count(w_.frozen.begin(), w_.frozen.end(), std::uint8_t{1}) == frozen_before) break;
      w_.normal.noalias() =
          w_.jacobian.transpose().lazyProduct(w_.jacobian);  // tiny: no GEMM blocking
      w_.gradient.noalias() = w_.jacobian.transpose() * w_.error;
    }
    if (o_.rest_weight > 0.0 || o_.limit_avoidance_weight > 0.0) {
      Eigen::VectorXd& z = w_.goal;
      null_space_goal(w_.q, z);
      w_.svd.compute(w_.jacobian, Eigen::ComputeThinV);
      const auto& sigma = w_.svd.singularValues();
      Eigen::Index rank = 0;
      while (rank < sigma.size() && sigma[rank] > 1e-10 * sigma[0]) ++rank;
      const auto basis = w_.svd.matrixV().leftCols(rank);
      w_.delta += z - basis * (basis.transpose() * z);
    }
    apply(w_.q, w_.delta, w_.trial);
    TargetError trial_worst;
    const double trial_energy = evaluate(w_.trial, w_.error_trial, trial_worst);
    const double predicted =
        0.5 *
        w_.delta.dot(mu * (w_.projector.diagonal() - w_.normal.diagonal()).cwiseProduct(w_.delta) +
                     w_.gradient);
    if (std::isfinite(trial_energy) && trial_energy < energy) {
      const double rho = predicted > 0.0 ? (energy - trial_energy) / predicted : 1.0;
      mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * std::min(rho, 1.0) - 1.0, 3));
      nu = 2.0;
      std::swap(w_.q, w_.trial);
      w_.error.swap(w_.error_trial);
      energy = trial_energy;
      worst = trial_worst;
      fill_jacobian(w_.q, w_.jacobian);
      if (rho < 0.25) gradient_step(energy, worst);
    } else {
      mu *= nu;
      nu *= 2.0;
      // Far from a zero-residual solution (an unreachable target) Gauss–Newton's model is poor and
      // μ climbs; a backtracked gradient step keeps the descent going meanwhile.
      const bool improved = gradient_step(energy, worst);
      if (!improved && (mu > 1e12 * diagonal_max || !std::isfinite(mu))) return Stop::kStuck;
    }
    if (const auto stop = window_check(window, energy, stationarity, 0.9)) return *stop;
  }
}

// Cyclic coordinate descent: DOFs from the effectors towards the root, each set to the exact
// minimiser of the weighted error along it (a rotation: max of A cos θ + B sin θ; a translation:
// the weighted projection), then clamped.
Stop Solver::attempt_ccd(TargetError& worst, double& energy) {
  energy = evaluate(w_.q, w_.error, worst);
  Window window;
  Eigen::Matrix<double, 6, 1> column;
  for (int local = 0;; ++local) {
    if (const auto stop = begin_iteration(local, worst)) return *stop;
    const double sweep_start = energy;
    for (auto it = w_.dofs.rbegin(); it != w_.dofs.rend(); ++it) {
      const int dof = *it;
      const bool rotational = detail::is_rotational_dof(s_, dof);
      double a_sum = 0.0;
      double b_sum = 0.0;
      double along = 0.0;
      double norm = 0.0;
      for (const IkTarget& t : targets_) {
        const double scale = std::pow(1e-3, t.priority);
        const math::RigidTransform& x = w_.world[t.effector.index()];
        skeleton::jacobian(s_, w_.q, w_.world, t.effector, t.point_in_effector,
                           std::span<const int>(&dof, 1), Eigen::Ref<skeleton::Jacobian>(column));
        const Vec3 linear = column.head<3>();
        const Vec3 axis = column.tail<3>();
        if (rotational) {
          if (axis.squaredNorm() < 0.25) continue;  // this DOF does not move this target
          if (t.position) {
            const Harmonic h =
                point_harmonic(linear, axis, *t.position - x.apply(t.point_in_effector));
            a_sum += t.position_weight * scale * h.a;
            b_sum += t.position_weight * scale * h.b;
          }
          if (t.orientation) {
            const math::Mat3 current = x.rotation.toRotationMatrix();
            const math::Mat3 wanted = t.orientation->toRotationMatrix();
            for (int i = 0; i < 3; ++i) {
              const Vec3 d = current.col(i);
              const Vec3 goal = wanted.col(i);
              a_sum += t.orientation_weight * scale * goal.dot(d - axis.dot(d) * axis);
              b_sum += t.orientation_weight * scale * goal.dot(axis.cross(d));
            }
          }
        } else if (t.position) {
          const Vec3 e = *t.position - x.apply(t.point_in_effector);
          along += t.position_weight * scale * linear.dot(e);
          norm += t.position_weight * scale * linear.squaredNorm();
        }
      }
      double amount = 0.0;
      if (rotational && (a_sum != 0.0 || b_sum != 0.0)) amount = std::atan2(b_sum, a_sum);
      if (!rotational && norm > 0.0) amount = along / norm;
      if (amount == 0.0 || !std::isfinite(amount)) continue;
      step_one_dof(dof, amount);
    }
    energy = evaluate(w_.q, w_.error, worst);
    if (!(energy < sweep_start * (1.0 - 1e-12)))
      return within_tolerance(worst) ? Stop::kConverged : Stop::kStationary;
    if (const auto stop = window_check(window, energy, stationarity(), 0.999)) return *stop;
  }
}

// FABRIK on the chain of joints from the root (or tree root) to each effector's point: backward
// and forward passes on positions with a bend cone at ball joints, then each joint turned so its
// bone points where the passes put the next point, and the effector turned to its orientation.
Stop Solver::attempt_fabrik(TargetError& worst, double& energy) {
  energy = evaluate(w_.q, w_.error, worst);
  Window window;
  std::vector<JointId> chain;
  std::vector<Vec3> points;
  std::vector<double> lengths;
  for (int local = 0;; ++local) {
    if (const auto stop = begin_iteration(local, worst)) return *stop;
    const double sweep_start = energy;
    for (const IkTarget& t : targets_) {
      chain.clear();
      for (JointId j = t.effector; j.valid(); j = s_.parent(j)) {
        chain.push_back(j);
        if (o_.root.valid() && j == o_.root) break;
      }
      std::reverse(chain.begin(), chain.end());
      // With an orientation target the last movable joint ("hand") takes the orientation and its
      // origin becomes the position goal: world_from_hand* = target · (world_from_point⁻¹ ·
      // world_from_hand).
      std::size_t hand = chain.size();
      for (std::size_t i = chain.size(); i-- > 0;) {
        if (s_.dof_count(chain[i]) > 0) {
          hand = i;
          break;
        }
      }
      if (hand == chain.size()) continue;
      const math::RigidTransform point_frame{
          w_.world[t.effector.index()].rotation,
          w_.world[t.effector.index()].apply(t.point_in_effector)};
      const math::RigidTransform point_from_hand =
          point_frame.inverse() * w_.world[chain[hand].index()];
      std::optional<math::RigidTransform> hand_goal;
      if (t.orientation) {
        const math::RigidTransform goal{*t.orientation,
                                        t.position ? *t.position : point_frame.translation};
        hand_goal = goal * point_from_hand;
      }
      if (t.position) {
        // Points: the chain joints' origins (up to the hand with an orientation target, else all
        // and the controlled point); the passes keep the distances between them.
        points.clear();
        const std::size_t last = hand_goal ? hand : chain.size() - 1;
        for (std::size_t i = 0; i <= last; ++i)
          points.push_back(w_.world[chain[i].index()].translation);
        if (!hand_goal) points.push_back(point_frame.translation);
        lengths.assign(points.size() - 1, 0.0);
        for (std::size_t i = 0; i + 1 < points.size(); ++i)
          lengths[i] = (points[i + 1] - points[i]).norm();
        const Vec3 base = points.front();
        points.back() = hand_goal ? hand_goal->translation : *t.position;
        for (std::size_t i = points.size() - 1; i-- > 0;) {
          const Vec3 d = points[i] - points[i + 1];
          if (d.norm() > 0.0) points[i] = points[i + 1] + lengths[i] * d.normalized();
        }
        points.front() = base;
        for (std::size_t i = 0; i + 1 < points.size(); ++i) {
          Vec3 d = points[i + 1] - points[i];
          if (d.norm() <= 0.0) continue;
          d.normalize();
          const auto& cone = s_.joint(chain[i]).cone;
          if (cone && i > 0 && (points[i] - points[i - 1]).norm() > 0.0) {
            // Aristidou & Lasenby's orientational constraint, as a cone about the incoming bone.
            const Vec3 incoming = (points[i] - points[i - 1]).normalized();
            const double angle = std::acos(std::clamp(incoming.dot(d), -1.0, 1.0));
            const Vec3 axis = incoming.cross(d);
            if (angle > cone->max_swing && axis.norm() > 1e-12) {
              d = Quat(Eigen::AngleAxisd(cone->max_swing, axis.normalized())) * incoming;
            }
          }
          points[i + 1] = points[i] + lengths[i] * d;
        }
        // Map the new points onto the joints, root first: a ball or Euler-triple joint turns so its
        // bone points at the next point; a joint with fewer rotational DOFs (a hinge) turns each
        // DOF by its exact 1-D optimum towards it (the passes' direction projected on what the
        // joint can do).
        for (std::size_t i = 0; i + 1 < points.size(); ++i) {
          const JointId j = chain[i];
          if (s_.dof_count(j) == 0) continue;
          const JointId next_joint = i + 1 < chain.size() ? chain[i + 1] : t.effector;
          const Vec3 next_point = i + 1 < chain.size() ? Vec3::Zero() : t.point_in_effector;
          if (turns_freely(j)) {
            const Vec3 origin = w_.world[j.index()].translation;
            const Vec3 current = w_.world[next_joint.index()].apply(next_point) - origin;
            const Vec3 wanted = points[i + 1] - origin;
            if (current.norm() < 1e-12 || wanted.norm() < 1e-12) continue;
            if (detail::rotate_joint_in_world(s_, w_.q, w_.world, j,
                                              math::rotation_between(current, wanted))) {
              clamp_box(w_.q);
              skeleton::forward_kinematics(s_, w_.q, w_.world);
            }
            continue;
          }
          for (int d = s_.dof_begin(j); d < s_.dof_begin(j) + s_.dof_count(j); ++d) {
            Eigen::Matrix<double, 6, 1> column;
            skeleton::jacobian(s_, w_.q, w_.world, next_joint, next_point,
                               std::span<const int>(&d, 1), Eigen::Ref<skeleton::Jacobian>(column));
            const Vec3 linear = column.head<3>();
            const Vec3 axis = column.tail<3>();
            const Vec3 e = points[i + 1] - w_.world[next_joint.index()].apply(next_point);
            double amount = 0.0;
            if (axis.squaredNorm() > 0.25) {
              const Harmonic h = point_harmonic(linear, axis, e);
              if (h.a != 0.0 || h.b != 0.0) amount = std::atan2(h.b, h.a);
            } else if (linear.squaredNorm() > 0.0) {
              amount = linear.dot(e) / linear.squaredNorm();
            }
            if (amount == 0.0 || !std::isfinite(amount)) continue;
            step_one_dof(d, amount);
          }
        }
      }
      if (hand_goal) {
        const JointId h = chain[hand];
        const Quat turn =
            (hand_goal->rotation * w_.world[h.index()].rotation.conjugate()).normalized();
        if (detail::rotate_joint_in_world(s_, w_.q, w_.world, h, turn)) {
          clamp_box(w_.q);
          skeleton::forward_kinematics(s_, w_.q, w_.world);
        }
      }
    }
    clamp_box(w_.q);
    energy = evaluate(w_.q, w_.error, worst);
    // A pass that no longer improves: the caller keeps the best pose seen.
    if (!(energy < sweep_start * (1.0 - 1e-12)))
      return within_tolerance(worst) ? Stop::kConverged : Stop::kStationary;
    if (const auto stop = window_check(window, energy, stationarity(), 0.999)) return *stop;
  }
}

void Solver::randomise(std::span<double> q) {
  std::copy(w_.start.begin(), w_.start.end(), q.begin());
  detail::randomise_dofs(s_, w_.dofs, w_.lower, w_.upper, rng_, q);
  clamp_box(q);
}

IkResult Solver::run(std::span<double> q) {
  started_ = Clock::now();
  IkResult result;
  for (const IkTarget& t : targets_) {
    KINEMA_ASSERT(t.effector.valid() && t.effector.index() < s_.joint_count(),
                  "solve_ik: effector out of range");
    KINEMA_ASSERT(std::isfinite(t.position_weight) && t.position_weight >= 0.0 &&
                      std::isfinite(t.orientation_weight) && t.orientation_weight >= 0.0 &&
                      t.priority >= 0,
                  "solve_ik: weights must be finite and non-negative, priorities non-negative");
  }
  for (const IkTarget& t : targets_) {
    const bool bad = (t.position && !t.position->allFinite()) ||
                     (t.orientation && !t.orientation->coeffs().allFinite()) ||
                     !t.point_in_effector.allFinite() ||
                     (t.orientation && t.orientation->coeffs().norm() < 1e-12);
    if (bad) {
      result.status = IkStatus::kSingular;
      result.singular = true;
      return result;
    }
  }
  prepare(q);
  clamp_box(w_.q);  // a start pose outside the limits is clamped first
  // Normalised target quaternions are taken as given; evaluate() normalises the difference.
  TargetError best_worst;
  double best_energy = evaluate(w_.q, w_.error, best_worst);
  w_.best = w_.q;
  Stop stop = Stop::kBudget;
  Stop best_stop = Stop::kBudget;  // how the attempt that found the best pose ended
  for (int attempt = 0;; ++attempt) {
    TargetError worst;
    double energy = 0.0;
    if (w_.dofs.empty() || rows_ == 0) {
      energy = evaluate(w_.q, w_.error, worst);
      stop = within_tolerance(worst) ? Stop::kConverged : Stop::kStuck;
    } else {
      switch (o_.method) {
        case IkMethod::kLevenbergMarquardt:
          stop = attempt_lm(worst, energy);
          break;
        case IkMethod::kCcd:
          stop = attempt_ccd(worst, energy);
          break;
        case IkMethod::kFabrik:
          stop = attempt_fabrik(worst, energy);
          break;
        default:
          stop = attempt_jacobian(worst, energy);
          break;
      }
    }
    if (energy < best_energy || stop == Stop::kConverged || attempt == 0) {
      best_energy = energy;
      best_worst = worst;
      best_stop = stop;
      w_.best = w_.q;
    }
    if (stop == Stop::kConverged || stop == Stop::kBudget || w_.dofs.empty() || rows_ == 0) break;
    if (attempt >= o_.max_restarts) break;
    result.restarts = attempt + 1;
    randomise(w_.q);
  }
  // Report on the best pose.
  evaluate(w_.best, w_.error, best_worst);
  fill_jacobian(w_.best, w_.jacobian);
  // The rank test (an SVD) only where it can explain an unconverged solve.
  result.singular = !within_tolerance(best_worst) && rank_deficient(w_.jacobian);
  result.iterations = iterations_;
  result.position_error = best_worst.position;
  result.orientation_error = best_worst.orientation;
  if (within_tolerance(best_worst)) {
    result.status = IkStatus::kConverged;
  } else if (best_stop == Stop::kBudget || best_stop == Stop::kStalled) {
    result.status = IkStatus::kBudgetExhausted;
  } else if ((best_stop == Stop::kStuck && result.singular) || w_.jacobian.isZero(0.0)) {
    // Stuck at a rank-deficient Jacobian, or no active DOF moves any target at all.
    result.status = IkStatus::kSingular;
  } else {
    result.status = IkStatus::kReachedClosest;
  }
  std::copy(w_.best.begin(), w_.best.end(), q.begin());
  return result;
}

}  // namespace

IkResult solve_ik(const Skeleton& skeleton, std::span<const IkTarget> targets, std::span<double> q,
                  const IkOptions& options, IkScratch* scratch) {
  KINEMA_ASSERT(q.size() == skeleton.position_count(), "solve_ik: q has the wrong size");
  KINEMA_ASSERT(options.rest_pose.empty() || options.rest_pose.size() == skeleton.position_count(),
                "solve_ik: rest_pose has the wrong size");
  KINEMA_ASSERT(options.max_change.empty() || options.max_change.size() == skeleton.dof_count(),
                "solve_ik: max_change has the wrong size");
  for (const int dof : options.active_dofs) {
    KINEMA_ASSERT(dof >= 0 && static_cast<std::size_t>(dof) < skeleton.dof_count(),
                  "solve_ik: active DOF out of range");
  }
  IkScratch local;
  Solver solver(skeleton, targets, options, scratch ? *scratch : local);
  return solver.run(q);
}

TargetError target_error(std::span<const math::RigidTransform> world, const IkTarget& target) {
  KINEMA_ASSERT(target.effector.valid() && target.effector.index() < world.size(),
                "target_error: effector out of range");
  const math::RigidTransform& x = world[target.effector.index()];
  TargetError e;
  if (target.position) e.position = (*target.position - x.apply(target.point_in_effector)).norm();
  if (target.orientation)
    e.orientation = x.rotation.angularDistance(target.orientation->normalized());
  return e;
}

std::string_view to_string(IkStatus status) noexcept {
  switch (status) {
    case IkStatus::kConverged:
      return "converged";
    case IkStatus::kReachedClosest:
      return "reached_closest";
    case IkStatus::kSingular:
      return "singular";
    case IkStatus::kBudgetExhausted:
      return "budget_exhausted";
  }
  return "unknown";
}

std::string_view to_string(IkMethod method) noexcept {
  switch (method) {
    case IkMethod::kTranspose:
      return "transpose";
    case IkMethod::kPseudoInverse:
      return "pinv";
    case IkMethod::kDls:
      return "dls";
    case IkMethod::kSdls:
      return "sdls";
    case IkMethod::kLevenbergMarquardt:
      return "lm";
    case IkMethod::kCcd:
      return "ccd";
    case IkMethod::kFabrik:
      return "fabrik";
  }
  return "unknown";
}

std::optional<IkMethod> method_from_string(std::string_view name) noexcept {
  for (const IkMethod m :
       {IkMethod::kTranspose, IkMethod::kPseudoInverse, IkMethod::kDls, IkMethod::kSdls,
        IkMethod::kLevenbergMarquardt, IkMethod::kCcd, IkMethod::kFabrik}) {
    if (to_string(m) == name) return m;
  }
  return std::nullopt;
}

}  // namespace kinema::ik
