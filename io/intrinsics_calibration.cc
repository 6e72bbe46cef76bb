// Intrinsic calibration from image files (io/intrinsics_calibration.h).
#include "io/intrinsics_calibration.h"

#include <algorithm>
#include <opencv2/core.hpp>

#include "detect/detection.h"
#include "io/atomic_file.h"
#include "io/image_source.h"
#include "problems/errors.h"
#include "problems/parallel.h"
#include "solver/conventions.h"

namespace cellcal {
namespace {

std::string NotFound(const TargetGeometry& target) {
  if (target.kind == TargetKind::kChessboard) return "chessboard not found";
  if (target.kind == TargetKind::kCharuco) return "board not found (fewer than 6 corners)";
  return "circle grid not found (it is found whole or not at all)";
}

void RefuseSwappedLayout(const std::vector<ImageDetections>& all,
                         const TargetGeometry& target,
                         const std::string& flag,
                         const std::string& spec) {
  for (const LayoutEvidence& e : SwappedBoardLayouts(all))
    throw InputError(
        flag, 0, "",
        "the board's layout looks swapped: the markers found fit " + std::to_string(target.rows) + "x" +
            std::to_string(target.cols) + " squares (median RMS " + FormatPx(e.swapped_px) + " over " +
            std::to_string(e.images) + " images) far better than the declared " +
            std::to_string(target.cols) + "x" + std::to_string(target.rows) + " (" + FormatPx(e.declared_px) +
            "): give " + std::to_string(target.rows) + "x" + std::to_string(target.cols) + " in " + spec);
}

IntrinsicsResult Calibrate(const std::vector<CalibrationView>& views,
                           const TargetGeometry& target,
                           const CalibrationImages& images,
                           const IntrinsicsOptions& opt,
                           const std::string& before,
                           const std::string& after) {
  try {
    return CalibrateIntrinsics(views, target, images.width_px, images.height_px, opt);
  } catch (const UnsolvableError& e) {
    throw UnsolvableError({before + e.what() + after});
  }
}

cv::Mat Row(const std::vector<double>& v) { return cv::Mat(v).reshape(1, 1); }

}  // namespace

CalibrationImages FindCalibrationViews(const std::vector<std::string>& images,
                                       const TargetGeometry& target,
                                       const std::string& flag,
                                       const std::string& spec,
                                       int threads) {
  CalibrationImages out;
  out.tried = images.size();
  // Read and searched in parallel, then taken in the images' order, OpenCV's own threads off meanwhile. On
  // one thread the corners are the same every run; on two, 2 of 6 runs differed in the 12th digit, a cause
  // inside the detection under concurrency not found.
  const OpenCvThreadsOff serial_opencv;
  std::vector<ImageDetections> found(images.size());
  std::vector<std::string> whys(images.size());
  std::vector<char> ok(images.size(), 0);
  ParallelFor(images.size(), threads, [&](size_t i) {
    const cv::Mat grey = ReadImage(images[i], /*colour=*/false, &whys[i]);
    ok[i] = !grey.empty() && DetectInImage(grey, {target}, &found[i], &whys[i]);
  });
  std::vector<ImageDetections> all;
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string& path = images[i];
    const ImageDetections& det = found[i];
    if (!ok[i]) {
      out.failed.push_back(path + ": " + whys[i]);
      continue;
    }
    all.push_back(det);
    if (det.targets.empty()) {
      out.failed.push_back(path + ": " + NotFound(target));
      continue;
    }
    if (out.width_px == 0) out.width_px = det.width_px, out.height_px = det.height_px;
    if (det.width_px != out.width_px || det.height_px != out.height_px)
      throw InputError(path + ": image size " + std::to_string(det.width_px) + "x" +
                       std::to_string(det.height_px) + " differs from the first image's " +
                       std::to_string(out.width_px) + "x" + std::to_string(out.height_px));
    out.views.push_back({path, det.targets[0].ids, det.targets[0].pixels_px});
  }
  RefuseSwappedLayout(all, target, flag, spec);
  return out;
}

