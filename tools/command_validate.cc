// `cellcal validate --dataset=DIR [--json]`: reads a dataset, prints what it holds, or the errors (exit 2).
#include <iostream>
#include <nlohmann/json.hpp>

#include "io/dataset_io.h"
#include "io/summary.h"
#include "problems/errors.h"
#include "tools/commands.h"
#include "tools/flags.h"

namespace cellcal {

int RunValidate() {
  RequireFlags({"dataset"}, "cellcal validate --dataset=DIR, e.g. --dataset=datasets/paper_cell");
  std::vector<std::string> errors;
  try {
    const Dataset d = ReadDataset(FLAGS_dataset);
    const DatasetSummary s = Summarize(CellProblem(d));
    if (FLAGS_json)
      std::cout << JsonText(s.json) << "\n";
    else
      std::cout << s.text;
    return kExitOk;
  } catch (const InputErrors& e) {
    errors = e.messages();
  } catch (const InputError& e) {
    errors = {e.what()};
  }
  for (const auto& m : errors) std::cerr << "error: " << m << "\n";
  if (FLAGS_json) std::cout << JsonText(nlohmann::json{{"valid", false}, {"errors", errors}}) << "\n";
  return kExitBadInput;
}

}  // namespace cellcal
