// A command's usage line and --help, generated from its flag list, and the parsing of its command line: a
// flag that is not in the list, a value that does not parse and a required flag not given are bad input
// (InputError, exit 2) with a message, never an exit(1) from inside gflags.
#include <gflags/gflags.h>

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "io/text_format.h"
#include "problems/errors.h"
#include "tools/commands.h"

namespace cellcal {

FlagUse FlagUse::Required() const {
  FlagUse f = *this;
  f.required = true;
  return f;
}

FlagUse FlagUse::Help(std::string text) const {
  FlagUse f = *this;
  f.help = std::move(text);
  return f;
}

FlagUse FlagUse::On(UsageLine l) const {
  FlagUse f = *this;
  f.line = l;
  return f;
}

FlagUse FlagUse::Alone(std::string v) const {
  FlagUse f = *this;
  f.alone = std::move(v);
  return f;
}

FlagUse FlagUse::Placeholder() const {
  FlagUse f = *this;
  f.placeholder = true;
  return f;
}

FlagUse Flag(std::string name, std::string value) {
  FlagUse f;
  f.name = std::move(name);
  f.value = std::move(value);
  return f;
}

std::vector<FlagUse> Flags(std::initializer_list<std::vector<FlagUse>> groups) {
  std::vector<FlagUse> out;
  for (const std::vector<FlagUse>& g : groups) out.insert(out.end(), g.begin(), g.end());
  return out;
}

namespace {

// Of a usage line's text after "usage: " (or the seven spaces before the second line).
constexpr size_t kUsageWidth = 103;

gflags::CommandLineFlagInfo Info(const std::string& name) {
  gflags::CommandLineFlagInfo info;
  if (!gflags::GetCommandLineFlagInfo(name.c_str(), &info))
    throw std::logic_error("the flag --" + name + " is listed by a command but not defined");
  return info;
}

// "--name=V", "--name" or "--noname" (a bool whose default is true), in brackets unless required.
std::string UsageWord(const FlagUse& f) {
  const gflags::CommandLineFlagInfo info = Info(f.name);
  std::string word = "--" + f.name + f.value;
  if (info.type == "bool" && info.default_value == "true") word = "--no" + f.name;
  return f.required ? word : "[" + word + "]";
}

// One usage line: "cellcal NAME LEAD WORD ...", wrapped with the words aligned after the command's name.
std::string UsageLineText(const Command& c, const std::string& lead, bool second) {
  const std::string start = "cellcal " + c.name + " ";
  std::vector<std::string> words;
  if (!lead.empty()) words.push_back(lead);
  for (int pass = 0; pass < 2; ++pass)  // the required flags first
    for (const FlagUse& f : c.flags) {
      const bool shown = f.line == UsageLine::kBoth || (f.line == UsageLine::kSecond) == second;
      if (shown && f.required == (pass == 0)) words.push_back(UsageWord(f));
    }
  std::string text = start, line = start;
  for (const std::string& w : words) {
    if (line.size() > start.size() && line.size() + w.size() + 1 > kUsageWidth) {
      text += "\n" + std::string(start.size(), ' ');
      line = std::string(start.size(), ' ');
    } else if (line.size() > start.size()) {
      text += " ", line += " ";
    }
    text += w, line += w;
  }
  return text;
}

const FlagUse* Find(const Command& c, const std::string& name) {
  for (const FlagUse& f : c.flags)
    if (f.name == name) return &f;
  return nullptr;
}

// The flag of the command closest to a mistyped one, as " (did you mean --NAME?)", or "".
std::string FlagSuggestion(const Command& c, const std::string& name) {
  std::vector<std::string> names;
  for (const FlagUse& f : c.flags) names.push_back(f.name);
  const std::string best = ClosestName(name, names);
  return best.empty() ? "" : " (did you mean --" + best + "?)";
}

}  // namespace

std::string ClosestName(const std::string& typed, const std::vector<std::string>& names) {
  // Edits between the two (insertions, deletions, substitutions, and swaps of neighbours: "slove" is one
  // from "solve"); a suggestion only within a third of the word (at least 1, at most 3 edits).
  auto distance = [](const std::string& a, const std::string& b) {
    std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
    for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
    for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
    for (size_t i = 1; i <= a.size(); ++i)
      for (size_t j = 1; j <= b.size(); ++j) {
        d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1])});
        if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
          d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    return d[a.size()][b.size()];
  };
  const size_t limit = std::min<size_t>(3, std::max<size_t>(1, typed.size() / 3));
  std::string best;
  size_t best_distance = limit + 1;
  for (const std::string& n : names) {
    const size_t d = distance(typed, n);
    if (d < best_distance) best = n, best_distance = d;
  }
  return best;
}

