// Errors in user input (files, fields, flags). Every message names the file, the field (and the line where
// the parser knows it) and what was expected; tools map InputError to exit code 2.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace cellcal {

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

// Several independent input errors found in one pass.
class InputErrors : public std::runtime_error {
 public:
  explicit InputErrors(std::vector<std::string> messages)
      : std::runtime_error(Join(messages)), messages_(std::move(messages)) {}
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  static std::string Join(const std::vector<std::string>& m) {
    std::string s;
    for (const auto& e : m) s += (s.empty() ? "" : "\n") + e;
    return s;
  }
  std::vector<std::string> messages_;
};

}  // namespace cellcal
