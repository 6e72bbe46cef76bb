// Frame files: truth.yaml of a simulated dataset and the frames of a result file share one schema (docs/
// format.md): format, kind (truth or result), provenance, the simulated pixel noise, every frame with its
// parent and its pose in the parent (and, in a result, its covariance), and the injected outliers. The keys
// are written and read from one table, so the writer and the reader cannot drift apart.
#pragma once

#include <string>
#include <vector>

#include "problems/cell.h"

namespace cellcal {

constexpr int kFormatVersion = 1;

// The keys of a frame file.
struct FrameFileSchema {
  // Top level of every frame file, then the sections a result file adds after them (read past, not back).
  static const std::vector<std::string>& TopKeys();
  static const std::vector<std::string>& ResultKeys();
  // One frame: name, kind, parent, pose; a result adds sigma_rotation_deg, sigma_translation_mm, covariance.
  static const std::vector<std::string>& FrameKeys();
  // One injected outlier: snapshot, camera, target, point, kind.
  static const std::vector<std::string>& OutlierKeys();
};

// The text of a frame file of kind "truth" or "result" (a result writer appends its sections after it).
std::string TruthYamlText(const Truth& truth, const std::string& kind = "truth");

// Reads a truth or result file: frame names, kinds, parents, poses and covariances are checked.
Truth ReadTruth(const std::string& path);

}  // namespace cellcal
