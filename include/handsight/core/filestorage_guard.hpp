#pragma once
// A guard in front of OpenCV's FileStorage parser for files and text Handsight did not write
// (calibrations, palettes, configs, skin tables, pose libraries, board models).
//
// OpenCV 4.6's YAML parser spins for ever on some malformed documents (found by fuzzing; the
// inputs are in fuzz/known-hangs/, the smallest "%YAML:1.0\n r:x\n---\n -1"). Those found so far
// have a document marker other than OpenCV's own header: "---" or "..." after content, or "---"
// with text after it, or start the top level indented and later have a line indented less
// ("%YAML:1.0\n o:d\n!r\n-"). Handsight's files hold one document after at most one "---"
// alone, top-level keys at column 0, so any other marker and an indented first entry are
// refused before OpenCV sees the text. (Pre-parsing with yaml-cpp was tried: it
// refused more of the fuzzers' inputs, but yaml-cpp 0.7 hangs itself on 5 bytes, "!,\xb0\x7f".)
// Its XML parser reads through a null pointer on unfinished markup ("<?xmlM\ns="), so XML
// must have every tag, declaration and comment closed, with quoted attribute values.
// Everything OpenCV's writer produces passes, in YAML and in XML (tested).
#include <cstdint>
#include <string>

#include <opencv2/core/persistence.hpp>

namespace handsight {

/// XML (first non-blank character '<'): every '<' must open markup closed before the next one,
/// with quoted, closed attribute values (OpenCV's XML parser read through a null pointer on
/// "<?xmlM\ns=", fuzz board_models). JSON ('{') passes unchecked.
/// YAML: throws InputError naming `what`, the line and the reason when `text` has a line starting with "---" or
/// "..." other than one "---" alone before any content (blank lines, comments and
/// %-directives are not content), or when its first content line is indented; and any text
/// holding a control character other than tab, LF and CR (a NUL hung OpenCV's parser).
void check_filestorage_text(const std::string& text, const std::string& what);

/// check_filestorage_text on the file at `path` (read whole). Throws InputError when the file
/// cannot be read. A JSON file (first non-blank character '{') passes unchecked.
void check_filestorage_file(const std::string& path, const std::string& what);

/// The top-level node a reader needs.
enum class FileStorageRoot {
  Map,  ///< a map of keys (fs["key"] asserts on any other root: fuzz calibration crash-84f1b8f7)
  Any,
};

/// check_filestorage_text, then a cv::FileStorage over `text` in memory (YAML, XML or JSON by its
/// first character). Throws InputError naming `what` when the text does not open, when
/// OpenCV's parser throws (cv::Exception, and the std::exceptions it lets out on some
/// malformed input, e.g. std::length_error: fuzz palette), or when a Map root is not a map.
cv::FileStorage open_filestorage_text(const std::string& text, const std::string& what,
                                      FileStorageRoot root = FileStorageRoot::Map);

/// The same for the file at `path` (a missing one, one that cannot be read, and a gzip file
/// are handled as check_filestorage_file does); errors name `what` and the path. The file is
/// read once: the text checked is the text OpenCV parses, from memory.
cv::FileStorage open_filestorage_file(const std::string& path, const std::string& what,
                                      FileStorageRoot root = FileStorageRoot::Map);

/// Reads an !!opencv-matrix node into `m`, refusing one that declares more than `max_total`
/// elements, or rows and cols that are not integers, before OpenCV allocates it: a 1 KB file
/// declaring rows: 99999999 made cv::read allocate and fill gigabytes (fuzz screen_files
/// timeout-5114095b; a skin table's `rows: ---2` asked for 17 GB, board_models oom-62722d0a).
/// Throws InputError naming `where`.
void read_small_matrix(const cv::FileNode& n, cv::Mat& m, int64_t max_total, const std::string& where);

}  // namespace handsight
