// Writing output so that it appears whole or not at all: a file through a temporary file and a rename, a
// dataset directory through a temporary directory and a rename. Every writer of the project goes through
// here.
#pragma once

#include <map>
#include <set>
#include <string>

namespace cellcal {

// Writes `text` to `path`; throws InputError naming the path when it cannot.
void WriteFileAtomically(const std::string& path, const std::string& text);

// Writes `files` (name -> text) as the directory `dir`, replacing a previous one. Refuses (InputError) a
// `dir` that exists and holds anything but the names in `replaceable`, or that is not a directory.
void WriteDirectoryAtomically(const std::string& dir,
                              const std::map<std::string, std::string>& files,
                              const std::set<std::string>& replaceable,
                              const std::string& what);

}  // namespace cellcal
