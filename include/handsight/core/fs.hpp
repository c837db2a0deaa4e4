#pragma once
// File helpers: outputs are written to a temporary name and renamed when complete, so a
// failed run never leaves a partial file that looks finished.
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>

namespace handsight {

/// A file written under a temporary sibling name (temp_sibling) and renamed onto its path by
/// commit() once its bytes are on the disk: flushed, fsync'ed, closed, renamed, and the folder
/// fsync'ed, so a crash or a power cut leaves the old file or the whole new one, never a part.
/// discard() (and the destructor, when not committed) deletes the temporary file. Every
/// failure — a full disk (ENOSPC), a file size limit (EFBIG), an I/O error — throws Error
/// naming `what` and the path with the system's reason; the temporary file is then deleted.
/// The one implementation of an atomic output (write_file_atomic, the file: event sink).
class AtomicFile {
 public:
  AtomicFile(std::filesystem::path path, std::string what);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void append(const char* data, size_t n);
  void append(const std::string& s) { append(s.data(), s.size()); }
  /// Hands the buffered bytes to the system (not yet to the disk).
  void flush();
  void commit();
  void discard();
  const std::filesystem::path& path() const { return path_; }

 private:
  /// Deletes the temporary file and throws an Error naming `what_`, the path and `reason`.
  [[noreturn]] void fail(const std::string& reason);
  /// The same for a system call's errno, with a hint for a full disk or a size limit.
  [[noreturn]] void fail(const char* step, int err);
  std::filesystem::path path_, tmp_;
  std::string what_;
  std::FILE* file_ = nullptr;
  bool pending_ = false;  ///< the temporary file exists (opened, not yet renamed or deleted)
};

/// Writes `content` to `path` atomically (an AtomicFile: temp file in the same folder, fsync,
/// rename). Creates parent folders. Throws Error naming the path and the reason.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

/// Reads a whole file; throws InputError naming the path when missing/unreadable.
std::string read_file(const std::filesystem::path& path);

/// Temporary sibling name used by atomic writers: "<dir>/.<name>.tmp-<pid>".
std::filesystem::path temp_sibling(const std::filesystem::path& path);

/// Throws InputError "<what> 'path': does not exist" / "is not a directory".
void require_file(const std::filesystem::path& p, const std::string& what);
void require_dir(const std::filesystem::path& p, const std::string& what);

}  // namespace handsight
