// See filestorage_guard.hpp.
#include "handsight/core/filestorage_guard.hpp"

#include <algorithm>
#include <cctype>
#include <exception>
#include <string>
#include <string_view>

#include <fmt/format.h>
#include <zlib.h>

#include <opencv2/core.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"

namespace handsight {

namespace {

bool starts_marker(const std::string& text, size_t at, size_t end) {
  if (end - at < 3) return false;
  const std::string m = text.substr(at, 3);
  return m == "---" || m == "...";
}

/// The header marker OpenCV writes: "---" alone (trailing blanks allowed).
bool plain_header(const std::string& text, size_t at, size_t end) {
  if (text.compare(at, 3, "---") != 0) return false;
  for (size_t i = at + 3; i < end; ++i)
    if (text[i] != ' ' && text[i] != '\t' && text[i] != '\r') return false;
  return true;
}

bool xml_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == ':' || c == '-' || c == '.';
}

/// Throws InputError naming the file, the line of text[where] and the reason.
class XmlError {
 public:
  XmlError(const std::string& text, const std::string& what) : text_(text), what_(what) {}
  [[noreturn]] void operator()(size_t where, const char* why) const {
    const auto end = text_.begin() + static_cast<std::ptrdiff_t>(std::min(where, text_.size()));
    throw InputError(fmt::format("{}: line {}: {} (is this an OpenCV XML file?)", what_,
                                 1 + std::count(text_.begin(), end, '\n'), why));
  }

 private:
  const std::string& text_;
  const std::string& what_;
};

/// One tag or "<?" declaration starting at text[i] == '<'.
struct XmlTag {
  bool declaration = false;  ///< "<?...?>"
  bool closing = false;      ///< "</a>"
  bool empty = false;        ///< "<a/>": opens and closes
  std::string_view name;
  size_t next = 0;  ///< the first character after the tag
};

XmlTag scan_xml_tag(const std::string& text, size_t i, const XmlError& fail) {
  const size_t n = text.size();
  auto skip_space = [&](size_t k) {
    while (k < n && std::isspace(static_cast<unsigned char>(text[k]))) ++k;
    return k;
  };
  XmlTag tag;
  tag.declaration = text.compare(i, 2, "<?") == 0;
  size_t k = i + (tag.declaration ? 2 : 1);
  tag.closing = !tag.declaration && k < n && text[k] == '/';
  if (tag.closing) ++k;
  const size_t name = k;
  while (k < n && xml_name_char(text[k])) ++k;
  if (k == name) fail(i, "a '<' that starts no tag");
  tag.name = std::string_view(text).substr(name, k - name);
  // Attributes up to the tag's end: '>', "/>", or "?>" for a declaration.
  for (;;) {
    k = skip_space(k);
    if (k >= n) fail(i, "a tag is not closed");
    const size_t closer = tag.declaration                 ? (text.compare(k, 2, "?>") == 0 ? 2 : 0)
                          : text[k] == '>'                ? 1
                          : text.compare(k, 2, "/>") == 0 ? 2
                                                          : 0;
    if (closer > 0) {
      tag.empty = !tag.declaration && closer == 2;
      tag.next = k + closer;
      return tag;
    }
    const size_t attr = k;
    while (k < n && xml_name_char(text[k])) ++k;
    if (k == attr) fail(k, "a tag holds something other than name=\"value\" attributes");
    k = skip_space(k);
    if (k >= n || text[k] != '=') fail(k, "an attribute has no '=' and value");
    k = skip_space(k + 1);
    if (k >= n || (text[k] != '"' && text[k] != '\'')) fail(k, "an attribute's value is not quoted");
    const size_t close = text.find(text[k], k + 1);
    if (close == std::string::npos) fail(k, "an attribute's value is not closed");
    k = close + 1;
  }
}

/// XML: OpenCV 4.6's XML parser reads through a null pointer on unfinished markup (fuzz
/// board_models-crash-93cf5b55, "<?xmlM\ns=": a declaration's attribute with no value at the
/// end of the text). Every '<' must open markup closed before the next '<': a comment by "-->",
/// "<![CDATA[" by "]]>", other "<!" by '>', and a tag or "<?" declaration whose attributes are
/// name = "value" pairs with the value quoted and closed, by '>' ("?>").
void check_xml_markup(const std::string& text, size_t first, const std::string& what) {
  const XmlError fail(text, what);
  auto skip_to = [&](size_t from, const char* end_mark, const char* why) {
    const size_t e = text.find(end_mark, from);
    if (e == std::string::npos) fail(from, why);
    return e + std::char_traits<char>::length(end_mark);
  };
  const size_t n = text.size();
  size_t i = first;
  // OpenCV writes one <opencv_storage> element; text outside it crashed the parser too (fuzz
  // board_models-crash-148c9519, "<?xml\r?>\ns="). Depth 0 = outside the root element.
  int depth = 0;
  bool root_seen = false;
  while (i < n) {
    if (text[i] != '<') {
      if (depth == 0 && !std::isspace(static_cast<unsigned char>(text[i])))
        fail(i, "text outside the <opencv_storage> element");
      ++i;
      continue;
    }
    if (text.compare(i, 4, "<!--") == 0) {
      i = skip_to(i + 4, "-->", "a comment is not closed");
    } else if (text.compare(i, 9, "<![CDATA[") == 0) {
      i = skip_to(i + 9, "]]>", "a CDATA section is not closed");
    } else if (text.compare(i, 2, "<!") == 0) {
      i = skip_to(i + 2, ">", "a '<!' declaration is not closed");
    } else {
      const XmlTag tag = scan_xml_tag(text, i, fail);
      if (tag.declaration) {
        if (depth > 0) fail(i, "a '<?' declaration inside the document");
      } else {
        if (depth == 0 && (tag.closing || root_seen || tag.name != "opencv_storage"))
          fail(i, "a tag outside the one <opencv_storage> element");
        if (!tag.empty) depth += tag.closing ? -1 : 1;
        if (depth < 0) fail(i, "a closing tag with no opening one");
        if (depth == 0) root_seen = true;
      }
      i = tag.next;
    }
  }
  if (depth > 0) fail(n, "the <opencv_storage> element is not closed");
  if (!root_seen) fail(n, "no <opencv_storage> element");
}

}  // namespace

