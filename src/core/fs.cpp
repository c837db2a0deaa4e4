#include "handsight/core/fs.hpp"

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

void write_file_atomic(const fs::path& path, const std::string& content) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  if (ec) throw Error("cannot create folder '" + path.parent_path().string() + "': " + ec.message());
  const fs::path tmp = temp_sibling(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot write '" + path.string() + "': " + std::strerror(errno));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      fs::remove(tmp, ec);
      throw Error("cannot write '" + path.string() + "': write failed (disk full?)");
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp);
    throw Error("cannot write '" + path.string() + "': " + ec.message());
  }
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
