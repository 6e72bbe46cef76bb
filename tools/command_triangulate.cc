// `cellcal triangulate --calibration=RESULT --detections=FILE --out=FILE`: 3-D points from the 2-D detections
// of two or more calibrated cameras, with their covariance split into the pixels' and the cameras' parts
// (docs/localisation.md; solver/localise/triangulation.h).
#include <algorithm>
#include <cmath>
#include <iostream>

#include "io/atomic_file.h"
#include "io/localisation_io.h"
#include "problems/errors.h"
#include "solver/localise/track.h"
#include "tools/commands.h"
#include "tools/flags.h"

DEFINE_string(detections, "", "the 2-D detections (frame,time_s,camera,id,u_px,v_px), CSV");

namespace cellcal {
namespace {

void PrintCounts(const Calibration& cal,
                 size_t detections,
                 const std::vector<LocalisedPoint>& points,
                 double gate_sigmas) {
  long n[4] = {0, 0, 0, 0}, gated = 0;  // by status: point, ray, inconsistent, failed
  std::vector<double> sigma_mm;
  for (const LocalisedPoint& p : points) {
    gated += static_cast<long>(p.point.gated.size());
    using S = TriangulatedPoint::Status;
    const S s = p.point.status;
    ++n[s == S::kPoint ? 0 : s == S::kRay ? 1 : s == S::kInconsistent ? 2 : 3];
    if (s == S::kPoint) sigma_mm.push_back(1e3 * std::sqrt(p.point.covariance_m2.trace()));
  }
  std::sort(sigma_mm.begin(), sigma_mm.end());
  std::cout << "triangulated " << points.size() << " points from " << detections << " detections in "
            << cal.cameras.size() << " cameras: " << n[0] << " points";
  if (!sigma_mm.empty()) std::cout << " (median 1-sigma " << sigma_mm[sigma_mm.size() / 2] << " mm, 3-D)";
  std::cout << ", " << n[1] << " rays (seen by one camera), " << n[2] << " inconsistent, " << n[3]
            << " failed; " << gated << " views left out beyond " << gate_sigmas << " sigma -> " << FLAGS_out
            << "\n";
}

int Run() {
  CheckOutputFile(FLAGS_out, "--out");
  const LocalisationOptions opt = LocalisationOptionsFromFlags();
  const Calibration cal = CalibrationFromFlags(opt, /*fixed_cameras_only=*/false);
  const std::vector<Detection> detections = ReadDetections(FLAGS_detections, cal);
  const std::vector<LocalisedPoint> points = Localise(cal, detections, opt);
  WriteFileAtomically(FLAGS_out, PointsCsvText(points));
  PrintCounts(cal, detections.size(), points, opt.triangulation.gate_sigmas);
  ReportNoiseFactor(NoiseFactor(points), opt.pixel_noise_px.has_value());
  for (const LocalisedPoint& p : points)
    if (!p.point.message.empty())
      std::cerr << "warning: " << p.id << " frame " << p.frame << ": " << p.point.message << "\n";
  return kExitOk;
}

}  // namespace

void ReportNoiseFactor(double factor, bool noise_given) {
  if (!std::isfinite(factor)) {
    std::cout << "the assumed pixel noise cannot be checked: no point was seen by three or more cameras\n";
    return;
  }
  std::cout << "reprojection errors are " << factor
            << " times what the assumed noise predicts (1 = as assumed)\n";
  if (factor > 1.5 || factor < 0.67)
    std::cerr << "warning: the detections scatter " << factor << " times the assumed pixel noise"
              << (noise_given ? " (--pixel_noise)" : " (the calibration's, for its own targets)")
              << ": the reported covariances are " << (factor > 1 ? "too small" : "too large")
              << " by about that factor; give --pixel_noise as the detector's own 1-sigma\n";
}

Command TriangulateCommand() {
  return {
      "triangulate",
      "3-D points from the 2-D detections of two or more calibrated cameras, with their covariance",
      Flags({{CalibrationFlag(), Flag("detections", "=FILE").Required(),
              OutFlag("=FILE", "the triangulated points to write (CSV, docs/format.md §11.3)")},
             LocalisationFlags("every detection's 1-sigma per image axis, px (if not given: each camera's "
                               "pixel noise in the calibration)")}),
      Run};
}

}  // namespace cellcal
