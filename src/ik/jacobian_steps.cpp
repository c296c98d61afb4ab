// The Jacobian-based attempts of solve_ik: Jacobian transpose (Buss 2004), pseudo-inverse and
// damped least squares with strict priorities, selectively damped least squares (Buss & Kim
// 2005) and Levenberg–Marquardt (Nielsen 1999), with the limit-aware step and the backtracking
// they share.
#include <algorithm>
#include <cmath>

#include "solver.hpp"

namespace kinema::ik::detail {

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
      count += w_.row_level[static_cast<std::size_t>(r)] == level ? 1 : 0;
    if (count == 0) continue;
    Eigen::MatrixXd& jl = w_.level_jacobian;
    Eigen::VectorXd& el = w_.level_error;
    jl.resize(count, n);
    el.resize(count);
    for (int r = 0, i = 0; r < rows_; ++r) {
      if (w_.row_level[static_cast<std::size_t>(r)] != level) continue;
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
    limit_aware_step();
    if (!accept_step(energy, worst)) {
      evaluate(w_.q, w_.error, worst);  // restore world transforms of the kept pose
      return Stop::kStuck;
    }
    // Progress is judged on the unscaled error, so a lower priority level's progress counts.
    if (const auto stop =
            window_check(window, 0.5 * w_.error.squaredNorm(), stationarity, stall_ratio))
      return *stop;
  }
}

void Solver::limit_aware_step() {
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
}

// Backtracking on the method's step; where it fails (a pseudo-inverse step blown up near a
// singularity) the gradient (transpose) step, so a descent direction is always tried. With strict
// priorities the highest level's step alone competes with the full step: a lower level's
// null-space step is only first-order harmless and may spoil the higher level.
bool Solver::accept_step(double& energy, TargetError& worst) {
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
  return improved;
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

}  // namespace kinema::ik::detail
