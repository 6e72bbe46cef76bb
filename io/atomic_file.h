// Writing output so that it appears whole or not at all: a file through a temporary file and a rename, a
// dataset directory through a temporary directory and a rename. Every writer of the project goes through
// here.
#pragma once

#include <functional>
#include <map>
#include <set>
#include <string>

namespace cellcal {

// Refuses (InputError naming `flag` and the path) an output path that exists and is not a regular file (a
// directory, a device, a FIFO, a socket, a symlink) or whose directory does not exist: to be called before
// any work, so that nothing is computed for an output that cannot be written.
void CheckOutputFile(const std::string& path, const std::string& flag);

// Writes `text` to `path` through a unique temporary file in the same directory and a rename (CheckOutputFile
// first); throws InputError naming the path when it cannot, and leaves nothing behind.
void WriteFileAtomically(const std::string& path, const std::string& text);

// The same for a writer that needs a file name (OpenCV's FileStorage): `write` is called with a unique
// temporary path in the target's directory, ending in `extension`.
void WriteFileAtomicallyWith(const std::string& path,
                             const std::string& extension,
                             const std::function<void(const std::string& temporary)>& write);

// Writes `files` (name -> text) as the directory `dir`, replacing a previous one. Refuses (InputError) a
// `dir` that exists and holds anything but the names in `replaceable`, or that is not a directory.
void WriteDirectoryAtomically(const std::string& dir,
                              const std::map<std::string, std::string>& files,
                              const std::set<std::string>& replaceable,
                              const std::string& what);

}  // namespace cellcal
