// The `cellcal` binary: one executable with subcommands (`cellcal <command> --flags`). It lists the commands,
// hands the command line to the command's flag list (command_line.cc), runs the command and maps every error
// to its exit code, here and nowhere else; with --json, an error is also a JSON object on stdout.
#include <gflags/gflags.h>
#include <yaml-cpp/exceptions.h>

#include <cstring>
#include <iostream>

#include "io/version.h"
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
  o << "\n`cellcal <command> --help` (or `cellcal help <command>`) lists a command's flags; `cellcal "
       "--version`\n"
       "prints the version. Exit codes: 0 ok, 1 internal error, 2 bad input, 3 a problem that cannot be "
       "solved\n"
       "as posed, 4 no usable solution.\n";
}

bool json_error_printed = false;

}  // namespace

void MarkJsonErrorPrinted() { json_error_printed = true; }

namespace {

// A command that takes --json and was given it: its errors go to stdout as JSON too.
bool WantsJson(const Command& command) {
  bool has = false;
  for (const FlagUse& f : command.flags) has |= f.name == "json";
  std::string value;
  return has && gflags::GetCommandLineOption("json", &value) && value == "true";
}

// `{"error": {"exit_code", "kind", "messages"}}` on stdout, for scripts that read --json (docs/cli.md).
void PrintJsonError(int exit_code, const char* kind, const std::vector<std::string>& messages) {
  const nlohmann::json j = {{"error", {{"exit_code", exit_code}, {"kind", kind}, {"messages", messages}}}};
  std::cout << JsonText(j) << "\n";
}

// The command's exit code; every error it throws mapped to its tier's (docs/cli.md).
int Run(const Command& command, int argc, char** argv) {
  int code = kExitOk;
  const char* kind = "";
  std::vector<std::string> messages;
  try {
    if (!ParseCommandLine(command, argc, argv)) return kExitOk;  // --help
    return command.run();
  } catch (const InputErrors& e) {
    for (const auto& m : e.messages()) std::cerr << "error: " << m << "\n";
    code = kExitBadInput, kind = "bad input", messages = e.messages();
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    code = kExitBadInput, kind = "bad input", messages = {e.what()};
  } catch (const YAML::Exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    code = kExitBadInput, kind = "bad input", messages = {e.what()};
  } catch (const UnsolvableError& e) {
    std::cerr << "cannot solve as posed:\n";
    for (const auto& reason : e.reasons()) std::cerr << "  - " << reason << "\n";
    code = kExitUnsolvable, kind = "cannot solve as posed", messages = e.reasons();
  } catch (const NotUsableError& e) {
    std::cerr << "error: no usable result: " << e.what() << " (nothing written)\n";
    code = kExitNotUsable, kind = "no usable result", messages = {e.what()};
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    code = kExitInternal, kind = "internal error", messages = {e.what()};
  }
  if (WantsJson(command) && !json_error_printed) PrintJsonError(code, kind, messages);
  return code;
}

const Command* FindCommand(const std::string& name) {
  for (const Command& c : Commands())
    if (c.name == name) return &c;
  return nullptr;
}

// "unknown command", with the closest command's name when there is one.
int UnknownCommand(const std::string& name) {
  std::vector<std::string> names;
  for (const Command& c : Commands()) names.push_back(c.name);
  const std::string best = ClosestName(name, names);
  std::cerr << "cellcal: unknown command '" << name << "'"
            << (best.empty() ? "" : " (did you mean " + best + "?)") << "\n\n";
  PrintMainHelp(std::cerr);
  return kExitBadInput;
}

}  // namespace
}  // namespace cellcal

int main(int argc, char** argv) {
  using namespace cellcal;
  const std::string first = argc < 2 ? "" : argv[1];
  if (first == "--version" || first == "version") {
    std::cout << "cellcal " << CellcalVersion() << "\n";
    return kExitOk;
  }
  if (first == "help" && argc >= 3) {  // `cellcal help CMD`, as `cellcal CMD --help`
    if (const Command* c = FindCommand(argv[2])) {
      std::fputs(CommandHelp(*c).c_str(), stdout);
      return kExitOk;
    }
    return UnknownCommand(argv[2]);
  }
  if (argc < 2 || first == "--help" || first == "-h" || first == "help") {
    PrintMainHelp(std::cout);
    return argc < 2 ? kExitBadInput : kExitOk;
  }
  if (const Command* c = FindCommand(first)) return Run(*c, argc, argv);
  return UnknownCommand(first);
}
