// The libraries' dependencies go one way (docs/architecture.md): every project include of every source file
// is checked against the libraries its own library may use, and the core model library includes no OpenCV.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace cellcal {
namespace {

namespace fs = std::filesystem;

// A source file's library: the deepest folder of this table that holds it.
const std::vector<std::string> kLibraries = {"problems/simulation",
                                             "problems/images",
                                             "problems",
                                             "solver/localise",
                                             "solver",
                                             "detect",
                                             "io",
                                             "tools"};

// What each library may include (itself always).
const std::map<std::string, std::set<std::string>> kMayUse = {
    {"problems", {}},
    {"problems/simulation", {"problems"}},
    {"problems/images", {"problems"}},
    {"solver/localise", {"problems"}},
    {"solver", {"problems", "problems/simulation"}},
    {"detect", {"problems", "problems/simulation", "problems/images"}},
    {"io", {"problems", "problems/simulation", "problems/images", "solver", "solver/localise", "detect"}},
    {"tools",
     {"problems", "problems/simulation", "problems/images", "solver", "solver/localise", "detect", "io"}},
};

std::string LibraryOf(const std::string& path) {
  for (const std::string& lib : kLibraries)
    if (path.rfind(lib + "/", 0) == 0) return lib;
  return "";
}

TEST(Layering, EveryIncludeGoesDownTheLibraries) {
  const fs::path root = CELLCAL_SOURCE_DIR;
  int files = 0;
  for (const std::string top : {"problems", "solver", "detect", "io", "tools"})
    for (const auto& entry : fs::recursive_directory_iterator(root / top)) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".cc" && ext != ".h") continue;
      const std::string path = fs::relative(entry.path(), root).string();
      const std::string lib = LibraryOf(path);
      ASSERT_TRUE(kMayUse.count(lib)) << path;
      ++files;
      std::ifstream in(entry.path());
      int line_number = 0;
      for (std::string line; std::getline(in, line);) {
        ++line_number;
        if (line.rfind("#include", 0) != 0) continue;
        if (lib == "problems" && line.find("opencv") != std::string::npos)
          ADD_FAILURE() << path << ":" << line_number << ": the cell model includes OpenCV: " << line;
        const size_t quote = line.find('"');
        if (quote == std::string::npos) continue;
        const std::string included = line.substr(quote + 1, line.find('"', quote + 1) - quote - 1);
        const std::string used = LibraryOf(included);
        if (used.empty() || used == lib) continue;
        EXPECT_TRUE(kMayUse.at(lib).count(used))
            << path << ":" << line_number << ": " << lib << " includes " << included << " of " << used;
      }
    }
  EXPECT_GT(files, 100);
}

}  // namespace
}  // namespace cellcal
