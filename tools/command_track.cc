// `cellcal track --calibration=RESULT --images=CAM=PATH,... --out=FILE`: a coloured ball found in every
// camera's image sequence or video (HSV threshold, morphology, the largest round blob, its centroid), the
// frames of the cameras paired by time, each instant triangulated, and optionally the trajectory smoothed
// (docs/localisation.md).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "detect/ball.h"
#include "io/atomic_file.h"
#include "io/image_source.h"
#include "io/localisation_io.h"
#include "io/target_spec.h"
#include "io/text_format.h"
#include "problems/errors.h"
#include "solver/localise/time_offset.h"
#include "solver/localise/trajectory_smoother.h"
#include "solver/parallel.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {
namespace {
namespace fs = std::filesystem;

// CAM=PATH,CAM=PATH (each a folder of images, a glob or a video), or a folder holding one folder or video per
// camera of the calibration, named by the camera.
std::vector<std::pair<int, std::string>> CameraSources(const Calibration& cal) {
  std::vector<std::pair<int, std::string>> out;
  if (FLAGS_images.find('=') != std::string::npos) {
    std::stringstream ss(FLAGS_images);
    for (std::string item; std::getline(ss, item, ',');) {
      const size_t eq = item.find('=');
      if (eq == std::string::npos)
        throw InputError("--images: '" + item +
                         "': expected CAMERA=PATH (a folder of images, a glob or a video)");
      const std::string camera = item.substr(0, eq);
      const int c = cal.Find(camera);
      if (c < 0)
        throw InputError("--images: '" + camera + "' is not a camera of the calibration " + cal.source);
      out.emplace_back(c, item.substr(eq + 1));
    }
  } else {
    if (!fs::is_directory(FLAGS_images))
      throw InputError("--images=" + FLAGS_images +
                       ": expected CAMERA=PATH,... or a folder with one folder or video per camera");
    for (size_t c = 0; c < cal.cameras.size(); ++c) {
      const fs::path base = fs::path(FLAGS_images) / cal.cameras[c].name;
      if (fs::is_directory(base)) {
        out.emplace_back(static_cast<int>(c), base.string());
        continue;
      }
      for (const char* ext : {".mp4", ".avi", ".mov", ".mkv", ".webm", ".m4v"})
        if (fs::exists(base.string() + ext)) {
          out.emplace_back(static_cast<int>(c), base.string() + ext);
          break;
        }
    }
  }
  if (out.size() < 2)
    throw InputError("--images=" + FLAGS_images + ": found the images of " + std::to_string(out.size()) +
                     " camera(s); localisation needs two or more");
  return out;
}

// CAM:SECONDS,... : added to that camera's frame times.
std::map<int, double> TimeOffsets(const Calibration& cal) {
  std::map<int, double> out;
  if (FLAGS_time_offset.empty()) return out;
  std::stringstream ss(FLAGS_time_offset);
  for (std::string item; std::getline(ss, item, ',');) {
    const size_t colon = item.find(':');
    const auto v = colon == std::string::npos ? std::nullopt : ParseDouble(item.substr(colon + 1));
    if (!v) throw InputError("--time_offset: '" + item + "': expected CAMERA:SECONDS");
    const int c = cal.Find(item.substr(0, colon));
    if (c < 0)
      throw InputError("--time_offset: '" + item.substr(0, colon) + "' is not a camera of the calibration");
    out[c] = *v;
  }
  return out;
}

std::string WithSuffix(const std::string& path, const std::string& suffix) {
  const fs::path p(path);
  return (p.parent_path() / (p.stem().string() + suffix)).string();
}

}  // namespace

