// The subcommands of the `cellcal` binary. Each is a thin function: read its flags, call the libraries, map
// errors to exit codes (docs/cli.md): 0 success, 1 internal error, 2 bad input (files, fields, flags).
#pragma once

#include <string>
#include <vector>

namespace cellcal {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;

struct Command {
  std::string name;
  std::string summary;
  std::string usage;
  std::vector<std::string> flags;  // the flags it reads
  int (*run)();
};

int RunValidate();
int RunSimulate();

}  // namespace cellcal
