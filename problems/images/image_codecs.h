// Image files and videos, through OpenCV's imgcodecs and videoio loaded on first use: those two bring in
// GDAL, poppler, HDF5 and FFmpeg (about 230 shared libraries, a tenth of a second at every start), which a
// command that never touches an image (solve, validate, compare, simulate, bench) should not pay for. The
// module (image_codecs_module.cc, built as libcellcal_image_codecs.so) is opened with dlopen the first time
// an image is read or written; the functions behave as cv::imread, cv::imwrite and cv::VideoCapture do,
// exceptions included.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace cellcal {

// cv::imread(path, flags).
cv::Mat ReadImageFile(const std::string& path, int flags);
// cv::imwrite(path, image).
bool WriteImageFile(const std::string& path, const cv::Mat& image);

// cv::VideoCapture on one file.
class VideoFile {
 public:
  explicit VideoFile(const std::string& path);
  ~VideoFile();
  VideoFile(const VideoFile&) = delete;
  VideoFile& operator=(const VideoFile&) = delete;
  bool IsOpened() const;
  bool Grab();
  bool Read(cv::Mat* frame);
  // Seeks to a frame index; false where the container refuses or lands elsewhere.
  bool Seek(int frame);
  void Reopen();

 private:
  std::string path_;
  void* capture_ = nullptr;
};

}  // namespace cellcal
