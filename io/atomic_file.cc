// Implementation of the atomic writers (see atomic_file.h).
#include "io/atomic_file.h"

#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "problems/errors.h"

namespace cellcal {
namespace fs = std::filesystem;
namespace {

std::string TemporaryName(const std::string& path) { return path + ".partial-" + std::to_string(::getpid()); }

// The mode a file written at `path` gets: that of the regular file it replaces, else what a plain open would
// give a new file (0666 under the process's umask), as the user's tools expect.
mode_t OutputMode(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode)) return st.st_mode & 07777;
  // umask can only be read by setting it: once, under a lock, so that no other writer sees it changed.
  static std::mutex m;
  std::lock_guard<std::mutex> lock(m);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return 0666 & ~mask;
}

// A new, unique file next to `path` (mkstemps): no two writers, and no leftover of a killed one, collide.
// mkstemps makes it 0600; it gets the mode the output should have before anything is written to it.
std::string UniqueTemporary(const std::string& path, const std::string& extension) {
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::string name = (dir / ("." + p.filename().string() + ".partial-XXXXXX" + extension)).string();
  const int fd = ::mkstemps(name.data(), static_cast<int>(extension.size()));
  if (fd < 0) throw InputError(path, 0, "", "cannot create a temporary file in " + dir.string());
  const bool moded = ::fchmod(fd, OutputMode(path)) == 0;
  ::close(fd);
  if (!moded) {
    std::remove(name.c_str());
    throw InputError(path, 0, "", "cannot set the mode of a temporary file in " + dir.string());
  }
  return name;
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw InputError(path, 0, "", "cannot write the file");
}

}  // namespace

void CheckOutputFile(const std::string& path, const std::string& flag) {
  const std::string what = (flag.empty() ? "" : flag + "=") + path;
  if (path.empty()) throw InputError(what + ": expected a file name");
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (fs::exists(st)) {
    const char* kind = fs::is_directory(st)        ? "a directory"
                       : fs::is_symlink(st)        ? "a symbolic link"
                       : fs::is_character_file(st) ? "a character device"
                       : fs::is_block_file(st)     ? "a block device"
                       : fs::is_fifo(st)           ? "a FIFO"
                       : fs::is_socket(st)         ? "a socket"
                       : fs::is_regular_file(st)   ? nullptr
                                                   : "not a regular file";
    if (kind)
      throw InputError(what + ": is " + std::string(kind) +
                       "; the output must be a regular file or a new name (it would be replaced)");
  }
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec))
    throw InputError(what + ": the directory " + dir.string() + " does not exist");
}

void WriteFileAtomicallyWith(const std::string& path,
                             const std::string& extension,
                             const std::function<void(const std::string& temporary)>& write) {
  CheckOutputFile(path, "");
  const std::string tmp = UniqueTemporary(path, extension);
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError(path, 0, "", "cannot write the file");
  }
}

void WriteFileAtomically(const std::string& path, const std::string& text) {
  WriteFileAtomicallyWith(path, "", [&](const std::string& tmp) {
    try {
      WriteText(tmp, text);
    } catch (const InputError&) {
      throw InputError(path, 0, "", "cannot write the file");
    }
  });
}

void WriteDirectoryAtomically(const std::string& dir,
                              const std::map<std::string, std::string>& files,
                              const std::set<std::string>& replaceable,
                              const std::string& what) {
  const fs::path target(dir);
  if (fs::exists(target)) {
    if (!fs::is_directory(target))
      throw InputError(dir, 0, "", "exists and is not a directory; choose another --out");
    // Replace only what this writer wrote before: any other file (notes, intrinsics files) keeps the folder.
    for (const auto& e : fs::directory_iterator(target)) {
      const std::string name = e.path().filename().string();
      if (!replaceable.count(name))
        throw InputError(dir, 0, "",
                         "exists and holds '" + name + "', which is not part of " + what +
                             ": refusing to replace it; choose another --out");
    }
  }
  const fs::path tmp = TemporaryName(target.string());
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) throw InputError(tmp.string(), 0, "", "cannot create the directory: " + ec.message());
  try {
    for (const auto& [name, text] : files) WriteText((tmp / name).string(), text);
    if (fs::exists(target)) fs::remove_all(target);
    fs::rename(tmp, target);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace cellcal
