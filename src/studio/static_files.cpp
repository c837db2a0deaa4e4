#include "handsight/studio/static_files.hpp"


#include <cstdlib>
#include <system_error>
#include <vector>

#include "handsight/core/error.hpp"

namespace fs = std::filesystem;

namespace handsight::studio {
namespace {
int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

StaticLookup refuse(StaticLookup::Result r, std::string why) {
  StaticLookup s;
  s.result = r;
  s.why = std::move(why);
  return s;
}

/// True when `p` (canonical) is `root` (canonical) or lies under it.
bool inside(const fs::path& root, const fs::path& p) {
  auto r = root.begin(), q = p.begin();
  for (; r != root.end(); ++r, ++q)
    if (q == p.end() || *r != *q) return false;
  return true;
}
}  // namespace

bool percent_decode(const std::string& in, std::string& out) {
  out.clear();
  out.reserve(in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '%') {
      out += in[i];
      continue;
    }
    if (i + 2 >= in.size()) return false;
    const int hi = hex_value(in[i + 1]), lo = hex_value(in[i + 2]);
    if (hi < 0 || lo < 0) return false;
    out += static_cast<char>(hi * 16 + lo);
    i += 2;
  }
  return true;
}

std::string query_value(const std::string& target, const std::string& key) {
  const auto q = target.find('?');
  if (q == std::string::npos) return "";
  size_t pos = q + 1;
  while (pos <= target.size()) {
    size_t end = target.find('&', pos);
    if (end == std::string::npos) end = target.size();
    const std::string item = target.substr(pos, end - pos);
    const auto eq = item.find('=');
    if (item.substr(0, eq) == key) {
      std::string v;
      return eq != std::string::npos && percent_decode(item.substr(eq + 1), v) ? v : "";
    }
    pos = end + 1;
  }
  return "";
}

StaticLookup resolve_static(const fs::path& root, const std::string& target) {
  using R = StaticLookup::Result;
  std::string raw = target.substr(0, target.find_first_of("?#"));
  if (raw.empty() || raw[0] != '/') return refuse(R::BadRequest, "the target must start with /");
  std::string path;
  if (!percent_decode(raw, path)) return refuse(R::BadRequest, "malformed percent-encoding");
  // A '%' that survives one decoding is double encoding (%252e%252e = "%2e%2e"): no page needs
  // it, and a second decoder somewhere down the line would turn it into "..".
  if (path.find('%') != std::string::npos) return refuse(R::BadRequest, "double percent-encoding");
  if (path.find('\0') != std::string::npos || path.find('\\') != std::string::npos)
    return refuse(R::BadRequest, "NUL or backslash in the path");
  if (path.back() == '/') path += "index.html";
  std::string rel;
  size_t pos = 1;
  while (pos <= path.size()) {
    size_t end = path.find('/', pos);
    if (end == std::string::npos) end = path.size();
    const std::string seg = path.substr(pos, end - pos);
    if (seg == "." || seg == "..") return refuse(R::BadRequest, "'.' or '..' in the path");
    if (!seg.empty()) rel += (rel.empty() ? "" : "/") + seg;
    pos = end + 1;
  }
  if (rel.empty()) rel = "index.html";
  std::error_code ec;
  const fs::path croot = fs::canonical(root, ec);
  if (ec) return refuse(R::NotFound, "no asset folder");
  const fs::path file = fs::canonical(croot / rel, ec);
  if (ec) return refuse(R::NotFound, "no such file");
  if (!inside(croot, file)) return refuse(R::Forbidden, "the path leaves the asset folder");
  if (!fs::is_regular_file(file, ec)) return refuse(R::NotFound, "not a file");
  StaticLookup s;
  s.result = R::Found;
  s.file = file;
  return s;
}

std::string mime_type(const fs::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".ico") return "image/x-icon";
  return "application/octet-stream";
}

fs::path find_web_root() {
  std::vector<fs::path> tried;
  if (const char* env = std::getenv("HANDSIGHT_STUDIO_WEB")) tried.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    tried.push_back(exe.parent_path() / "studio" / "web");
    tried.push_back(exe.parent_path().parent_path() / "share" / "handsight" / "studio" / "web");
  }
  std::string list;
  for (const auto& p : tried) {
    if (fs::is_regular_file(p / "index.html", ec)) return p;
    list += "\n  " + p.string();
  }
  throw InputError("studio: no page folder found (index.html) in:" + list +
                   "\n(build the project, or set HANDSIGHT_STUDIO_WEB or --web DIR)");
}

}  // namespace handsight::studio
