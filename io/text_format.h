// Number formatting and parsing shared by every writer and reader: locale-independent, shortest round-trip
// for doubles (what is written reads back bit for bit), strict parsing that rejects trailing garbage.
#pragma once

#include <charconv>
#include <optional>
#include <string>
#include <string_view>

namespace cellcal {

inline std::string FormatDouble(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof(buf), v);
  std::string s(buf, r.ptr);
  return s;
}

inline std::string FormatFixed(double v, int decimals) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed, decimals);
  return std::string(buf, r.ptr);
}

inline std::optional<double> ParseDouble(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

// The largest snapshot or point id the format accepts (docs/format.md §2.2): ids are stored as int.
constexpr long long kMaxId = 1000000000;

inline std::optional<long long> ParseInt(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  long long v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

// Where a file pattern names the snapshot id: "{snapshot}", or "{snapshot:0Nd}" for the id zero-padded to N
// digits (N 1-9: image00.png is "image{snapshot:02d}.png"). `at` is npos when the pattern has neither.
struct SnapshotField {
  size_t at = std::string::npos, length = 0;
  int width = 0;  // 0: the id as it is
};

inline SnapshotField FindSnapshotField(const std::string& pattern) {
  SnapshotField f;
  for (size_t at = pattern.find("{snapshot"); at != std::string::npos;
       at = pattern.find("{snapshot", at + 1)) {
    if (pattern.compare(at, 10, "{snapshot}") == 0) return {at, 10, 0};
    // "{snapshot:0Nd}"
    if (pattern.size() >= at + 14 && pattern.compare(at, 11, "{snapshot:0") == 0 && pattern[at + 11] >= '1' &&
        pattern[at + 11] <= '9' && pattern.compare(at + 12, 2, "d}") == 0)
      return {at, 14, pattern[at + 11] - '0'};
  }
  return f;
}

// The pattern with its snapshot field replaced by `text` ("*" for a glob, or an id as the field writes it).
inline std::string ReplaceSnapshotField(const std::string& pattern,
                                        const SnapshotField& f,
                                        const std::string& text) {
  return pattern.substr(0, f.at) + text + pattern.substr(f.at + f.length);
}

inline std::string WithSnapshotId(const std::string& pattern, const SnapshotField& f, int id) {
  std::string digits = std::to_string(id);
  if (static_cast<int>(digits.size()) < f.width) digits.insert(0, f.width - digits.size(), '0');
  return ReplaceSnapshotField(pattern, f, digits);
}

}  // namespace cellcal
