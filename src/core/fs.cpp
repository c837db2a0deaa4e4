#include "handsight/core/fs.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "handsight/core/error.hpp"

namespace fs = std::filesystem;

namespace handsight {

fs::path temp_sibling(const fs::path& path) {
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  return dir / ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()));
}

AtomicFile::AtomicFile(fs::path path, std::string what)
    : path_(std::move(path)), tmp_(temp_sibling(path_)), what_(std::move(what)) {
  std::error_code ec;
  if (path_.has_parent_path()) fs::create_directories(path_.parent_path(), ec);
  if (ec) throw Error(what_ + "'" + path_.string() + "': cannot create its folder: " + ec.message());
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) throw Error(what_ + "'" + path_.string() + "': cannot be written: " + std::strerror(errno));
  pending_ = true;
}

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::fail(const std::string& reason) {
  discard();
  throw Error(what_ + "'" + path_.string() + "': " + reason);
}

void AtomicFile::fail(const char* step, int err) {
  std::string why = std::strerror(err);
  if (err == ENOSPC) why += " (the disk is full)";
  if (err == EFBIG) why += " (over the file size limit)";
  fail(std::string(step) + " failed: " + why + "; nothing was kept");
}

void AtomicFile::append(const char* data, size_t n) {
  if (!file_) throw Error(what_ + "'" + path_.string() + "': written after it was closed");
  if (n > 0 && std::fwrite(data, 1, n, file_) != n) fail("write", errno);
}

void AtomicFile::flush() {
  if (file_ && std::fflush(file_) != 0) fail("write", errno);
}

void AtomicFile::commit() {
  if (!file_) return;
  // The bytes on the disk before the name appears (a buffered write fails here on a full disk).
  if (std::fflush(file_) != 0) fail("write", errno);
  if (::fsync(::fileno(file_)) != 0) fail("sync to disk", errno);
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) fail("close", errno);
  std::error_code ec;
  fs::rename(tmp_, path_, ec);
  if (ec) fail("cannot be renamed into place: " + ec.message());
  pending_ = false;
  // And the rename itself on the disk: the folder's entry (best effort; some filesystems refuse).
  const fs::path dir = path_.has_parent_path() ? path_.parent_path() : fs::path(".");
  if (const int d = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY); d >= 0) {
    (void)::fsync(d);
    ::close(d);
  }
}

void AtomicFile::discard() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  if (!pending_) return;
  pending_ = false;
  std::error_code ec;
  fs::remove(tmp_, ec);
}

void write_file_atomic(const fs::path& path, const std::string& content) {
  AtomicFile out(path, "output ");
  out.append(content);
  out.commit();
}

std::string read_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError("'" + path.string() + "': file does not exist");
  if (fs::is_directory(path, ec)) throw InputError("'" + path.string() + "': is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("'" + path.string() + "': cannot be read: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void require_file(const fs::path& p, const std::string& what) {
  std::error_code ec;
  if (!fs::exists(p, ec)) throw InputError(what + " '" + p.string() + "': does not exist");
  if (fs::is_directory(p, ec)) throw InputError(what + " '" + p.string() + "': is a folder, not a file");
}

void require_dir(const fs::path& p, const std::string& what) {
  std::error_code ec;
  if (!fs::exists(p, ec)) throw InputError(what + " '" + p.string() + "': does not exist");
  if (!fs::is_directory(p, ec)) throw InputError(what + " '" + p.string() + "': is not a folder");
}

}  // namespace handsight
