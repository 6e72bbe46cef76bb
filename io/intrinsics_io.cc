// Readers for OpenCV FileStorage and ROS camera_info intrinsics files.
#include "io/intrinsics_io.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>

#include "io/text_format.h"
#include "io/yaml_field.h"
#include "problems/errors.h"

namespace cellcal {
namespace {

void CheckIntrinsics(const CameraIntrinsics& in, const std::string& file) {
  if (in.width_px <= 0 || in.height_px <= 0)
    throw InputError(file, 0, "image_width/image_height", "expected positive image size in pixels");
  if (!(in.fx_px > 0 && in.fy_px > 0 && std::isfinite(in.cx_px) && std::isfinite(in.cy_px)))
    throw InputError(file, 0, "camera_matrix", "expected fx > 0, fy > 0 and finite cx, cy");
  if (!IsValidDistortionCount(static_cast<int>(in.distortion.size())))
    throw InputError(
        file, 0, "distortion_coefficients",
        "expected 0, 4, 5, 8, 12 or 14 coefficients, got " + std::to_string(in.distortion.size()));
  for (double d : in.distortion)
    if (!std::isfinite(d)) throw InputError(file, 0, "distortion_coefficients", "expected finite numbers");
}

// OpenCV 4.6's YAML reader loops for ever on a line indented less than the first key (found by the fuzzer:
// " c: 3" then "d---"), and on a document marker with more on its line followed by a line of four dashes
// ("---x: 2" then "----"). OpenCV writes its keys at column 0 and "---" alone on its line, so such layouts
// are refused before it reads.
void CheckOpenCvYamlLayout(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::string line;
  int number = 0, first_indent = -1, first_line = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind("---", 0) == 0 && line.find_last_not_of(" \t\r") != 2)
      throw InputError(
          name, number, "",
          "a document marker with more on its line: OpenCV FileStorage YAML has \"---\" alone on "
          "its line");
    const size_t start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#' || line[start] == '%' || line.rfind("---", 0) == 0 ||
        line.rfind("...", 0) == 0)
      continue;
    const int indent = static_cast<int>(start);
    if (first_indent < 0) {
      first_indent = indent, first_line = number;
    } else if (indent < first_indent) {
      throw InputError(name, number, "",
                       "indented less than the first key (line " + std::to_string(first_line) +
                           "): not the layout of an OpenCV FileStorage YAML file (keys at the left margin)");
    }
  }
}

// One matrix of an OpenCV file, read on its own so that a malformed one is named (OpenCV's own message is an
// assertion). The shape is checked before OpenCV allocates it: rows and cols as written are trusted by its
// reader. Leaves `m` empty when the key is absent.
void ReadOpenCvMatrix(const cv::FileStorage& fs, const std::string& name, const char* key, cv::Mat* m) {
  const cv::FileNode node = fs[key];
  if (node.empty()) return;
  const std::string expected =
      "expected an OpenCV matrix (!!opencv-matrix with rows, cols, dt and rows x cols numbers in data)";
  if (!node.isMap()) throw InputError(name, 0, key, expected);
  const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
  if (!rows.isInt() || !cols.isInt() || static_cast<int>(rows) < 1 || static_cast<int>(rows) > 64 ||
      static_cast<int>(cols) < 1 || static_cast<int>(cols) > 64)
    throw InputError(name, 0, key, expected + ", rows and cols integers in [1, 64]");
  if (!data.isSeq() || data.size() != static_cast<size_t>(static_cast<int>(rows) * static_cast<int>(cols)))
    throw InputError(name, 0, key, expected);
  try {
    node >> *m;
  } catch (const cv::Exception&) {
    throw InputError(name, 0, key, expected);
  }
}

// camera_matrix (3x3, no skew) and distortion_coefficients into `in`.
void ReadOpenCvCamera(const cv::FileStorage& fs, const std::string& name, CameraIntrinsics* in) {
  cv::Mat k, d;
  ReadOpenCvMatrix(fs, name, "camera_matrix", &k);
  ReadOpenCvMatrix(fs, name, "distortion_coefficients", &d);
  if (k.empty()) throw InputError(name, 0, "camera_matrix", "missing field (expected a 3x3 matrix)");
  if (k.rows != 3 || k.cols != 3) throw InputError(name, 0, "camera_matrix", "expected a 3x3 matrix");
  k.convertTo(k, CV_64F);
  in->fx_px = k.at<double>(0, 0), in->fy_px = k.at<double>(1, 1), in->cx_px = k.at<double>(0, 2),
  in->cy_px = k.at<double>(1, 2);
  if (k.at<double>(0, 1) != 0)
    throw InputError(name, 0, "camera_matrix", "non-zero skew is not supported (OpenCV's model has none)");
  if (!d.empty()) {
    d.convertTo(d, CV_64F);
    d = d.reshape(1, 1);
    for (int i = 0; i < d.cols; ++i) in->distortion.push_back(d.at<double>(0, i));
  }
}

