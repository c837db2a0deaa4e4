#pragma once
// A guard in front of OpenCV's FileStorage parser for files and text Handsight did not write
// (calibrations, palettes, configs, skin tables, pose libraries, board models).
//
// OpenCV 4.6's YAML parser spins for ever on some malformed documents (found by fuzzing; the
// inputs are in fuzz/known-hangs/, the smallest "%YAML:1.0\n r:x\n---\n -1"). Those found so far
// have a document marker other than OpenCV's own header: "---" or "..." after content, or "---"
// with text after it. Handsight's files hold one document after at most one "---" alone, so any
// other marker is refused before OpenCV sees the text. (Pre-parsing with yaml-cpp was tried: it
// refused more of the fuzzers' inputs, but yaml-cpp 0.7 hangs itself on 5 bytes, "!,\xb0\x7f".)
// Everything OpenCV's writer produces passes (tested).
#include <string>

namespace handsight {

/// Throws InputError naming `what`, the line and the reason when `text` (YAML; XML and JSON,
/// first non-blank character '<' or '{', pass unchecked) has a line starting with "---" or
/// "..." other than one "---" alone before any content (blank lines, comments and
/// %-directives are not content).
void check_filestorage_text(const std::string& text, const std::string& what);

/// check_filestorage_text on the file at `path` (read whole). Throws InputError when the file
/// cannot be read. Only YAML is checked: an XML or JSON file (first non-blank character '<' or
/// '{') passes.
void check_filestorage_file(const std::string& path, const std::string& what);

}  // namespace handsight
