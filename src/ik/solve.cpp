// solve_ik: the public functions, the solver's set-up, evaluation, limits and restart loop. The
// attempts of each method live in jacobian_steps.cpp, ccd.cpp and fabrik.cpp (see solver.hpp).
#include "kinema/ik/solve.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "random_pose.hpp"
#include "solver.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/core/enum_names.hpp"
#include "kinema/math/axis_angle.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/jacobian.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::ik {
namespace detail {

using math::Quat;
using math::Vec3;
using skeleton::JointId;

void Solver::collect_dofs() {
  auto& dofs = w_.dofs;
  dofs.clear();
  if (!o_.active_dofs.empty()) {
    dofs.assign(o_.active_dofs.begin(), o_.active_dofs.end());
  } else {
    std::vector<std::uint8_t>& moves = w_.moves;
    moves.assign(s_.joint_count(), 0);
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

// Scalar DOFs: where their value sits in q, and their box (limits ∩ max_change around the start).
void Solver::prepare_box(std::span<const double> q) {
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
}

// Rows: 3 per position target, 3 per orientation target; weights √w so that the squared residual
// carries w, scaled by 10⁻³ per priority level where priorities are not strict.
void Solver::prepare_rows() {
  strict_priorities_ = o_.method == IkMethod::kPseudoInverse || o_.method == IkMethod::kDls;
  rows_ = 0;
  w_.row_weight.clear();
  w_.row_level.clear();
  w_.row_energy_scale.clear();
  int lowest = 0;
  for (const IkTarget& t : targets_) lowest = std::max(lowest, t.priority);
  levels_ = lowest + 1;
  for (const IkTarget& t : targets_) {
    const double scale = strict_priorities_ ? 1.0 : std::pow(1e-3, t.priority);
    for (int r = 0; r < (t.position ? 3 : 0); ++r) {
      w_.row_weight.push_back(std::sqrt(t.position_weight * scale));
      w_.row_level.push_back(t.priority);
    }
    for (int r = 0; r < (t.orientation ? 3 : 0); ++r) {
      w_.row_weight.push_back(std::sqrt(t.orientation_weight * scale));
      w_.row_level.push_back(t.priority);
    }
    rows_ += (t.position ? 3 : 0) + (t.orientation ? 3 : 0);
    w_.row_energy_scale.resize(static_cast<std::size_t>(rows_),
                               strict_priorities_ ? std::pow(1e-6, t.priority) : 1.0);
  }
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
  prepare_box(q);
  w_.frozen.assign(static_cast<std::size_t>(n), 0);
  prepare_rows();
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
      worst.position_m = std::max(worst.position_m, e.norm());
      row += 3;
    }
    if (t.orientation) {
      Quat d = *t.orientation * x.rotation.conjugate();
      if (d.w() < 0.0) d.coeffs() = -d.coeffs();
      const Vec3 e = math::rotvec_from_quat(d.normalized());
      error.segment<3>(row) = e;
      worst.orientation_rad = std::max(worst.orientation_rad, e.norm());
      row += 3;
    }
  }
  double energy = 0.0;
  for (Eigen::Index r = 0; r < rows_; ++r) {
    error[r] *= w_.row_weight[static_cast<std::size_t>(r)];
    energy += w_.row_energy_scale[static_cast<std::size_t>(r)] * error[r] * error[r];
  }
  return 0.5 * energy;
}

void Solver::fill_jacobian(std::span<const double> q, Eigen::MatrixXd& jacobian) {
  // No active DOF: nothing to fill (and an empty matrix has no data to take rows of).
  if (jacobian.cols() == 0) return;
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
    jacobian.row(r) *= w_.row_weight[static_cast<std::size_t>(r)];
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

void Solver::randomise(std::span<double> q) {
  std::copy(w_.start.begin(), w_.start.end(), q.begin());
  randomise_dofs(s_, w_.dofs, w_.lower, w_.upper, rng_, q);
  clamp_box(q);
}

bool Solver::has_degenerate_target() const {
  for (const IkTarget& t : targets_) {
    const bool bad = (t.position && !t.position->allFinite()) ||
                     (t.orientation && !t.orientation->coeffs().allFinite()) ||
                     !t.point_in_effector.allFinite() ||
                     (t.orientation && t.orientation->coeffs().norm() < 1e-12);
    if (bad) return true;
  }
  return false;
}

Stop Solver::attempt(TargetError& worst, double& energy) {
  if (w_.dofs.empty() || rows_ == 0) {
    energy = evaluate(w_.q, w_.error, worst);
    return within_tolerance(worst) ? Stop::kConverged : Stop::kStuck;
  }
  switch (o_.method) {
    case IkMethod::kLevenbergMarquardt:
      return attempt_lm(worst, energy);
    case IkMethod::kCcd:
      return attempt_ccd(worst, energy);
    case IkMethod::kFabrik:
      return attempt_fabrik(worst, energy);
    default:
      return attempt_jacobian(worst, energy);
  }
}

void Solver::report(Stop best_stop, IkResult& result) {
  TargetError best_worst;
  evaluate(w_.best, w_.error, best_worst);
  fill_jacobian(w_.best, w_.jacobian);
  // The rank test (an SVD) only where it can explain an unconverged solve.
  result.singular = !within_tolerance(best_worst) && rank_deficient(w_.jacobian);
  result.iterations = iterations_;
  result.position_error_m = best_worst.position_m;
  result.orientation_error_rad = best_worst.orientation_rad;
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
  if (has_degenerate_target()) {
    result.status = IkStatus::kSingular;
    result.singular = true;
    return result;
  }
  prepare(q);
  clamp_box(w_.q);  // a start pose outside the limits is clamped first
  // Normalised target quaternions are taken as given; evaluate() normalises the difference.
  TargetError best_worst;
  double best_energy = evaluate(w_.q, w_.error, best_worst);
  w_.best = w_.q;
  Stop best_stop = Stop::kBudget;  // how the attempt that found the best pose ended
  for (int attempt_index = 0;; ++attempt_index) {
    TargetError worst;
    double energy = 0.0;
    const Stop stop = attempt(worst, energy);
    if (energy < best_energy || stop == Stop::kConverged || attempt_index == 0) {
      best_energy = energy;
      best_worst = worst;
      best_stop = stop;
      w_.best = w_.q;
    }
    if (stop == Stop::kConverged || stop == Stop::kBudget || w_.dofs.empty() || rows_ == 0) break;
    if (attempt_index >= o_.max_restarts) break;
    result.restarts = attempt_index + 1;
    randomise(w_.q);
  }
  report(best_stop, result);
  std::copy(w_.best.begin(), w_.best.end(), q.begin());
  return result;
}

}  // namespace detail

namespace {

constexpr std::array<IkMethod, 7> kMethods{
    IkMethod::kTranspose,          IkMethod::kPseudoInverse, IkMethod::kDls,   IkMethod::kSdls,
    IkMethod::kLevenbergMarquardt, IkMethod::kCcd,           IkMethod::kFabrik};
constexpr std::array<IkStatus, 4> kStatuses{IkStatus::kConverged, IkStatus::kReachedClosest,
                                            IkStatus::kSingular, IkStatus::kBudgetExhausted};

using core::parse_enum;

bool finite_non_negative(double x) { return std::isfinite(x) && x >= 0.0; }

}  // namespace

core::Result<void> IkOptions::validate(const skeleton::Skeleton& skeleton) const {
  const auto bad = [](std::string_view field, std::string_view what) {
    return core::invalid_argument(fmt::format("IK options: {} {}", field, what));
  };
  for (const auto& [value, field] :
       {std::pair{position_tolerance_m, "position_tolerance_m"},
        std::pair{orientation_tolerance_rad, "orientation_tolerance_rad"},
        std::pair{max_seconds, "max_seconds"}, std::pair{damping, "damping"},
        std::pair{rest_weight, "rest_weight"},
        std::pair{limit_avoidance_weight, "limit_avoidance_weight"}}) {
    if (!finite_non_negative(value))
      return bad(field, fmt::format("{} must be finite and ≥ 0", value));
  }
  if (!(max_step > 0.0) || !std::isfinite(max_step))
    return bad("max_step", fmt::format("{} must be finite and > 0", max_step));
  for (const auto& [value, field] : {std::pair{max_iterations, "max_iterations"},
                                     std::pair{iterations_per_attempt, "iterations_per_attempt"},
                                     std::pair{max_restarts, "max_restarts"}}) {
    if (value < 0) return bad(field, fmt::format("{} must be ≥ 0", value));
  }
  for (const int dof : active_dofs) {
    if (dof < 0 || static_cast<std::size_t>(dof) >= skeleton.dof_count())
      return bad("active_dofs",
                 fmt::format("holds DOF {} of a skeleton with {} DOFs", dof, skeleton.dof_count()));
  }
  if (!rest_pose.empty() && rest_pose.size() != skeleton.position_count())
    return bad("rest_pose", fmt::format("has {} values for a pose of {}", rest_pose.size(),
                                        skeleton.position_count()));
  if (!std::all_of(rest_pose.begin(), rest_pose.end(), [](double v) { return std::isfinite(v); }))
    return bad("rest_pose", "must be finite");
  if (!max_change.empty() && max_change.size() != skeleton.dof_count())
    return bad("max_change",
               fmt::format("has {} values for {} DOFs", max_change.size(), skeleton.dof_count()));
  if (!std::all_of(max_change.begin(), max_change.end(), [](double v) { return v >= 0.0; }))
    return bad("max_change", "values must be ≥ 0");
  return core::ok();
}

IkScratch::IkScratch(std::unique_ptr<detail::IkBuffers> buffers) noexcept
    : buffers_(std::move(buffers)) {}
IkScratch::IkScratch(IkScratch&&) noexcept = default;
IkScratch& IkScratch::operator=(IkScratch&&) noexcept = default;
IkScratch::~IkScratch() = default;

IkScratch make_ik_scratch(const skeleton::Skeleton& skeleton) {
  auto buffers = std::make_unique<detail::IkBuffers>();
  buffers->joint_count = skeleton.joint_count();
  buffers->position_count = skeleton.position_count();
  buffers->dof_count = skeleton.dof_count();
  buffers->world.resize(skeleton.joint_count());
  for (auto* v : {&buffers->q, &buffers->best, &buffers->trial, &buffers->start})
    v->reserve(skeleton.position_count());
  for (auto* v : {&buffers->step, &buffers->lower, &buffers->upper})
    v->reserve(skeleton.dof_count());
  buffers->dofs.reserve(skeleton.dof_count());
  buffers->position_of_dof.reserve(skeleton.dof_count());
  buffers->frozen.reserve(skeleton.dof_count());
  buffers->moves.reserve(skeleton.joint_count());
  buffers->chain.reserve(skeleton.joint_count());
  buffers->points.reserve(skeleton.joint_count() + 1);
  buffers->lengths.reserve(skeleton.joint_count());
  return IkScratch(std::move(buffers));
}

IkResult solve_ik(const skeleton::Skeleton& skeleton, std::span<const IkTarget> targets,
                  std::span<double> q, const IkOptions& options, IkScratch& scratch) {
  KINEMA_ASSERT(q.size() == skeleton.position_count(), "solve_ik: q has the wrong size");
  const core::Result<void> valid = options.validate(skeleton);
  KINEMA_ASSERT(valid.has_value(), valid.error().message);
  KINEMA_ASSERT(scratch.buffers_ != nullptr, "solve_ik: the scratch was moved from");
  detail::IkBuffers& buffers = *scratch.buffers_;
  KINEMA_ASSERT(buffers.joint_count == skeleton.joint_count() &&
                    buffers.position_count == skeleton.position_count() &&
                    buffers.dof_count == skeleton.dof_count(),
                "solve_ik: the scratch was made for another skeleton");
  detail::Solver solver(skeleton, targets, options, buffers);
  return solver.run(q);
}

IkResult solve_ik(const skeleton::Skeleton& skeleton, std::span<const IkTarget> targets,
                  std::span<double> q, const IkOptions& options) {
  IkScratch scratch = make_ik_scratch(skeleton);
  return solve_ik(skeleton, targets, q, options, scratch);
}

TargetError target_error(std::span<const math::RigidTransform> world, const IkTarget& target) {
  KINEMA_ASSERT(target.effector.valid() && target.effector.index() < world.size(),
                "target_error: effector out of range");
  const math::RigidTransform& x = world[target.effector.index()];
  TargetError e;
  if (target.position) e.position_m = (*target.position - x.apply(target.point_in_effector)).norm();
  if (target.orientation)
    e.orientation_rad = x.rotation.angularDistance(target.orientation->normalized());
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

core::Result<IkStatus> parse_ik_status(std::string_view name) {
  return parse_enum(name, kStatuses, "IK status");
}

core::Result<IkMethod> parse_ik_method(std::string_view name) {
  return parse_enum(name, kMethods, "IK method");
}

}  // namespace kinema::ik
