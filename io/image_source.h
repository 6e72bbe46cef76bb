// Where images come from: image files, and frames of video files named "FILE#N" (frame N, from 0), so that
// `cellcal intrinsics` and `cellcal detect` read videos as they read folders of images. OpenCV's videoio
// reads the videos (FFmpeg for mp4/mov/mkv, its own reader for MJPEG avi).
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cellcal {

// By extension: .mp4, .avi, .mov, .mkv, .webm, .m4v.
bool IsVideoFile(const std::string& path);
bool IsImageFile(const std::string& path);  // .png, .jpg, .jpeg, .bmp, .tif, .tiff

// Name order with digit runs compared as numbers: frame_2.png before frame_10.png.
bool NaturalLess(const std::string& a, const std::string& b);

std::string FrameRef(const std::string& video, int frame);
// The file and the frame of a reference; frame -1 for a plain image file.
std::pair<std::string, int> SplitFrameRef(const std::string& ref);

// Every `step`-th frame of a video (0, step, 2 step, ...) as references. Throws InputError naming the file
// when it cannot be read as a video or has no frame.
std::vector<std::string> VideoFrameRefs(const std::string& video, int step);

// Width and height (px) from an image file's header, without decoding it (PNG, JPEG, BMP); none for other
// formats, video frames or a header that cannot be read.
std::optional<std::pair<int, int>> ImageHeaderSize(const std::string& ref);

// The largest image read, in pixels (docs/format.md §3.8): a bigger one is refused from its header.
constexpr long long kMaxImagePixels = 100000000;

// The image (8-bit grey, or BGR with `colour`) of an image file or a video frame; empty with `error` set
// when it cannot be read.
cv::Mat ReadImage(const std::string& ref, bool colour, std::string* error);

}  // namespace cellcal
