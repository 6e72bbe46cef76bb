// Small helpers of the YAML writers: number lists and poses in the project's own keys (translation_m,
// quaternion_wxyz), lengths with their unit in the key. Numbers are written shortest round-trip.
#pragma once

#include <string>

#include "io/text_format.h"
#include "problems/geometry.h"

namespace cellcal {

inline std::string Vec(const double* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + FormatDouble(v[i]);
  return s + "]";
}

inline std::string PoseYaml(const Pose& p) {
  const Eigen::Quaterniond q = p.rotation.normalized();
  const double qv[4] = {q.w(), q.x(), q.y(), q.z()};
  return "{translation_m: " + Vec(p.translation.data(), 3) + ", quaternion_wxyz: " + Vec(qv, 4) + "}";
}

inline std::string LengthKey(const std::string& key, double metres) {
  return key + "_m: " + FormatDouble(metres);
}

}  // namespace cellcal
