#pragma once
// The include-layer rule of docs/architecture.md, checked on a source tree: parse the
// ```layers block (module: modules it may include besides itself, `*` = any), read every
// #include under include/handsight/, src/ and reference/, name the module each one points
// at, and report each one the rule does not allow.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace include_rule {

namespace fs = std::filesystem;

/// module -> modules it may include besides itself ("*" = any).
using Layers = std::map<std::string, std::set<std::string>>;

/// The ```layers block of a markdown text. Throws std::runtime_error when there is no such
/// block, a line has no ':', a module is listed twice or a dependency is no listed module.
inline Layers parse_layers(const std::string& markdown) {
  std::istringstream in(markdown);
  std::string line;
  bool inside = false, found = false;
  int number = 0;
  Layers layers;
  std::vector<std::pair<int, std::string>> deps;  // line number, dependency: checked after
  while (std::getline(in, line)) {
    ++number;
    const std::string trimmed = std::regex_replace(line, std::regex("^\\s+|\\s+$"), "");
    if (!inside) {
      if (trimmed == "```layers") inside = found = true;
      continue;
    }
    if (trimmed == "```") {
      inside = false;
      break;
    }
    const std::string content = trimmed.substr(0, trimmed.find('#'));
    if (content.find_first_not_of(" \t") == std::string::npos) continue;
    const size_t colon = content.find(':');
    if (colon == std::string::npos)
      throw std::runtime_error("layers block line " + std::to_string(number) + ": expected 'module: deps...', got '" +
                               trimmed + "'");
    std::istringstream name_in(content.substr(0, colon)), deps_in(content.substr(colon + 1));
    std::string module, extra, dep;
    name_in >> module >> extra;
    if (module.empty() || !extra.empty())
      throw std::runtime_error("layers block line " + std::to_string(number) + ": one module name before ':'");
    if (layers.count(module))
      throw std::runtime_error("layers block line " + std::to_string(number) + ": module " + module +
                               " is listed twice");
    auto& allowed = layers[module];
    while (deps_in >> dep) {
      allowed.insert(dep);
      if (dep != "*") deps.emplace_back(number, dep);
    }
  }
  if (!found) throw std::runtime_error("no ```layers block");
  if (inside) throw std::runtime_error("the ```layers block is not closed");
  for (const auto& [n, dep] : deps)
    if (!layers.count(dep))
      throw std::runtime_error("layers block line " + std::to_string(n) + ": " + dep + " is not a listed module");
  return layers;
}

inline std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) throw std::runtime_error("cannot read " + p.string());
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The module a file belongs to, from its path relative to the tree's root:
/// include/handsight/<m>/..., src/<m>/... -> m; reference/..., bench/..., tests/... -> that
/// folder's name; nullopt for anything else.
inline std::optional<std::string> module_of(const fs::path& relative) {
  std::vector<std::string> parts;
  for (const auto& p : relative) parts.push_back(p.string());
  if (parts.size() >= 4 && parts[0] == "include" && parts[1] == "handsight") return parts[2];
  if (parts.size() >= 3 && parts[0] == "src") return parts[1];
  if (parts.size() >= 2 && (parts[0] == "reference" || parts[0] == "bench" || parts[0] == "tests")) return parts[0];
  return std::nullopt;
}

/// The module an include names, the way the compiler finds it: "handsight/<m>/..." is
/// module m; another quoted name is looked up beside the including file, then under
/// include/ and reference/ (the include folders). nullopt: not ours (system, third party).
inline std::optional<std::string> included_module(const fs::path& root, const fs::path& file_relative,
                                                  const std::string& name, bool quoted) {
  const fs::path named(name);
  std::vector<std::string> parts;
  for (const auto& p : named) parts.push_back(p.string());
  if (parts.size() >= 3 && parts[0] == "handsight") return parts[1];
  if (!quoted) return std::nullopt;
  for (const fs::path& dir : {file_relative.parent_path(), fs::path("include"), fs::path("reference")}) {
    const fs::path candidate = (dir / named).lexically_normal();
    if (!candidate.empty() && *candidate.begin() != ".." && fs::is_regular_file(root / candidate))
      return module_of(candidate);
  }
  return std::nullopt;
}

struct Include {
  fs::path file;  ///< relative to the root
  int line = 0;
  std::string text;  ///< as written: "handsight/io/sink.hpp" or <handsight/...>
  std::string from, to;
};

/// Every include of one of our modules in the files of include/handsight/, src/ and
/// reference/ (C++ sources and headers), sorted by file and line.
inline std::vector<Include> scan_includes(const fs::path& root) {
  static const std::regex include_line(R"(^\s*#\s*include\s*(["<])([^">]+)[">])");
  static const std::set<std::string> extensions = {".hpp", ".h", ".hh", ".hxx", ".ipp", ".inl", ".cpp", ".cc", ".cxx"};
  std::vector<Include> found;
  for (const char* top : {"include/handsight", "src", "reference"}) {
    if (!fs::is_directory(root / top)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(root / top)) {
      if (!entry.is_regular_file() || !extensions.count(entry.path().extension().string())) continue;
      const fs::path relative = entry.path().lexically_relative(root);
      const auto from = module_of(relative);
      if (!from) continue;
      std::istringstream in(read_text(entry.path()));
      std::string line;
      std::smatch m;
      for (int number = 1; std::getline(in, line); ++number) {
        if (!std::regex_search(line, m, include_line)) continue;
        const bool quoted = m[1] == "\"";
        const auto to = included_module(root, relative, m[2], quoted);
        if (to)
          found.push_back({relative, number, quoted ? "\"" + m[2].str() + "\"" : "<" + m[2].str() + ">", *from, *to});
      }
    }
  }
  std::sort(found.begin(), found.end(),
            [](const Include& a, const Include& b) { return a.file != b.file ? a.file < b.file : a.line < b.line; });
  return found;
}

/// The module folders present in include/handsight/ and src/ (and reference/).
inline std::map<std::string, fs::path> module_folders(const fs::path& root) {
  std::map<std::string, fs::path> folders;
  for (const char* top : {"include/handsight", "src"}) {
    if (!fs::is_directory(root / top)) continue;
    for (const auto& entry : fs::directory_iterator(root / top))
      if (entry.is_directory())
        folders.emplace(entry.path().filename().string(), fs::path(top) / entry.path().filename());
  }
  if (fs::is_directory(root / "reference")) folders.emplace("reference", "reference");
  return folders;
}

/// One line per breach of the rule: a module folder the layers block does not list, then
/// "file:line: module X may not include module Y (#include ...)" in file and line order.
inline std::vector<std::string> check_tree(const fs::path& root, const Layers& layers) {
  std::vector<std::string> violations;
  for (const auto& [module, folder] : module_folders(root))
    if (!layers.count(module))
      violations.push_back(folder.generic_string() + ": module " + module +
                           " is not in the layers block of docs/architecture.md");
  for (const Include& inc : scan_includes(root)) {
    if (inc.from == inc.to) continue;
    const auto rule = layers.find(inc.from);
    if (rule == layers.end()) continue;  // reported above
    if (rule->second.count("*") || rule->second.count(inc.to)) continue;
    violations.push_back(inc.file.generic_string() + ":" + std::to_string(inc.line) + ": module " + inc.from +
                         " may not include module " + inc.to + " (#include " + inc.text + ")");
  }
  return violations;
}

}  // namespace include_rule