// image_width and image_height (pixels) into `in`.
void ReadOpenCvImageSize(const cv::FileStorage& fs, const std::string& name, CameraIntrinsics* in) {
  const cv::FileNode w = fs["image_width"], h = fs["image_height"];
  if (w.empty() || h.empty())
    throw InputError(name, 0, "image_width", "missing field (expected the image size in pixels)");
  if (!w.isInt() || !h.isInt())
    throw InputError(name, 0, w.isInt() ? "image_height" : "image_width",
                     "expected the image size in pixels (an integer)");
  in->width_px = static_cast<int>(w);
  in->height_px = static_cast<int>(h);
}

// The covariance cellcal intrinsics writes, over [fx, fy, cx, cy, the distortion coefficients]; none when
// absent.
std::optional<Eigen::MatrixXd> ReadOpenCvCovariance(const cv::FileStorage& fs,
                                                    const std::string& name,
                                                    int distortion_coefficients) {
  if (fs["intrinsics_covariance"].empty()) return std::nullopt;
  cv::Mat c;
  ReadOpenCvMatrix(fs, name, "intrinsics_covariance", &c);
  const int n = 4 + distortion_coefficients;
  if (c.rows != n || c.cols != n)
    throw InputError(name, 0, "intrinsics_covariance",
                     "expected a " + std::to_string(n) + "x" + std::to_string(n) +
                         " matrix over fx, fy, cx, cy and the distortion coefficients, got " +
                         std::to_string(c.rows) + "x" + std::to_string(c.cols));
  c.convertTo(c, CV_64F);
  Eigen::MatrixXd m(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) m(i, j) = c.at<double>(i, j);
  if (!IsCovariance(m))
    throw InputError(name, 0, "intrinsics_covariance", "expected a symmetric positive semi-definite matrix");
  return m;
}

CameraIntrinsics ReadOpenCv(const std::string& path,
                            const std::string& name,
                            std::optional<Eigen::MatrixXd>* covariance) {
  CameraIntrinsics in;
  {
    std::ifstream f(path, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (text.rfind("%YAML", 0) == 0) CheckOpenCvYamlLayout(text, name);
  }
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) throw InputError(name, 0, "", "cannot open as OpenCV FileStorage");
    ReadOpenCvCamera(fs, name, &in);
    ReadOpenCvImageSize(fs, name, &in);
    if (covariance)
      if (auto c = ReadOpenCvCovariance(fs, name, static_cast<int>(in.distortion.size()))) *covariance = *c;
  } catch (const InputError&) {
    throw;
  } catch (const cv::Exception& e) {
    throw InputError(name, 0, "", std::string("not a readable OpenCV FileStorage file: ") + e.msg);
  } catch (const std::exception& e) {
    // OpenCV's parser also lets standard exceptions out of a malformed file (std::length_error).
    throw InputError(name, 0, "", "not a readable OpenCV FileStorage file (its parser failed)");
  }
  CheckIntrinsics(in, name);
  return in;
}

CameraIntrinsics ReadRos(const std::string& path, const std::string& name) {
  const YamlField root = YamlField::Load(path, name);
  CameraIntrinsics in;
  in.width_px = root.Get("image_width").AsInt();
  in.height_px = root.Get("image_height").AsInt();
  const YamlField k = root.Get("camera_matrix");
  const std::vector<double> kv = k.Get("data").AsDoubles(9);
  in.fx_px = kv[0], in.fy_px = kv[4], in.cx_px = kv[2], in.cy_px = kv[5];
  if (kv[1] != 0) k.Get("data").Fail("non-zero skew is not supported (OpenCV's model has none)");
  if (auto d = root.Find("distortion_coefficients")) in.distortion = d->Get("data").AsDoubles();
  // ROS writes plumb_bob with 5 and rational_polynomial with 8 coefficients, both in OpenCV's order.
  if (auto model = root.Find("distortion_model")) {
    const std::string m = model->AsString();
    if (m != "plumb_bob" && m != "rational_polynomial")
      model->Fail("expected plumb_bob or rational_polynomial (OpenCV's model), got '" + m + "'");
    const size_t want = m == "plumb_bob" ? 5 : 8;
    if (!in.distortion.empty() && in.distortion.size() != want)
      root.Get("distortion_coefficients")
          .Get("data")
          .Fail(m + " has " + std::to_string(want) + " coefficients, got " +
                std::to_string(in.distortion.size()));
  }
  CheckIntrinsics(in, name);
  return in;
}

}  // namespace