std::string Usage(const Command& c) {
  std::string usage = UsageLineText(c, "", false);
  if (!c.second_line.empty()) usage += "\n       " + UsageLineText(c, c.second_line, true);
  return usage;
}

std::string CommandHelp(const Command& c) {
  std::ostringstream o;
  o << "cellcal " << c.name << ": " << c.summary << "\n\nusage: " << Usage(c) << "\n\nflags:\n";
  for (const FlagUse& f : c.flags) {
    const gflags::CommandLineFlagInfo info = Info(f.name);
    std::string value = info.default_value.empty() ? "\"\"" : info.default_value;
    if (info.type == "double") value = FormatDouble(std::stod(info.default_value));
    o << "  --" << f.name << " (" << info.type;
    if (f.required)
      o << ", required";
    else if (!f.placeholder)
      o << ", default " << value;
    o << ")\n      " << (f.help.empty() ? info.description : f.help) << "\n";
  }
  return o.str();
}

bool ParseCommandLine(const Command& c, int argc, char** argv) {
  const std::string who = "cellcal " + c.name + ": ";
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h" || arg == "-help") {
      std::fputs(CommandHelp(c).c_str(), stdout);
      return false;
    }
    if (arg.rfind("-", 0) != 0)
      throw InputError(who + "unexpected argument '" + arg + "' (flags are --name=value)");
    std::string name = arg.substr(arg.rfind("--", 0) == 0 ? 2 : 1);
    const size_t eq = name.find('=');
    std::string value = eq == std::string::npos ? "" : name.substr(eq + 1);
    name = name.substr(0, eq);
    const FlagUse* use = Find(c, name);
    if (!use && name.rfind("no", 0) == 0 && eq == std::string::npos && Find(c, name.substr(2)) &&
        Info(name.substr(2)).type == "bool") {
      name = name.substr(2);
      value = "false";
    } else if (!use) {
      throw InputError(who + "unknown flag --" + name + FlagSuggestion(c, name) + " (see cellcal " + c.name +
                       " --help)");
    } else if (eq == std::string::npos && !use->alone.empty()) {
      value = use->alone;
    } else if (eq == std::string::npos && Info(name).type == "bool") {
      value = "true";
    } else if (eq == std::string::npos) {
      // "--name value", as most command lines take it; the value may be negative ("-0.5"), not a flag.
      if (i + 1 >= argc || std::string(argv[i + 1]).rfind("--", 0) == 0)
        throw InputError(who + "--" + name + " needs a value (--" + name + "=... or --" + name + " ...)");
      value = argv[++i];
    }
    if (gflags::SetCommandLineOption(name.c_str(), value.c_str()).empty())
      throw InputError(who + "--" + name + "=" + value + ": expected a value of type " + Info(name).type);
  }
  std::string required;
  for (const FlagUse& f : c.flags)
    if (f.required) required += " " + UsageWord(f);
  for (const FlagUse& f : c.flags) {
    std::string value;
    if (f.required && (!gflags::GetCommandLineOption(f.name.c_str(), &value) || value.empty()))
      throw InputError("--" + f.name + ": missing (usage: cellcal " + c.name + required +
                       " ...; see cellcal " + c.name + " --help)");
  }
  return true;
}

}  // namespace cellcal
