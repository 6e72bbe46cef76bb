// Implementation of image_codecs.h: opens the codecs module once (thread-safe), finds its entry points, and
// forwards to them.
#include "problems/images/image_codecs.h"

#include <dlfcn.h>
#include <unistd.h>

#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace cellcal {
namespace {

struct Module {
  bool (*read_image)(const char*, int, cv::Mat*) = nullptr;
  bool (*write_image)(const char*, const cv::Mat*) = nullptr;
  void* (*video_open)(const char*) = nullptr;
  void (*video_close)(void*) = nullptr;
  bool (*video_is_opened)(void*) = nullptr;
  bool (*video_grab)(void*) = nullptr;
  bool (*video_read)(void*, cv::Mat*) = nullptr;
  bool (*video_seek)(void*, int) = nullptr;
};

template <typename F>
void Find(void* handle, const char* name, F* f) {
  *f = reinterpret_cast<F>(dlsym(handle, name));
  if (!*f) throw std::runtime_error(std::string("image codecs module: no entry point ") + name);
}

const Module& Codecs() {
  static Module module;
  static std::once_flag once;
  std::call_once(once, [] {
    // Where the build put it, else next to the executable.
    std::vector<std::string> candidates = {CELLCAL_CODECS_MODULE};
    std::error_code ec;
    const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) candidates.push_back((self.parent_path() / "libcellcal_image_codecs.so").string());
    void* handle = nullptr;
    std::string errors;
    for (const std::string& c : candidates) {
      handle = dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (handle) break;
      const char* e = dlerror();
      errors += std::string("\n  ") + (e ? e : c);
    }
    if (!handle) throw std::runtime_error("cannot load the image codecs module:" + errors);
    Find(handle, "cellcal_read_image", &module.read_image);
    Find(handle, "cellcal_write_image", &module.write_image);
    Find(handle, "cellcal_video_open", &module.video_open);
    Find(handle, "cellcal_video_close", &module.video_close);
    Find(handle, "cellcal_video_is_opened", &module.video_is_opened);
    Find(handle, "cellcal_video_grab", &module.video_grab);
    Find(handle, "cellcal_video_read", &module.video_read);
    Find(handle, "cellcal_video_seek", &module.video_seek);
  });
  return module;
}

}  // namespace

cv::Mat ReadImageFile(const std::string& path, int flags) {
  cv::Mat out;
  Codecs().read_image(path.c_str(), flags, &out);
  return out;
}

bool WriteImageFile(const std::string& path, const cv::Mat& image) {
  return Codecs().write_image(path.c_str(), &image);
}

VideoFile::VideoFile(const std::string& path) : path_(path), capture_(Codecs().video_open(path.c_str())) {}
VideoFile::~VideoFile() {
  if (capture_) Codecs().video_close(capture_);
}
bool VideoFile::IsOpened() const { return capture_ && Codecs().video_is_opened(capture_); }
bool VideoFile::Grab() { return Codecs().video_grab(capture_); }
bool VideoFile::Read(cv::Mat* frame) { return Codecs().video_read(capture_, frame); }
bool VideoFile::Seek(int frame) { return Codecs().video_seek(capture_, frame); }
void VideoFile::Reopen() {
  Codecs().video_close(capture_);
  capture_ = Codecs().video_open(path_.c_str());
}

}  // namespace cellcal