std::vector<std::string> ReadFlaggedImages(const std::string& path) {
  std::vector<std::string> out;
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) return out;
    const cv::FileNode n = fs["flagged_images_used"];
    if (n.isSeq())
      for (const cv::FileNode& e : n)
        if (e.isString()) out.push_back(static_cast<std::string>(e));
  } catch (const std::exception&) {
    // Not an OpenCV file (a ROS camera_info, read on its own terms): no record.
  }
  return out;
}

namespace {

// The text of the first <tag>...</tag> within [begin, end) of `xml`, trimmed; none when absent.
std::optional<std::string> XmlElement(const std::string& xml,
                                      const std::string& tag,
                                      size_t begin,
                                      size_t end) {
  const size_t open = xml.find("<" + tag + ">", begin);
  if (open == std::string::npos || open >= end) return std::nullopt;
  const size_t from = open + tag.size() + 2, close = xml.find("</" + tag + ">", from);
  if (close == std::string::npos || close > end) return std::nullopt;
  std::string v = xml.substr(from, close - from);
  const size_t a = v.find_first_not_of(" \t\r\n"), b = v.find_last_not_of(" \t\r\n");
  return a == std::string::npos ? std::string() : v.substr(a, b - a + 1);
}

int LineOf(const std::string& text, size_t at) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + std::min(at, text.size()), '\n'));
}

