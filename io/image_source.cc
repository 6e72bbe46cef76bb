// Implementation of the image sources (see image_source.h).
#include "io/image_source.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>  // IMREAD_* flags only; files through image_codecs.h
#include <opencv2/imgproc.hpp>

#include "problems/errors.h"
#include "problems/images/image_codecs.h"

namespace cellcal {
namespace {

std::string Extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

}  // namespace

bool IsVideoFile(const std::string& path) {
  const std::string e = Extension(path);
  return e == ".mp4" || e == ".avi" || e == ".mov" || e == ".mkv" || e == ".webm" || e == ".m4v";
}

bool IsImageFile(const std::string& path) {
  const std::string e = Extension(path);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".tif" || e == ".tiff";
}

bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t ei = i, ej = j;
      while (ei < a.size() && std::isdigit(static_cast<unsigned char>(a[ei]))) ++ei;
      while (ej < b.size() && std::isdigit(static_cast<unsigned char>(b[ej]))) ++ej;
      // Compare by value: strip leading zeros, then by length, then digit by digit.
      size_t si = i, sj = j;
      while (si + 1 < ei && a[si] == '0') ++si;
      while (sj + 1 < ej && b[sj] == '0') ++sj;
      if (ei - si != ej - sj) return ei - si < ej - sj;
      const int c = a.compare(si, ei - si, b, sj, ej - sj);
      if (c != 0) return c < 0;
      i = ei, j = ej;
      continue;
    }
    if (a[i] != b[j]) return a[i] < b[j];
    ++i, ++j;
  }
  return a.size() - i < b.size() - j;
}

std::string FrameRef(const std::string& video, int frame) { return video + "#" + std::to_string(frame); }

std::pair<std::string, int> SplitFrameRef(const std::string& ref) {
  const size_t hash = ref.rfind('#');
  if (hash == std::string::npos || hash + 1 >= ref.size() || !IsVideoFile(ref.substr(0, hash)))
    return {ref, -1};
  for (size_t i = hash + 1; i < ref.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(ref[i]))) return {ref, -1};
  return {ref.substr(0, hash), std::stoi(ref.substr(hash + 1))};
}

std::vector<std::string> VideoFrameRefs(const std::string& video, int step) {
  if (step < 1) throw InputError("--frame_step=" + std::to_string(step) + ": expected an integer >= 1");
  VideoFile capture(video);
  if (!capture.IsOpened()) throw InputError(video, 0, "", "cannot be read as a video");
  // Counted by reading: the container's frame count is an estimate for some codecs.
  int frames = 0;
  while (capture.Grab()) ++frames;
  if (frames == 0) throw InputError(video, 0, "", "the video has no frame that can be read");
  std::vector<std::string> out;
  for (int k = 0; k < frames; k += step) out.push_back(FrameRef(video, k));
  return out;
}

std::optional<std::pair<int, int>> ImageHeaderSize(const std::string& ref) {
  if (SplitFrameRef(ref).second >= 0) return std::nullopt;
  std::ifstream in(ref, std::ios::binary);
  if (!in) return std::nullopt;
  unsigned char h[32] = {0};
  in.read(reinterpret_cast<char*>(h), sizeof(h));
  if (in.gcount() < 26) return std::nullopt;
  auto be32 = [](const unsigned char* p) {
    return static_cast<long long>(p[0]) << 24 | p[1] << 16 | p[2] << 8 | p[3];
  };
  auto le32 = [](const unsigned char* p) {
    return static_cast<long long>(p[3]) << 24 | p[2] << 16 | p[1] << 8 | p[0];
  };
  auto fits = [](long long w, long long hh) -> std::optional<std::pair<int, int>> {
    if (w <= 0 || hh <= 0 || w > (1LL << 30) || hh > (1LL << 30)) return std::nullopt;
    return std::make_pair(static_cast<int>(w), static_cast<int>(hh));
  };
  if (h[0] == 0x89 && h[1] == 'P' && h[2] == 'N' && h[3] == 'G') return fits(be32(h + 16), be32(h + 20));
  if (h[0] == 'B' && h[1] == 'M') return fits(le32(h + 18), std::llabs(static_cast<int32_t>(le32(h + 22))));
  if (h[0] == 0xFF && h[1] == 0xD8) {
    // JPEG: walk the markers to the first start of frame (SOF0..SOF15 but DHT, JPG and DAC).
    in.clear();
    in.seekg(2);
    for (int guard = 0; guard < 1000 && in; ++guard) {
      int c = in.get();
      while (in && c != 0xFF) c = in.get();
      while (in && c == 0xFF) c = in.get();
      if (!in) break;
      const int marker = c;
      unsigned char len[2];
      if (!in.read(reinterpret_cast<char*>(len), 2)) break;
      const int length = len[0] << 8 | len[1];
      if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
        unsigned char sof[5];
        if (!in.read(reinterpret_cast<char*>(sof), 5)) break;
        return fits(sof[3] << 8 | sof[4], sof[1] << 8 | sof[2]);
      }
      if (length < 2) break;
      in.seekg(length - 2, std::ios::cur);
    }
  }
  return std::nullopt;
}

cv::Mat ReadImage(const std::string& ref, bool colour, std::string* error) {
  const auto [file, frame] = SplitFrameRef(ref);
  cv::Mat image;
  if (const auto size = ImageHeaderSize(ref);
      size && static_cast<long long>(size->first) * size->second > kMaxImagePixels) {
    *error = "image is " + std::to_string(size->first) + "x" + std::to_string(size->second) +
             " px, beyond the limit of " + std::to_string(kMaxImagePixels / 1000000) + " Mpx (not decoded)";
    return image;
  }
  try {
    if (frame < 0) {
      image = ReadImageFile(file, colour ? cv::IMREAD_COLOR : cv::IMREAD_GRAYSCALE);
      if (image.empty()) *error = "unreadable image (not an image file, or corrupt)";
      return image;
    }
    VideoFile capture(file);
    if (!capture.IsOpened()) {
      *error = "cannot be read as a video";
      return image;
    }
    // Seeking is exact for intra-coded videos (MJPEG) and FFmpeg's best effort otherwise; frames are read
    // in order up to the one asked for when the seek is refused.
    if (!capture.Seek(frame)) {
      capture.Reopen();
      for (int k = 0; k < frame && capture.Grab(); ++k) {
      }
    }
    cv::Mat bgr;
    if (!capture.Read(&bgr) || bgr.empty()) {
      *error = "frame " + std::to_string(frame) + " cannot be read";
      return image;
    }
    const bool grey = bgr.channels() == 1;
    if (colour == !grey)
      image = bgr;
    else
      cv::cvtColor(bgr, image, grey ? cv::COLOR_GRAY2BGR : cv::COLOR_BGR2GRAY);
  } catch (const cv::Exception& e) {
    *error = "unreadable: " + std::string(e.msg);
    image.release();
  }
  return image;
}

}  // namespace cellcal
