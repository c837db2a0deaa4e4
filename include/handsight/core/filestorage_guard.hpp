#pragma once
// A guard in front of OpenCV's FileStorage parser for files and text Handsight did not write
// (calibrations, palettes, configs, skin tables, pose libraries, board models).
//
// OpenCV 4.6's YAML parser spins for ever on a document marker ("---" or "...") that comes
// after content when the next line is indented (found by fuzzing; minimal input
// fuzz/known-hangs/opencv46-yaml-minimal.yaml: "%YAML:1.0\n r:x\n---\n -1"). Handsight's files
// hold one document, with at most one "---" before any content, so such a marker is refused
// before OpenCV sees the text.
#include <string>

namespace handsight {

/// Throws InputError naming `what` and the line when `text` has a line starting with "---" or
/// "..." (alone or followed by a space or tab) after a line of content (anything but blank
/// lines, comments and %-directives).
void check_filestorage_text(const std::string& text, const std::string& what);

/// check_filestorage_text on the file at `path` (read whole). Throws InputError when the file
/// cannot be read. Only YAML is checked: an XML or JSON file (first non-blank character '<' or
/// '{') passes.
void check_filestorage_file(const std::string& path, const std::string& what);

}  // namespace handsight
