// The report of a solve (docs/report.md): one self-contained HTML file, every script and datum inlined, made
// from Debian's Chart.js (plots) and three.js (the 3-D view of the cell): the verdict and its reasons first,
// the calibrated frames and intrinsics with their sigmas,
// reprojection RMS per camera, target and snapshot (in units of each camera's noise), residual vectors over
// each camera's image with the corners' coverage, residual histograms against the noise used, robot pose
// corrections, dropped observations by image, strong correlations and the frames' sigmas, and the cell in 3-D
// with 95 % ellipsoids scaled up to be seen.
#pragma once

#include <string>

namespace cellcal {

// Where the libraries are read from (Debian's libjs-chart.js and libjs-three), unless CELLCAL_JS_DIR names a
// folder holding chart.min.js, three.min.js and OrbitControls.js.
struct ReportLibraries {
  std::string chart_js, three_js, orbit_controls_js;
};
ReportLibraries FindReportLibraries();  // throws InputError naming the package to install

// The report of `result_path` (a result of `cellcal solve` on the dataset in `dataset_dir`).
std::string ReportHtml(const std::string& dataset_dir, const std::string& result_path);

}  // namespace cellcal
