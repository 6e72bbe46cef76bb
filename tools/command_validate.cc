// `cellcal validate --dataset=DIR [--json]`: reads a dataset, prints what it holds, or the errors (exit 2;
// with
// --json stdout also gets {"valid": false, "errors": [...]}).
#include <iostream>
#include <nlohmann/json.hpp>

#include "io/dataset_io.h"
#include "io/summary.h"
#include "problems/errors.h"
#include "problems/kinematic_identifiability.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {
namespace {

// The errors for --json: the lines of several, or the one; with the {"error": ...} object every command
// prints for an error under --json (docs/cli.md).
void PrintInvalidJson(const std::vector<std::string>& errors) {
  std::cout << JsonText(nlohmann::json{
                   {"valid", false},
                   {"errors", errors},
                   {"error", {{"exit_code", kExitBadInput}, {"kind", "bad input"}, {"messages", errors}}}})
            << "\n";
  MarkJsonErrorPrinted();
}

int Run() {
  try {
    const CellProblem problem(ReadDataset(FLAGS_dataset));
    // What solve refuses before its first step, validate refuses too.
    CheckKinematicsAgainstReportedPoses(problem);
    const DatasetSummary s = Summarize(problem);
    std::cout << (FLAGS_json ? JsonText(s.json) + "\n" : s.text);
    return kExitOk;
  } catch (const InputErrors& e) {
    if (FLAGS_json) PrintInvalidJson(e.messages());
    throw;
  } catch (const InputError& e) {
    if (FLAGS_json) PrintInvalidJson({e.what()});
    throw;
  }
}

}  // namespace

Command ValidateCommand() {
  return {
      "validate", "read a dataset, check everything, print what it holds", {DatasetFlag(), JsonFlag()}, Run};
}

}  // namespace cellcal
