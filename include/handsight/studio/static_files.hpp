#pragma once
// The studio's static files: a request target becomes a file inside the asset folder or a
// refusal. Nothing outside the folder is ever served — not by "..", not by percent-encoded or
// double-encoded dots and slashes, not by a symlink that points out (the path is made canonical,
// symlinks resolved, and must still lie under the folder's canonical path).
#include <filesystem>
#include <string>

namespace handsight::studio {

struct StaticLookup {
  enum class Result { Found, BadRequest, Forbidden, NotFound };
  Result result = Result::NotFound;
  std::filesystem::path file;  ///< the canonical file when Found
  std::string why;             ///< a short reason for a refusal (logged, sent as the body)
};

/// Maps a request target ("/live.html?x=1", "/" = "/index.html") to a file under `root`.
/// BadRequest: malformed encoding, NUL or backslash, a "." / ".." segment (also after decoding),
/// encoded characters left after one decoding (double encoding). Forbidden: the canonical path
/// leaves the root (a symlink out). NotFound: no such regular file.
StaticLookup resolve_static(const std::filesystem::path& root, const std::string& target);

/// One percent-decoding pass; false on a malformed escape (%zz, % at the end).
bool percent_decode(const std::string& in, std::string& out);

/// The value of `key` in the target's query string (decoded), "" when absent.
std::string query_value(const std::string& target, const std::string& key);

/// Content-Type for a file name by its extension (text/html, text/javascript, image/png, ...).
std::string mime_type(const std::filesystem::path& file);

/// Where the studio's pages are: $HANDSIGHT_STUDIO_WEB, else beside the program
/// (<bin>/studio/web in the build tree), else <bin>/../share/handsight/studio/web (installed).
/// Throws InputError naming the places tried when none holds index.html.
std::filesystem::path find_web_root();

}  // namespace handsight::studio