// ViSP's camera XML (vpXmlParserCamera): the first <camera>, its model with distortion when it has one.
// ViSP's perspective projection with distortion is u = u0 + px x (1 + kud r^2), v = v0 + py y (1 + kud r^2):
// OpenCV's with k1 = kud and the other coefficients 0 (kdu, the inverse mapping's, is not needed).
CameraIntrinsics ReadVisp(const std::string& path, const std::string& name) {
  std::ifstream f(path, std::ios::binary);
  const std::string xml((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const size_t camera = xml.find("<camera>");
  if (camera == std::string::npos) throw InputError(name, 0, "camera", "missing element (ViSP camera XML)");
  const size_t camera_end = std::min(xml.find("</camera>", camera), xml.size());
  auto number = [&](const std::string& tag, size_t begin, size_t end) {
    const auto text = XmlElement(xml, tag, begin, end);
    if (!text) throw InputError(name, LineOf(xml, begin), tag, "missing element (ViSP camera XML)");
    const auto v = ParseDouble(*text);
    if (!v || !std::isfinite(*v))
      throw InputError(name, LineOf(xml, xml.find("<" + tag + ">", begin)), tag,
                       "expected a number, got '" + *text + "'");
    return *v;
  };
  // Of its models, the one with distortion, else the first.
  size_t model = std::string::npos, model_end = std::string::npos;
  for (size_t at = xml.find("<model>", camera); at != std::string::npos && at < camera_end;
       at = xml.find("<model>", at + 1)) {
    const size_t end = std::min(xml.find("</model>", at), camera_end);
    const auto type = XmlElement(xml, "type", at, end);
    if (model == std::string::npos || (type && *type == "perspectiveProjWithDistortion"))
      model = at, model_end = end;
  }
  if (model == std::string::npos)
    throw InputError(name, LineOf(xml, camera), "model", "missing element (ViSP camera XML)");
  const auto type = XmlElement(xml, "type", model, model_end).value_or("");
  if (type != "perspectiveProjWithDistortion" && type != "perspectiveProjWithoutDistortion")
    throw InputError(name, LineOf(xml, model), "type",
                     "expected perspectiveProjWithoutDistortion or perspectiveProjWithDistortion, got '" +
                         type + "' (ViSP's other models have no OpenCV equivalent)");
  CameraIntrinsics in;
  in.width_px = static_cast<int>(number("image_width", camera, camera_end));
  in.height_px = static_cast<int>(number("image_height", camera, camera_end));
  in.fx_px = number("px", model, model_end);
  in.fy_px = number("py", model, model_end);
  in.cx_px = number("u0", model, model_end);
  in.cy_px = number("v0", model, model_end);
  in.distortion = {type == "perspectiveProjWithDistortion" ? number("kud", model, model_end) : 0.0, 0, 0, 0,
                   0};
  if (in.distortion[0] == 0) in.distortion[0] = 0.0;  // "-0" as ViSP writes it
  if (!(in.width_px > 0 && in.height_px > 0 && in.fx_px > 0 && in.fy_px > 0))
    throw InputError(name, LineOf(xml, camera), "",
                     "expected a positive image size and focal lengths (px, py)");
  return in;
}

bool LooksLikeVisp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  const std::string head((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return head.find("<opencv_storage>") == std::string::npos && head.find("<camera>") != std::string::npos;
}

}  // namespace

CameraIntrinsics ReadIntrinsicsFile(const std::string& path,
                                    IntrinsicsFormat format,
                                    const std::string& name,
                                    std::optional<Eigen::MatrixXd>* covariance) {
  if (covariance) covariance->reset();
  if (std::filesystem::is_directory(path))
    throw InputError(name, 0, "", "is a directory (expected an intrinsics file)");
  {
    // Binary content is refused before a parser sees it (OpenCV's misreads a NUL inside a key).
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(name, 0, "", "cannot open the intrinsics file");
    const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (const size_t at = text.find('\0'); at != std::string::npos)
      throw InputError(
          name, 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n')), "",
          "a NUL byte: not a text file (expected OpenCV FileStorage YAML/XML or ROS camera_info)");
  }
  if (format == IntrinsicsFormat::kAuto) {
    std::ifstream f(path);
    if (!f) throw InputError(name, 0, "", "cannot open the intrinsics file");
    std::string first;
    std::getline(f, first);
    format = (first.rfind("%YAML", 0) == 0 || first.rfind("<?xml", 0) == 0) ? IntrinsicsFormat::kOpenCv
                                                                            : IntrinsicsFormat::kRos;
    if (first.rfind("<?xml", 0) == 0 && LooksLikeVisp(path)) format = IntrinsicsFormat::kVisp;
  }
  if (format == IntrinsicsFormat::kVisp) return ReadVisp(path, name);
  return format == IntrinsicsFormat::kOpenCv ? ReadOpenCv(path, name, covariance) : ReadRos(path, name);
}

std::optional<std::string> RosCameraInfoText(const CameraIntrinsics& in, const std::string& camera_name) {
  for (size_t i = 8; i < in.distortion.size(); ++i)
    if (in.distortion[i] != 0) return std::nullopt;
  std::ostringstream o;
  const double f[9] = {in.fx_px, 0, in.cx_px, 0, in.fy_px, in.cy_px, 0, 0, 1};
  auto list = [&](const double* v, int n) {
    std::string s = "[";
    for (int i = 0; i < n; ++i) s += (i ? ", " : "") + FormatDouble(v[i]);
    return s + "]";
  };
  o << "image_width: " << in.width_px << "\nimage_height: " << in.height_px
    << "\ncamera_name: " << camera_name << "\n";
  o << "camera_matrix: {rows: 3, cols: 3, data: " << list(f, 9) << "}\n";
  std::vector<double> d = in.distortion;
  const bool rational = d.size() > 5;
  d.resize(rational ? 8 : 5, 0.0);  // ROS knows plumb_bob (5) and rational_polynomial (8)
  o << "distortion_model: " << (rational ? "rational_polynomial" : "plumb_bob") << "\n";
  o << "distortion_coefficients: {rows: 1, cols: " << d.size()
    << ", data: " << list(d.data(), static_cast<int>(d.size())) << "}\n";
  const double rect[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double proj[12] = {in.fx_px, 0, in.cx_px, 0, 0, in.fy_px, in.cy_px, 0, 0, 0, 1, 0};
  o << "rectification_matrix: {rows: 3, cols: 3, data: " << list(rect, 9) << "}\n";
  o << "projection_matrix: {rows: 3, cols: 4, data: " << list(proj, 12) << "}\n";
  return o.str();
}

}  // namespace cellcal
