// See filestorage_guard.hpp.
#include "handsight/core/filestorage_guard.hpp"

#include <fmt/format.h>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"

namespace handsight {

namespace {

bool is_marker(const std::string& text, size_t at, size_t end) {
  if (end - at < 3) return false;
  const std::string m = text.substr(at, 3);
  if (m != "---" && m != "...") return false;
  return end - at == 3 || text[at + 3] == ' ' || text[at + 3] == '\t' || text[at + 3] == '\r';
}

}  // namespace

void check_filestorage_text(const std::string& text, const std::string& what) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || text[first] == '<' || text[first] == '{') return;  // empty, XML, JSON
  bool content = false;
  size_t line = 1;
  for (size_t at = 0; at < text.size(); ++line) {
    size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    if (is_marker(text, at, end)) {
      if (content)
        throw InputError(fmt::format("{}: line {}: a second YAML document ('{}' after content); the file must hold "
                                     "one document",
                                     what, line, text.substr(at, 3)));
    } else {
      const size_t c = text.find_first_not_of(" \t\r", at);
      if (c != std::string::npos && c < end && text[c] != '#' && !(c == at && text[c] == '%')) content = true;
    }
    at = end + 1;
  }
}

void check_filestorage_file(const std::string& path, const std::string& what) {
  check_filestorage_text(read_file(path), what + " '" + path + "'");
}

}  // namespace handsight