IntrinsicsCalibration CalibrateFromViews(const CalibrationImages& images,
                                         const TargetGeometry& target,
                                         const IntrinsicsOptions& opt,
                                         bool drop_outliers,
                                         const std::string& source) {
  IntrinsicsCalibration c;
  c.views = images.views;
  c.result = Calibrate(
      c.views, target, images, opt, "cannot calibrate from " + source + ": ",
      " (" + std::to_string(c.views.size()) + " of " + std::to_string(images.tried) + " images usable)");
  if (drop_outliers && !c.result.outlier_images.empty()) {
    const std::vector<std::string>& outliers = c.result.outlier_images;
    constexpr size_t kMinViewsLeft = 5;
    std::vector<CalibrationView> kept;
    std::vector<std::string> dropped;
    for (const CalibrationView& v : c.views)
      if (std::find(outliers.begin(), outliers.end(), v.name) == outliers.end())
        kept.push_back(v);
      else
        dropped.push_back(v.name);
    if (kept.size() < kMinViewsLeft || 2 * kept.size() < c.views.size()) {
      c.kept_note = "the " + std::to_string(dropped.size()) + " outlier image(s) were kept: only " +
                    std::to_string(kept.size()) + " of " + std::to_string(c.views.size()) +
                    " images would be left without them";
    } else {
      c.result = Calibrate(kept, target, images, opt, "cannot calibrate without the outlier images: ", "");
      c.views = kept;
      c.dropped = dropped;
    }
  }
  std::vector<Eigen::Vector2d> pixels;
  for (const CalibrationView& v : c.views) pixels.insert(pixels.end(), v.pixels.begin(), v.pixels.end());
  c.coverage = MeasureCoverage(pixels, c.result.intrinsics);
  return c;
}

void WriteIntrinsicsFile(const std::string& path, const IntrinsicsCalibration& c, int width, int height) {
  const IntrinsicsResult& r = c.result;
  // Written to a temporary name and renamed: the file appears whole or not at all.
  WriteFileAtomicallyWith(path, ".yml", [&](const std::string& tmp) {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE);
    if (!fs.isOpened()) throw InputError(path, 0, "", "cannot write the file");
    fs << "image_width" << width << "image_height" << height;
    fs << "camera_matrix"
       << cv::Mat(cv::Matx33d(r.intrinsics.fx_px, 0, r.intrinsics.cx_px, 0, r.intrinsics.fy_px,
                              r.intrinsics.cy_px, 0, 0, 1));
    fs << "distortion_coefficients" << Row(r.intrinsics.distortion);
    fs << "avg_reprojection_error" << r.rms_px << "sigma0" << r.sigma0;
    fs << "parameters"
       << "[";
    for (const auto& n : r.names) fs << n;
    fs << "]"
       << "parameter_sigmas" << Row(r.sigma);
    fs << "parameter_sigmas_opencv_convention" << Row(r.sigma_opencv_convention);
    // Read back by cell.yaml's intrinsics_file: solve carries it into the extrinsics, or uses it as the prior
    // of --refine_intrinsics.
    cv::Mat full(static_cast<int>(r.full_covariance.rows()), static_cast<int>(r.full_covariance.cols()),
                 CV_64F);
    for (int i = 0; i < full.rows; ++i)
      for (int j = 0; j < full.cols; ++j) full.at<double>(i, j) = r.full_covariance(i, j);
    fs << "intrinsics_covariance" << full;
    fs << "nframes" << static_cast<int>(c.views.size());
    // The images this calibration flags and still used: a solve that reads the file says so.
    fs << "flagged_images_used"
       << "[";
    for (const std::string& name : r.outlier_images) fs << name;
    fs << "]";
    fs << "coverage_cells_seen" << c.coverage.cells_seen << "coverage_cells" << c.coverage.cells;
    fs << "coverage_max_radius" << c.coverage.max_radius;
    fs.release();
  });
}

nlohmann::json IntrinsicsJson(const IntrinsicsCalibration& c, const CalibrationImages& images) {
  const IntrinsicsResult& r = c.result;
  nlohmann::json j;
  j["fx_px"] = r.intrinsics.fx_px, j["fy_px"] = r.intrinsics.fy_px, j["cx_px"] = r.intrinsics.cx_px,
  j["cy_px"] = r.intrinsics.cy_px;
  j["distortion"] = r.intrinsics.distortion;
  j["rms_px"] = r.rms_px, j["opencv_rms_px"] = r.opencv_rms_px, j["sigma0"] = r.sigma0;
  for (size_t i = 0; i < r.names.size(); ++i) j["sigma"][r.names[i]] = r.sigma[i];
  for (size_t i = 0; i < r.names.size(); ++i)
    j["sigma_opencv_convention"][r.names[i]] = r.sigma_opencv_convention[i];
  for (const auto& [name, rms] : r.per_image_rms_px) j["per_image_rms_px"][name] = rms;
  j["outlier_images"] = r.outlier_images;
  j["failed_images"] = images.failed;
  j["dropped_images"] = c.dropped;
  if (!c.kept_note.empty()) j["outliers_kept"] = c.kept_note;
  const ImageCoverage& cov = c.coverage;
  j["coverage"] = {{"cells_seen", cov.cells_seen}, {"cells", cov.cells}, {"min_radius", cov.min_radius},
                   {"max_radius", cov.max_radius}, {"poor", cov.Poor()}, {"finding", cov.Describe()}};
  return j;
}

}  // namespace cellcal