void check_filestorage_text(const std::string& text, const std::string& what) {
  // Control characters: YAML allows none but tab, LF and CR in a stream, and a NUL made OpenCV's
  // parser, which reads a file's lines as C strings, spin for ever (fuzz pose_library
  // timeout-90bfbec0). Refused in every format.
  for (size_t i = 0, line = 1; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') ++line;
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f)
      throw InputError(
          fmt::format("{}: line {}: a control character (byte 0x{:02x}); is this a text file?", what, line, c));
  }
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || text[first] == '{') return;  // empty, JSON
  if (text[first] == '<') return check_xml_markup(text, first, what);
  // Document markers: only OpenCV's own header "---", before any content. The inputs that hung
  // OpenCV's parser in fuzzing have another ("---" after content, "---x", "...").
  bool content = false, header = false;
  size_t line = 1;
  for (size_t at = 0; at < text.size(); ++line) {
    size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    if (starts_marker(text, at, end)) {
      if (content || header || !plain_header(text, at, end))
        throw InputError(
            fmt::format("{}: line {}: '{}' here (a second YAML document, or a marker with text after "
                        "it); the file must hold one document after one '---'",
                        what, line, text.substr(at, 3)));
      header = true;
    } else {
      const size_t c = text.find_first_not_of(" \t\r", at);
      const bool directive = c == at && c < end && text[c] == '%';
      if (c != std::string::npos && c < end && text[c] != '#' && !directive) {
        // The top level starts at column 0, as OpenCV writes it. The other hangs the fuzzers
        // found start the file indented and later has a line indented less, which the parser
        // never leaves (delta-debugged: "%YAML:1.0\n o:d\n!r\n-").
        if (!content && c != at)
          throw InputError(
              fmt::format("{}: line {}: the first entry is indented; top-level keys must start the line", what, line));
        content = true;
      }
    }
    at = end + 1;
  }
}

namespace {

// check_filestorage_file's work: the whole text of the file at `path` (gunzipped), checked.
std::string read_checked_file(const std::string& path, const std::string& what);

// A cv::FileStorage over text that passed check_filestorage_text (YAML, XML or JSON by content);
// every way it fails to open is an InputError naming `who`.
cv::FileStorage open_checked_text(const std::string& text, const std::string& who, FileStorageRoot root) {
  cv::FileStorage fs;
  const char* const kind = ": not an OpenCV YAML/XML/JSON file";
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_AUTO);
  } catch (const cv::Exception& e) {
    throw InputError(who + kind + " (" + e.err + ")");
  } catch (const std::exception& e) {
    throw InputError(who + kind + " (" + std::string(e.what()) + ")");
  }
  if (!fs.isOpened()) throw InputError(who + kind);
  if (root == FileStorageRoot::Map && !fs.root().isMap()) throw InputError(who + ": expected a map of keys at the top");
  return fs;
}

}  // namespace

cv::FileStorage open_filestorage_text(const std::string& text, const std::string& what, FileStorageRoot root) {
  check_filestorage_text(text, what);
  return open_checked_text(text, what, root);
}

cv::FileStorage open_filestorage_file(const std::string& path, const std::string& what, FileStorageRoot root) {
  // The text checked is the text parsed: read once (and gunzipped), opened from memory.
  return open_checked_text(read_checked_file(path, what), what + " '" + path + "'", root);
}

void read_small_matrix(const cv::FileNode& n, cv::Mat& m, int64_t max_total, const std::string& where) {
  if (n.isMap()) {
    const cv::FileNode r = n["rows"], c = n["cols"];
    if (!r.isInt() || !c.isInt()) throw InputError(where + ": 'rows' and 'cols' must be integers");
    const int64_t rows = static_cast<int>(r), cols = static_cast<int>(c);
    if (rows < 0 || cols < 0 || rows * cols > max_total)
      throw InputError(where + " declares " + std::to_string(rows) + "x" + std::to_string(cols) +
                       " elements (at most " + std::to_string(max_total) + " here)");
  }
  n >> m;
}

void check_filestorage_file(const std::string& path, const std::string& what) { read_checked_file(path, what); }

namespace {

std::string read_checked_file(const std::string& path, const std::string& what) {
  // Read as OpenCV reads it: a gzip file (config/board/default_models.yml.gz) decompressed,
  // anything else as it is (zlib's gzread passes plain files through). At most 512 MB of text:
  // a small file that inflates without end is refused, not read into memory.
  const std::string who = what + " '" + path + "'";
  require_file(path, what);
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw InputError(who + ": cannot be read");
  std::string text;
  char buf[1 << 16];
  int n = 0;
  constexpr size_t kMax = size_t{512} << 20;
  while ((n = gzread(f, buf, sizeof buf)) > 0) {
    text.append(buf, static_cast<size_t>(n));
    if (text.size() > kMax) {
      gzclose(f);
      throw InputError(who + ": more than 512 MB of text");
    }
  }
  int err = 0;
  const char* msg = n < 0 ? gzerror(f, &err) : nullptr;
  const std::string reason = msg ? msg : "";
  gzclose(f);
  if (n < 0) throw InputError(who + ": cannot be read (" + reason + ")");
  check_filestorage_text(text, who);
  return text;
}

}  // namespace

}  // namespace handsight
