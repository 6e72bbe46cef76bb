// Implementation of the atomic writers (see atomic_file.h).
#include "io/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "problems/errors.h"

namespace cellcal {
namespace fs = std::filesystem;
namespace {

std::string TemporaryName(const std::string& path) { return path + ".partial-" + std::to_string(::getpid()); }

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw InputError(path, 0, "", "cannot write the file");
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = TemporaryName(path);
  try {
    WriteText(tmp, text);
  } catch (const InputError&) {
    std::remove(tmp.c_str());
    throw InputError(path, 0, "", "cannot write the file");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError(path, 0, "", "cannot write the file");
  }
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
