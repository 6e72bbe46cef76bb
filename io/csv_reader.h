// Reading the project's CSV files (snapshots.csv, observations.csv, image manifests): the whole text at once,
// then every data row with its line number after a checked header; comments (#) and empty lines are skipped.
// Errors name the file, the line and the column.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "io/input_errors.h"

namespace cellcal {

struct CsvFile {
  std::string name;  // for messages
  std::string text;
};

// The whole file; throws InputError when it cannot be read.
CsvFile LoadText(const std::string& path);

// Calls f(line_number, fields) for every non-empty, non-comment line after the header; checks the header.
template <typename F>
void ForEachRow(const CsvFile& file, const std::vector<std::string>& header, ErrorCollector* errors, F f) {
  const std::string& t = file.text;
  size_t pos = 0;
  int line_no = 0;
  bool header_seen = false;
  std::vector<std::string_view> fields;
  while (pos < t.size() && !errors->full()) {
    size_t end = t.find('\n', pos);
    if (end == std::string::npos) end = t.size();
    std::string_view line(t.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() || line[0] == '#') continue;
    fields.clear();
    size_t s = 0;
    while (true) {
      size_t c = line.find(',', s);
      fields.push_back(line.substr(s, c == std::string_view::npos ? std::string_view::npos : c - s));
      if (c == std::string_view::npos) break;
      s = c + 1;
    }
    if (!header_seen) {
      header_seen = true;
      std::string got(line);
      std::string want;
      for (const auto& h : header) want += (want.empty() ? "" : ",") + h;
      if (got != want) {
        errors->Add(
            InputError::Format(file.name, line_no, "header", "expected '" + want + "', got '" + got + "'"));
        return;
      }
      continue;
    }
    if (fields.size() != header.size()) {
      errors->Add(InputError::Format(file.name, line_no, "",
                                     "expected " + std::to_string(header.size()) +
                                         " comma-separated values (" + Join(header) + "), got " +
                                         std::to_string(fields.size())));
      continue;
    }
    errors->Try([&] { f(line_no, fields); });
  }
  if (!header_seen)
    errors->Add(InputError::Format(file.name, 0, "", "the file is empty (expected the header line)"));
}

}  // namespace cellcal
