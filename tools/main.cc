// The `cellcal` binary: one executable with subcommands (`cellcal <command> --flags`). It lists the commands,
// hands the command line to the command's flag list (command_line.cc), runs the command and maps every error
// to its exit code, here and nowhere else.
#include <yaml-cpp/exceptions.h>

#include <cstring>
#include <iostream>

#include "problems/errors.h"
#include "tools/commands.h"

namespace cellcal {

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      ValidateCommand(),    SimulateCommand(),   SolveCommand(),       CompareCommand(),
      ImportPosesCommand(), RenderCommand(),     DetectCommand(),      IntrinsicsCommand(),
      BaselineCommand(),    MonteCarloCommand(), TriangulateCommand(), TrackCommand(),
      InitCommand(),        ReportCommand(),     ExportCommand(),      BenchCommand(),
  };
  return commands;
}

namespace {

void PrintMainHelp(std::ostream& o) {
  o << "cellcal: joint bundle adjustment for robot work cells\n\nusage: cellcal <command> "
       "[--flags]\n\ncommands:\n";
  for (const Command& c : Commands())
    o << "  " << c.name << std::string(std::max<size_t>(2, 14 - c.name.size()), ' ') << c.summary << "\n";
  o << "\n`cellcal <command> --help` lists a command's flags. Exit codes: 0 ok, 1 internal error, 2 bad "
       "input,\n"
       "3 a problem that cannot be solved as posed, 4 no usable solution.\n";
}

// The command's exit code; every error it throws mapped to its tier's (docs/cli.md).
int Run(const Command& command, int argc, char** argv) {
  try {
    if (!ParseCommandLine(command, argc, argv)) return kExitOk;  // --help
    return command.run();
  } catch (const InputErrors& e) {
    for (const auto& m : e.messages()) std::cerr << "error: " << m << "\n";
    return kExitBadInput;
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const YAML::Exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const UnsolvableError& e) {
    std::cerr << "cannot solve as posed:\n";
    for (const auto& reason : e.reasons()) std::cerr << "  - " << reason << "\n";
    return kExitUnsolvable;
  } catch (const NotUsableError& e) {
    std::cerr << "error: no usable result: " << e.what() << " (nothing written)\n";
    return kExitNotUsable;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return kExitInternal;
  }
}

}  // namespace
}  // namespace cellcal

int main(int argc, char** argv) {
  using namespace cellcal;
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    PrintMainHelp(std::cout);
    return argc < 2 ? kExitBadInput : kExitOk;
  }
  for (const Command& c : Commands())
    if (c.name == argv[1]) return Run(c, argc, argv);
  std::cerr << "cellcal: unknown command '" << argv[1] << "'\n\n";
  PrintMainHelp(std::cerr);
  return kExitBadInput;
}
