// `cellcal baseline --dataset=DIR --out=FILE [--method=per_marker|per_image]`: the averaging baseline,
// written in the result schema (frames) with the empirical spread of every average and the coarse (global)
// object poses (io/baseline_io.h).
#include <cstdio>

#include "io/atomic_file.h"
#include "io/baseline_io.h"
#include "io/dataset_io.h"
#include "solver/baseline.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {
namespace {

int Run() {
  CheckOutputFile(FLAGS_out, "--out");
  BaselineOptions opt;
  opt.method = MethodFromFlag();
  const BaselineResult r =
      RunBaseline(CellProblem(WithoutUnobservedSnapshots(ReadDataset(FLAGS_dataset))), opt);
  WriteFileAtomically(FLAGS_out, BaselineYamlText(r, FLAGS_dataset, FLAGS_method));
  std::printf("baseline (%s) of %s: %zu frames estimated", FLAGS_method.c_str(), FLAGS_dataset.c_str(),
              r.frames.frames.size());
  for (const auto& n : r.notes) std::printf("\n  note: %s", n.c_str());
  std::printf("\nresult written to %s\n", FLAGS_out.c_str());
  return kExitOk;
}

}  // namespace

Command BaselineCommand() {
  return {"baseline",
          "the averaging baseline of Schmidt & Wang 2013 (closed forms and averages), for comparison",
          {DatasetFlag(), OutFlag("=FILE", "the result file to write (YAML, the schema of a solve's result)"),
           MethodFlag()},
          Run};
}

}  // namespace cellcal
