#pragma once
/// @file
/// The options of a seeded RANSAC (random sample consensus: Fischler & Bolles 1981), shared by
/// every robust estimator of mocap — the wand calibration's essential matrix
/// (mocap/calibrate/wand.hpp) and triangulation's robust camera selection
/// (mocap/triangulate/triangulate.hpp). Each estimator draws its own minimal samples (8
/// correspondences, 2 cameras) and keeps the largest consensus set; these say how many trials,
/// what counts as an inlier, and the seed that makes the result reproducible.
#include <cstdint>

#include "kinema/core/result.hpp"

namespace kinema::mocap {

struct RansacOptions {
  int trials = 64;            ///< Minimal samples drawn (≥ 1); a fixed count, no early exit.
  double threshold_px = 2.0;  ///< Inlier test (pixels): the estimator's error must not exceed it.
  std::uint64_t seed = 1;     ///< The same seed (and input) gives the same consensus.

  /// kInvalidArgument, naming the field, when trials < 1 or threshold_px is not finite and > 0.
  [[nodiscard]] core::Result<void> validate() const;
};

}  // namespace kinema::mocap
