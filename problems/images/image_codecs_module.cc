// The module behind image_codecs.h: the only code linked to OpenCV's imgcodecs and videoio, loaded with
// dlopen on the first image read or written. Its entry points have C names (found by dlsym) and C++ bodies;
// OpenCV's exceptions pass through them to the caller, as they would from cv::imread.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>

extern "C" {

__attribute__((visibility("default"))) bool cellcal_read_image(const char* path, int flags, cv::Mat* out) {
  *out = cv::imread(path, flags);
  return !out->empty();
}

__attribute__((visibility("default"))) bool cellcal_write_image(const char* path, const cv::Mat* image) {
  return cv::imwrite(path, *image);
}

__attribute__((visibility("default"))) void* cellcal_video_open(const char* path) {
  return new cv::VideoCapture(std::string(path));
}

__attribute__((visibility("default"))) void cellcal_video_close(void* capture) {
  delete static_cast<cv::VideoCapture*>(capture);
}

__attribute__((visibility("default"))) bool cellcal_video_is_opened(void* capture) {
  return static_cast<cv::VideoCapture*>(capture)->isOpened();
}

__attribute__((visibility("default"))) bool cellcal_video_grab(void* capture) {
  return static_cast<cv::VideoCapture*>(capture)->grab();
}

__attribute__((visibility("default"))) bool cellcal_video_read(void* capture, cv::Mat* frame) {
  return static_cast<cv::VideoCapture*>(capture)->read(*frame);
}

__attribute__((visibility("default"))) bool cellcal_video_seek(void* capture, int frame) {
  auto* c = static_cast<cv::VideoCapture*>(capture);
  return c->set(cv::CAP_PROP_POS_FRAMES, frame) && static_cast<int>(c->get(cv::CAP_PROP_POS_FRAMES)) == frame;
}

}  // extern "C"
