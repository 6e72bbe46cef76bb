// The subcommands of the `cellcal` binary. A command is its name, a one-line summary, the flags it reads and
// its entry; its usage line and its --help are generated from that flag list (command_line.cc), so a flag is
// named once. Each command_*.cc defines its own flags and returns its Command; the flags several commands
// share are defined and bound in flags.cc. Errors are exceptions (problems/errors.h), mapped to exit codes in
// main.cc (docs/cli.md): 0 success, 1 internal error, 2 bad input (files, fields, flags), 3 a problem that
// cannot be solved as posed, 4 no usable solution.
#pragma once

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace cellcal {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitUnsolvable = 3;  // unobservable, disconnected, free gauge, too few views
constexpr int kExitNotUsable = 4;   // the solver found no usable solution

// The usage lines of a command: most have one; simulate and montecarlo have a second for the ball_tracking
// scenario, whose flags differ.
enum class UsageLine { kFirst, kSecond, kBoth };

// How a command uses one flag: its place in the usage line, the value the usage shows, and the command's own
// words for a flag it shares with others.
struct FlagUse {
  std::string name;
  std::string value;      // after the name in the usage, e.g. "=DIR" or "[=K]"; empty for a bool
  bool required = false;  // refused as missing when not given (written without brackets in the usage)
  std::string help;       // the command's own description (else the flag's own)
  UsageLine line = UsageLine::kFirst;
  std::string alone;         // the value of the flag given without one (--cross_validate alone), if allowed
  bool placeholder = false;  // its default is a placeholder: the scenario's or the file's value applies

  FlagUse Required() const;
  FlagUse Help(std::string text) const;
  FlagUse On(UsageLine l) const;
  FlagUse Alone(std::string value) const;
  FlagUse Placeholder() const;
};

// An optional flag; `value` as the usage writes it after the name ("=DIR"; "" for a bool).
FlagUse Flag(std::string name, std::string value = "");
// The flags of several groups, in order.
std::vector<FlagUse> Flags(std::initializer_list<std::vector<FlagUse>> groups);

struct Command {
  std::string name;
  std::string summary;
  std::vector<FlagUse> flags;
  int (*run)();
  // What the second usage line starts with (e.g. "--scenario=ball_tracking"); empty for one usage line.
  std::string second_line = "";
};

// The usage text generated from the command's flags: "cellcal NAME --required=V [--optional=V] ...", wrapped.
std::string Usage(const Command& command);
// The command's --help: summary, usage and every flag with its type, default and description.
std::string CommandHelp(const Command& command);
// Sets the flags of `argv[2..argc)` for the command; false after printing its help (--help among them).
// Throws InputError for a flag of another command, a value that does not parse or a required flag missing.
bool ParseCommandLine(const Command& command, int argc, char** argv);
// A command that printed its own JSON for an error (validate's {"valid": false, ...}) says so, and the
// generic {"error": ...} object is not printed after it.
void MarkJsonErrorPrinted();

// The name among `names` closest to a mistyped one (within a third of its length in edits), or "".
std::string ClosestName(const std::string& typed, const std::vector<std::string>& names);

// JSON for stdout: indented, and a byte that is not UTF-8 (a Latin-1 name in a message) replaced by U+FFFD
// instead of aborting the output.
inline std::string JsonText(const nlohmann::json& j) {
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
}

// Every command, in the order `cellcal --help` lists them (main.cc).
const std::vector<Command>& Commands();

Command ValidateCommand();
Command SimulateCommand();
Command SolveCommand();
Command CompareCommand();
Command ImportPosesCommand();
Command RenderCommand();
Command DetectCommand();
Command IntrinsicsCommand();
Command BaselineCommand();
Command MonteCarloCommand();
Command TriangulateCommand();
Command TrackCommand();
Command InitCommand();
Command ReportCommand();
Command ExportCommand();
Command BenchCommand();

// The ball_tracking scenario of `simulate`, `render` and `montecarlo` (command_ball_tracking.cc).
int RunSimulateBallTracking();
int RunRenderBallTracking();
int RunMonteCarloBallTracking(int trials);

// The line saying how the triangulated points' reprojection errors compare with the assumed pixel noise, and
// a warning when they are far from it (triangulate, track; command_triangulate.cc).
void ReportNoiseFactor(double factor, bool noise_given);

}  // namespace cellcal
