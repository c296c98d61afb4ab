#pragma once
/// @file
/// Weighted average of N rotations: Markley, Cheng, Crassidis & Oshman (2007), "Averaging
/// quaternions": the eigenvector of M = Σ wᵢ qᵢ qᵢᵀ with the largest eigenvalue. Sign-invariant
/// (q and −q count the same) and the maximum-likelihood mean for the chordal distance.

#include <span>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"

namespace kinema::math {

/// Weighted mean rotation (w ≥ 0 in the result). `weights` empty means equal weights.
/// Fails (kInvalidArgument) for no rotations, a size mismatch, a negative or non-finite weight, or
/// all weights zero. The quaternions need not be normalised (each is normalised first).
[[nodiscard]] core::Result<Quat> average_rotations(std::span<const Quat> rotations,
                                                   std::span<const double> weights = {});

}  // namespace kinema::math
