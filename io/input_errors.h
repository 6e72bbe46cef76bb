// Collects independent input errors so that a user sees them all at once (up to a limit), then throws them as
// one InputError or InputErrors. Shared by the dataset readers.
#pragma once

#include <string>
#include <vector>

#include "problems/errors.h"

namespace cellcal {

constexpr size_t kMaxReportedErrors = 20;

class ErrorCollector {
 public:
  template <typename F>
  void Try(F f) {
    try {
      f();
    } catch (const InputError& e) {
      Add(e.what());
    }
  }
  void Add(const std::string& m) {
    if (messages_.size() < kMaxReportedErrors)
      messages_.push_back(m);
    else
      truncated_ = true;
  }
  bool empty() const { return messages_.empty(); }
  bool full() const { return messages_.size() >= kMaxReportedErrors; }
  void ThrowIfAny() {
    if (messages_.empty()) return;
    if (truncated_) messages_.push_back("(more errors not shown)");
    if (messages_.size() == 1) throw InputError(messages_[0]);
    throw InputErrors(messages_);
  }

 private:
  std::vector<std::string> messages_;
  bool truncated_ = false;
};

// The names separated by commas, for messages that list what was expected.
inline std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& e : v) s += (s.empty() ? "" : ", ") + e;
  return s;
}

}  // namespace cellcal
