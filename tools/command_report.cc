// `cellcal report --dataset=DIR --result=FILE --out=report.html`: the self-contained HTML report of a solve
// (docs/report.md).
#include <iostream>

#include "io/atomic_file.h"
#include "io/report.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {
namespace {

int Run() {
  CheckOutputFile(FLAGS_out, "--out");
  WriteFileAtomically(FLAGS_out, ReportHtml(FLAGS_dataset, FLAGS_result));
  std::cout << "report written to " << FLAGS_out << "\n";
  return kExitOk;
}

}  // namespace

Command ReportCommand() {
  return {
      "report",
      "a self-contained HTML report of a solve: verdict, residuals, coverage, corrections, the cell in 3-D",
      {DatasetFlag(), ResultFlag("the result file of cellcal solve on the dataset"),
       OutFlag("=report.html", "the HTML file to write (self-contained: every script and datum inlined)")},
      Run};
}

}  // namespace cellcal
