// The ball in every camera's images or video (io/ball_images.h).
#include "io/ball_images.h"

#include <filesystem>
#include <sstream>

#include "io/image_source.h"
#include "io/target_spec.h"
#include "io/text_format.h"
#include "problems/errors.h"
#include "problems/parallel.h"

namespace cellcal {
namespace {
namespace fs = std::filesystem;

std::vector<std::pair<int, std::string>> ListedSources(const std::string& images,
                                                       const Calibration& cal,
                                                       const std::string& flag) {
  std::vector<std::pair<int, std::string>> out;
  std::stringstream ss(images);
  for (std::string item; std::getline(ss, item, ',');) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos)
      throw InputError(flag + ": '" + item +
                       "': expected CAMERA=PATH (a folder of images, a glob or a video)");
    const std::string camera = item.substr(0, eq);
    const int c = cal.Find(camera);
    if (c < 0) throw InputError(flag + ": '" + camera + "' is not a camera of the calibration " + cal.source);
    out.emplace_back(c, item.substr(eq + 1));
  }
  return out;
}

// A folder or video per camera, named by it.
std::vector<std::pair<int, std::string>> FolderSources(const std::string& images,
                                                       const Calibration& cal,
                                                       const std::string& flag) {
  if (!fs::is_directory(images))
    throw InputError(flag + "=" + images +
                     ": expected CAMERA=PATH,... or a folder with one folder or video per camera");
  std::vector<std::pair<int, std::string>> out;
  for (size_t c = 0; c < cal.cameras.size(); ++c) {
    const fs::path base = fs::path(images) / cal.cameras[c].name;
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
  return out;
}

}  // namespace

std::vector<std::pair<int, std::string>> CameraSources(const std::string& images,
                                                       const Calibration& cal,
                                                       const std::string& flag) {
  const auto out = images.find('=') != std::string::npos ? ListedSources(images, cal, flag)
                                                         : FolderSources(images, cal, flag);
  if (out.size() < 2)
    throw InputError(flag + "=" + images + ": found the images of " + std::to_string(out.size()) +
                     " camera(s); localisation needs two or more");
  return out;
}

std::vector<BallSequence> FindBall(const std::vector<std::pair<int, std::string>>& sources,
                                   const BallDetectorOptions& detector,
                                   int threads,
                                   const std::string& flag) {
  std::vector<BallSequence> out;
  std::vector<std::vector<std::string>> refs;
  std::vector<std::pair<size_t, size_t>> frames;  // (sequence, frame)
  for (const auto& [c, path] : sources) {
    refs.push_back(ListImages(path, flag));
    out.push_back({c, std::vector<std::optional<Eigen::Vector2d>>(refs.back().size())});
    for (size_t k = 0; k < refs.back().size(); ++k) frames.emplace_back(out.size() - 1, k);
  }
  std::vector<std::string> read_errors(frames.size());
  ParallelFor(frames.size(), threads, [&](size_t i) {
    const auto [s, k] = frames[i];
    std::string error;
    const cv::Mat image = ReadImage(refs[s][k], /*colour=*/true, &error);
    if (image.empty()) {
      read_errors[i] = refs[s][k] + ": " + error;
      return;
    }
    if (const auto found = DetectBall(image, detector)) out[s].centres_px[k] = found->centre_px;
  });
  for (const std::string& e : read_errors)
    if (!e.empty()) throw InputError(e);
  return out;
}

std::string SmoothedCsvText(const std::vector<SmoothedPoint>& points) {
  std::ostringstream o;
  o << "id,frame,time_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,cov_xx_m2,cov_xy_m2,cov_xz_m2,cov_yy_m2,cov_yz_m2,"
       "cov_zz_m2\n";
  for (const SmoothedPoint& s : points) {
    const Eigen::Matrix3d& c = s.covariance_m2;
    o << s.id << "," << s.frame << "," << FormatDouble(s.time_s);
    for (int i = 0; i < 3; ++i) o << "," << FormatDouble(s.position_m[i]);
    for (int i = 0; i < 3; ++i) o << "," << FormatDouble(s.velocity_m_s[i]);
    o << "," << FormatDouble(c(0, 0)) << "," << FormatDouble(c(0, 1)) << "," << FormatDouble(c(0, 2)) << ","
      << FormatDouble(c(1, 1)) << "," << FormatDouble(c(1, 2)) << "," << FormatDouble(c(2, 2)) << "\n";
  }
  return o.str();
}

}  // namespace cellcal
