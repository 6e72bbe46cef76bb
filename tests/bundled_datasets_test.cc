// The committed example datasets (datasets/) are what the command in datasets/README.md writes, byte for
// byte, and they validate.
#include <gtest/gtest.h>

#include <string>

#include "test_util.h"

namespace cellcal {
namespace {

using test::RunCellcal;
using test::TempDir;

// The committed example datasets are what the command in datasets/README.md writes, and they validate.
TEST(BundledDatasets, AreValidAndReproducible) {
  const std::string readme = test::ReadFile(std::string(CELLCAL_SOURCE_DIR) + "/datasets/README.md");
  for (const std::string name : {"paper_cell", "eye_in_hand"}) {
    const std::string dir = std::string(CELLCAL_SOURCE_DIR) + "/datasets/" + name;
    const std::string args = "simulate --scenario=" + name + " --seed=1 --out=datasets/" + name;
    EXPECT_NE(readme.find("cellcal " + args), std::string::npos)
        << "datasets/README.md lacks the command for " << name;
    TempDir tmp;
    ASSERT_EQ(RunCellcal("simulate --scenario=" + name + " --seed=1 --out=" + (tmp / "x")).exit_code, 0);
    for (const char* f : {"cell.yaml", "snapshots.csv", "observations.csv", "truth.yaml"})
      EXPECT_EQ(test::ReadFile(dir + "/" + f), test::ReadFile(tmp / (std::string("x/") + f)))
          << "datasets/" << name << "/" << f
          << " is stale: regenerate it with the command in datasets/README.md";
    EXPECT_EQ(RunCellcal("validate --dataset=" + dir).exit_code, 0);
  }
}

}  // namespace
}  // namespace cellcal
