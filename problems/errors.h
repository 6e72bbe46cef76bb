// The error tiers of the project, one type per exit code of the tools (docs/cli.md): bad input (2) names the
// file, line and field and what was expected; a problem that cannot be solved as posed (3) says why and what
// would fix it; a solve that produced no usable result (4) says why nothing was written. Internal invariants
// are guarded by glog's CHECK, never by these.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace cellcal {

namespace internal {
// An error made of several lines, each one complete (a message, a reason).
class ErrorLines : public std::runtime_error {
 public:
  explicit ErrorLines(std::vector<std::string> lines)
      : std::runtime_error(Join(lines)), lines_(std::move(lines)) {}
  const std::vector<std::string>& lines() const { return lines_; }

 private:
  static std::string Join(const std::vector<std::string>& lines) {
    std::string s;
    for (const auto& e : lines) s += (s.empty() ? "" : "\n") + e;
    return s;
  }
  std::vector<std::string> lines_;
};
}  // namespace internal

// Bad user input: files, fields, flags (exit code 2).
class InputError : public std::runtime_error {
 public:
  // "FILE:LINE: FIELD: MESSAGE" (LINE omitted when 0, FIELD when empty).
  InputError(const std::string& file, int line, const std::string& field, const std::string& message)
      : std::runtime_error(Format(file, line, field, message)) {}
  explicit InputError(const std::string& message) : std::runtime_error(message) {}

  static std::string Format(const std::string& file,
                            int line,
                            const std::string& field,
                            const std::string& message) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    if (!field.empty()) s += ": " + field;
    return s + ": " + message;
  }
};

// Several independent input errors found in one pass (exit code 2).
class InputErrors : public internal::ErrorLines {
 public:
  using ErrorLines::ErrorLines;
  const std::vector<std::string>& messages() const { return lines(); }
};

// The problem cannot be solved as posed: a free gauge, a disconnected frame, an unobservable direction, too
// few views (exit code 3). Each reason names the frames and the fix.
class UnsolvableError : public internal::ErrorLines {
 public:
  using ErrorLines::ErrorLines;
  const std::vector<std::string>& reasons() const { return lines(); }
};

// The solve ran but its result fails its own checks (no convergence, infinite cost, a covariance that could
// not be computed): nothing is written (exit code 4).
class NotUsableError : public std::runtime_error {
 public:
  explicit NotUsableError(const std::string& reason) : std::runtime_error(reason) {}
};

}  // namespace cellcal
