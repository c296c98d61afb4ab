#pragma once
// A subject for the fitting tests: the scale of a CMU-named joint's bone in a figure whose legs
// are longer and arms shorter than the generic figure: ×1.03 overall, legs ×1.08, arms ×0.92, trunk
// ×1.05 — so a calibration started from the generic proportions has real work to do.
#include <string>

namespace kinema::test {

inline double subject_bone_factor(const std::string& name) {
  const auto has = [&](const char* w) { return name.find(w) != std::string::npos; };
  double f = 1.03;
  if (has("Leg") || has("Foot") || has("Toe")) f *= 1.08;
  if (has("Arm") || has("Hand") || has("Thumb") || has("Finger")) f *= 0.92;
  if (has("Spine") || has("Neck") || has("Head") || has("Back")) f *= 1.05;
  return f;
}

}  // namespace kinema::test
