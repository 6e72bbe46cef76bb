// Shared by the libFuzzer harnesses of the readers (tests/fuzz/): each harness writes the fuzzer's bytes to a
// file in a private temporary directory and calls one reader. A reader may refuse the input only with
// InputError or InputErrors (exit 2 in the binary); any other exception, a crash, a sanitizer report, a
// CHECK failure, a timeout or memory beyond the fuzzer's limit is a defect.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "problems/errors.h"

namespace cellcal::fuzz {

// A fresh directory for this process, removed at exit (the name is never destroyed, so that the exit handler
// can still use it after static destructors ran).
inline const std::string& WorkDir() {
  static const std::string* dir = [] {
    auto* t = new std::string((std::filesystem::temp_directory_path() / "cellcal-fuzz-XXXXXX").string());
    if (!::mkdtemp(t->data())) std::abort();
    std::atexit([] { std::filesystem::remove_all(*dir); });
    return t;
  }();
  return *dir;
}

inline std::string WriteInput(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = WorkDir() + "/" + name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), size);
  return path;
}

// Copies a file of a bundled dataset (CELLCAL_SOURCE_DIR/datasets/NAME) into the work directory.
inline void CopyDatasetFile(const std::string& dataset, const std::string& file) {
  std::filesystem::copy_file(std::string(CELLCAL_SOURCE_DIR) + "/datasets/" + dataset + "/" + file,
                             WorkDir() + "/" + file, std::filesystem::copy_options::overwrite_existing);
}

// Runs a reader: the refusals a reader is allowed are swallowed, everything else escapes to the fuzzer.
template <typename F>
void Read(F f) {
  try {
    f();
  } catch (const InputError&) {
  } catch (const InputErrors&) {
  }
}

}  // namespace cellcal::fuzz