int RunTrack() {
  RequireFlags({"calibration", "images", "out"},
               "cellcal track --calibration=RESULT --images=CAM=PATH,... --out=FILE");
  CheckOutputFile(FLAGS_out, "--out");
  if (!(FLAGS_fps > 0) || !std::isfinite(FLAGS_fps)) throw InputError("--fps: expected a frame rate > 0");
  BallDetectorOptions det;
  const auto low = ParseHsv(FLAGS_hsv_low), high = ParseHsv(FLAGS_hsv_high);
  if (!low)
    throw InputError("--hsv_low=" + FLAGS_hsv_low +
                     ": expected H,S,V with H in [0, 180], S and V in [0, 255]");
  if (!high)
    throw InputError("--hsv_high=" + FLAGS_hsv_high +
                     ": expected H,S,V with H in [0, 180], S and V in [0, 255]");
  det.hsv_low = *low, det.hsv_high = *high;
  if (!(FLAGS_min_circularity >= 0 && FLAGS_min_circularity <= 1))
    throw InputError("--min_circularity: expected a number in [0, 1]");
  det.min_circularity = FLAGS_min_circularity;
  LocalisationOptions opt;
  if (FlagGiven("pixel_noise")) {
    if (!(FLAGS_pixel_noise > 0) || !std::isfinite(FLAGS_pixel_noise))
      throw InputError("--pixel_noise: expected the detector's 1-sigma > 0 px");
    opt.pixel_noise_px = FLAGS_pixel_noise;
  }
  opt.triangulation.gate_sigmas = FLAGS_gate_sigma;
  opt.camera_uncertainty = FLAGS_camera_uncertainty;
  const Calibration cal = ReadCalibration(FLAGS_calibration);
  for (const CalibratedCamera& c : cal.cameras)
    if (c.on_flange)
      throw InputError(
          FLAGS_calibration + ": camera " + c.name +
          " is on the flange: track follows fixed cameras (give triangulate the detections with the "
          "flange poses instead)");
  if (!opt.pixel_noise_px)
    for (const CalibratedCamera& c : cal.cameras)
      if (!(c.pixel_noise_px > 0))
        throw InputError(FLAGS_calibration + ": noise.groups: no pixel noise for camera " + c.name +
                         "; give --pixel_noise (the ball detector's 1-sigma, px)");
  const auto sources = CameraSources(cal);
  std::map<int, double> offsets = TimeOffsets(cal);
  // Every camera's frames, and the ball in each (detection on every core).
  struct Track {
    int camera;
    std::vector<std::string> refs;
    std::vector<std::optional<Eigen::Vector2d>> uv;
  };
  std::vector<Track> tracks;
  std::vector<std::pair<size_t, size_t>> images;  // (track, frame)
  for (const auto& [c, path] : sources) {
    tracks.push_back({c, ListImages(path, "--images"), {}});
    tracks.back().uv.resize(tracks.back().refs.size());
    for (size_t k = 0; k < tracks.back().refs.size(); ++k) images.emplace_back(tracks.size() - 1, k);
  }
  std::vector<std::string> read_errors(images.size());
  ForEachOnAllCores(images.size(), [&](size_t i) {
    Track& t = tracks[images[i].first];
    std::string error;
    const cv::Mat image = ReadImage(t.refs[images[i].second], true, &error);
    if (image.empty()) {
      read_errors[i] = t.refs[images[i].second] + ": " + error;
      return;
    }
    if (const auto found = DetectBall(image, det)) t.uv[images[i].second] = found->centre_px;
  });
  for (const std::string& e : read_errors)
    if (!e.empty()) throw InputError(e);
  // The instants are the first camera's frames (k / fps + its offset); every other camera's ball is
  // interpolated linearly between its two frames around each instant (on its own clock, k / fps + offset).
  auto offset_of = [&](int camera) {
    const auto o = offsets.find(camera);
    return o == offsets.end() ? 0.0 : o->second;
  };
  const Track& ref = tracks[0];
  auto instant_time = [&](size_t k) { return k / FLAGS_fps + offset_of(ref.camera); };
  // Camera track t at time `time`: the frame position, and the interpolated ball if both frames have it.
  auto at = [&](const Track& t, double time, double offset, bool* covered) -> std::optional<Eigen::Vector2d> {
    const double s = (time - offset) * FLAGS_fps;
    const long k0 = static_cast<long>(std::floor(s + 1e-9));
    const double w = std::max(0.0, s - k0);
    const long k1 = w < 1e-9 ? k0 : k0 + 1;
    *covered = k0 >= 0 && k1 < static_cast<long>(t.refs.size());
    if (!*covered || !t.uv[k0] || !t.uv[k1]) return std::nullopt;
    return Eigen::Vector2d((1 - w) * *t.uv[k0] + w * *t.uv[k1]);
  };
  auto detections_with = [&](const std::vector<size_t>& which, const std::map<int, double>& with_offsets,
                             long* overlapping) {
    std::vector<Detection> out;
    *overlapping = 0;
    for (size_t k = 0; k < ref.refs.size(); ++k) {
      int cameras = 1;
      for (size_t i : which) {
        const Track& t = tracks[i];
        bool covered = true;
        std::optional<Eigen::Vector2d> uv = ref.uv[k];
        if (i != 0) {
          const auto o = with_offsets.find(t.camera);
          uv = at(t, instant_time(k), o == with_offsets.end() ? 0.0 : o->second, &covered);
          cameras += covered;
        }
        if (!uv) continue;
        Detection d;
        d.id = "ball";
        d.frame = static_cast<long>(k);
        d.time_s = instant_time(k);
        d.camera = t.camera;
        d.uv_px = *uv;
        out.push_back(d);
      }
      *overlapping += cameras >= 2;
    }
    return out;
  };
  std::vector<size_t> all(tracks.size());
  for (size_t i = 0; i < tracks.size(); ++i) all[i] = i;
  long overlapping = 0;
  detections_with(all, offsets, &overlapping);
  if (overlapping == 0 && !FLAGS_estimate_time_offset)
    throw InputError("--images: no frame of " + cal.cameras[ref.camera].name +
                     " overlaps in time with the frames of another camera (at --fps=" +
                     FormatDouble(FLAGS_fps) + "); check --fps and --time_offset");
  if (FLAGS_estimate_time_offset)
    for (size_t i = 1; i < tracks.size(); ++i) {
      const TimeOffsetEstimate e = EstimateTimeOffset(
          [&](double offset, long* points) {
            std::map<int, double> trial = offsets;
            trial[tracks[i].camera] = offset;
            long overlap = 0;
            const std::vector<Detection> d = detections_with({0, i}, trial, &overlap);
            double chi2 = 0;
            *points = 0;
            for (const LocalisedPoint& p : Localise(cal, d, opt)) {
              if (p.point.used.size() != 2 || p.point.status == TriangulatedPoint::Status::kFailed) continue;
              double c = 0;
              for (int v : p.point.used) c += p.point.view_error_sigmas[v] * p.point.view_error_sigmas[v];
              chi2 += std::min(c, opt.triangulation.gate_sigmas * opt.triangulation.gate_sigmas);
              ++*points;
            }
            return chi2;
          },
          offset_of(tracks[i].camera), 1.0 / FLAGS_fps);
      const std::string name = cal.cameras[tracks[i].camera].name;
      if (!e.found)
        throw InputError("--estimate_time_offset: camera " + name + ": " + e.message +
                         "; declare its offset with --time_offset=" + name + ":SECONDS");
      offsets[tracks[i].camera] = e.offset_s;
      std::cout << "time offset of " << name << " against " << cal.cameras[ref.camera].name << ": "
                << FormatFixed(e.offset_s, 5) << " s +- " << FormatFixed(e.sigma_s, 5) << " s (1-sigma, from "
                << e.points << " instants)\n";
      if (!e.message.empty()) std::cerr << "warning: camera " << name << ": " << e.message << "\n";
    }
  std::vector<Detection> detections = detections_with(all, offsets, &overlapping);
  std::vector<long> seen_per_camera(cal.cameras.size(), 0), images_per_camera(cal.cameras.size(), 0);
  for (const Track& t : tracks) {
    images_per_camera[t.camera] = static_cast<long>(t.refs.size());
    for (const auto& uv : t.uv) seen_per_camera[t.camera] += uv.has_value();
  }
  long paired = 0;
  {
    std::map<long, int> per_instant;
    for (const Detection& d : detections) ++per_instant[d.frame];
    for (const auto& [k, n] : per_instant) paired += n >= 2;
  }
  const std::vector<LocalisedPoint> points = Localise(cal, detections, opt);
  WriteFileAtomically(WithSuffix(FLAGS_out, "_detections.csv"), DetectionsCsvText(cal, detections));
  long n_point = 0;
  for (const LocalisedPoint& p : points) n_point += p.point.status == TriangulatedPoint::Status::kPoint;
  std::string smoothed_path;
  if (FLAGS_smooth) {
    SmootherOptions so;
    so.acceleration_sigma_m_s2 = FLAGS_smooth_accel;
    if (!(so.acceleration_sigma_m_s2 > 0))
      throw InputError("--smooth_accel: expected an acceleration > 0 m/s^2");
    std::ostringstream o;
    o << "id,frame,time_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,cov_xx_m2,cov_xy_m2,cov_xz_m2,cov_yy_m2,cov_yz_m2,"
         "cov_zz_m2\n";
    for (const SmoothedPoint& s : SmoothTrajectory(points, so)) {
      const Eigen::Matrix3d& c = s.covariance_m2;
      o << s.id << "," << s.frame << "," << FormatDouble(s.time_s);
      for (int i = 0; i < 3; ++i) o << "," << FormatDouble(s.position_m[i]);
      for (int i = 0; i < 3; ++i) o << "," << FormatDouble(s.velocity_m_s[i]);
      o << "," << FormatDouble(c(0, 0)) << "," << FormatDouble(c(0, 1)) << "," << FormatDouble(c(0, 2)) << ","
        << FormatDouble(c(1, 1)) << "," << FormatDouble(c(1, 2)) << "," << FormatDouble(c(2, 2)) << "\n";
    }
    smoothed_path = WithSuffix(FLAGS_out, "_smoothed.csv");
    WriteFileAtomically(smoothed_path, o.str());
  }
  WriteFileAtomically(FLAGS_out, PointsCsvText(points));
  std::cout << "tracked the ball:";
  const double factor = NoiseFactor(points);
  for (size_t c = 0; c < cal.cameras.size(); ++c)
    if (images_per_camera[c] > 0)
      std::cout << " " << cal.cameras[c].name << " " << seen_per_camera[c] << "/" << images_per_camera[c];
  std::cout << " frames with a detection; " << paired << " of " << ref.refs.size() << " instants paired, "
            << n_point << " triangulated -> " << FLAGS_out << " (detections "
            << WithSuffix(FLAGS_out, "_detections.csv")
            << (smoothed_path.empty() ? "" : ", smoothed " + smoothed_path) << ")\n";
  ReportNoiseFactor(factor, opt.pixel_noise_px.has_value());
  return kExitOk;
}

}  // namespace cellcal
