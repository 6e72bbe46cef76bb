// Helpers shared by the tests: temporary directories, running the cellcal binary, comparing datasets.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "problems/cell.h"

namespace cellcal::test {

// A fresh directory under the system temp folder, removed when the object goes out of scope.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "cellcal_test_XXXXXX").string();
    path_ = mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string operator/(const std::string& rel) const {
    return (std::filesystem::path(path_) / rel).string();
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs `cellcal ARGS` (ARGS already shell-quoted where needed), capturing stdout and stderr.
inline RunResult RunCellcal(const std::string& args) {
  TempDir tmp;
  const std::string cmd =
      std::string(CELLCAL_BINARY) + " " + args + " >" + (tmp / "out") + " 2>" + (tmp / "err") + " </dev/null";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const std::string& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  };
  r.out = slurp(tmp / "out");
  r.err = slurp(tmp / "err");
  return r;
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

inline void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

inline void ExpectPoseNear(const Pose& a, const Pose& b, double tol, const std::string& what) {
  EXPECT_LT((a.translation - b.translation).norm(), tol) << what;
  EXPECT_LT(std::abs(a.rotation.angularDistance(b.rotation)), tol) << what;
}

}  // namespace cellcal::test
