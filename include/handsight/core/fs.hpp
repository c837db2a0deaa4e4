#pragma once
// File helpers: outputs are written to a temporary name and renamed when complete, so a
// failed run never leaves a partial file that looks finished.
#include <filesystem>
#include <functional>
#include <string>

namespace handsight {

/// Writes `content` to `path` atomically (temp file in the same folder + rename).
/// Creates parent folders. Throws Error naming the path and the reason.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

/// Reads a whole file; throws InputError naming the path when missing/unreadable.
std::string read_file(const std::filesystem::path& path);

/// Temporary sibling name used by atomic writers: "<dir>/.<name>.tmp-<pid>".
std::filesystem::path temp_sibling(const std::filesystem::path& path);

/// Throws InputError "<what> 'path': does not exist" / "is not a directory".
void require_file(const std::filesystem::path& p, const std::string& what);
void require_dir(const std::filesystem::path& p, const std::string& what);

}  // namespace handsight
