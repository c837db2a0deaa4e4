// The FileStorage guard: the inputs that hang OpenCV 4.6's YAML parser are refused, the files
// Handsight writes (OpenCV's own writer is the oracle) pass.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "expect_input_error.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/filestorage_guard.hpp"
#include "source_dir.hpp"
#include "temp_dir.hpp"

using namespace handsight;

namespace {

// What OpenCV's own writer makes, in the format `ext` names (".yml", ".xml"), of a matrix, a
// list, a list of maps, an empty string and the given awkward strings.
std::string written_by_opencv(const char* ext, const std::vector<std::pair<const char*, const char*>>& strings) {
  cv::FileStorage w(ext, cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  w << "camera_matrix" << cv::Mat::eye(3, 3, CV_64F);
  w << "list"
    << "[" << 1 << 2 << "]";
  w << "maps"
    << "["
    << "{"
    << "k" << 1 << "}"
    << "]";
  w << "empty"
    << "";
  for (const auto& [key, value] : strings) w << key << value;
  return w.releaseAndGetString();
}

}  // namespace

TEST(FileStorageGuard, RefusesADocumentMarkerAfterContent) {
  // The minimal hang found by delta-debugging the fuzzer's input (" r:x" indented, which is
  // refused for that first), its variants with the key at column 0, and the shapes of the
  // fuzzers' later hangs: a marker with text after it, two headers.
  for (const char* bad : {"%YAML:1.0\nr:x\n---\n -1", "%YAML:1.0\nr:x\n...\n -1", "%YAML:1.0\nr:x\n--- \n -1",
                          "%YAML:1.0\n---\nr:x\n---\n -1", "%YAML:1.0\r\nr:x\r\n---\r\n -1",
                          "%YAML:1.0\n---\xf6\x92"
                          "a: 40\nha: 1\n",
                          "%YAML:1.0\n---\n---\na: 1\n", "a: 1\n---x\n"}) {
    expect_input_error([&] { check_filestorage_text(bad, "pose library 'x.yml'"); },
                       {"pose library 'x.yml': line ", "the file must hold one document"}, bad);
  }
}

TEST(FileStorageGuard, RefusesAnIndentedFirstEntry) {
  // The second shape of hang (delta-debugged from board_models-timeout-8c339935 and
  // pose_library-timeout-3795e63a): the top level starts indented, a later line is indented less.
  for (const char* bad : {"%YAML:1.\n o:d\n!r\n-", "%YAML:1.0\n o: d\n\"x\"\n-", "%YAML:1.0\n  o: d\n !r\n -",
                          "%YAML:1.0\n---\n   a: 1\n", "# c\n\n\ta: 1\n"}) {
    expect_input_error([&] { check_filestorage_text(bad, "board model 'm.yml'"); },
                       {"board model 'm.yml': line ", "indented"}, bad);
  }
  // Indented lines below a top-level key are what every nested map is.
  EXPECT_NO_THROW(check_filestorage_text("%YAML:1.0\n---\no:\n  p: d\n  q: [1, 2]\nr: 1\n", "x"));
}

TEST(FileStorageGuard, RefusesControlCharacters) {
  // The third shape (fuzz pose_library timeout-90bfbec0): a NUL inside a line; OpenCV reading
  // the file's lines as C strings then never returned. YAML allows no control character but
  // tab, LF and CR, so each other one is refused, in XML and JSON text too.
  using namespace std::string_literals;  // "..."s keeps an embedded NUL
  for (const std::string& bad : {"%YAML:1.0\na: 1\0x\n"s, std::string("a: 1\nb: \x01\n"), std::string("a: \x7f\n"),
                                 std::string("<?xml?>\x1b"), std::string("{\"a\": \"\x08\"}")}) {
    expect_input_error([&] { check_filestorage_text(bad, "pose library 'p.yml'"); }, {"control character"});
  }
  EXPECT_NO_THROW(check_filestorage_text("a: 1\r\n\tb: 2\n", "x"));  // tab, CR, LF pass
}

TEST(FileStorageGuard, PassesWhatOpenCVWritesAndMarkersBeforeContent) {
  const std::string written = written_by_opencv(".yml", {{"name", "a---b"},
                                                         {"back", "back\\slash"},
                                                         {"quote", "quote\"d"},
                                                         {"colon", "colon: x"},
                                                         {"hash", "hash # x"},
                                                         {"dashes", "---"},
                                                         {"utf8", "\xc3\xbcn"}});
  ASSERT_NE(written.find("---"), std::string::npos);  // OpenCV's header marker
  EXPECT_NO_THROW(check_filestorage_text(written, "calibration"));
  EXPECT_NO_THROW(check_filestorage_text("# comment\n%YAML:1.0\n---\na: 1\n", "x"));
  EXPECT_NO_THROW(check_filestorage_text("a: 1\n ---\nb: 2\n", "x"));  // indented: not a marker
  EXPECT_NO_THROW(check_filestorage_text(
      "<?xml version=\"1.0\"?>\n<opencv_storage><a>---</a>\n---\n</opencv_storage>\n", "x"));  // no YAML markers in XML
  EXPECT_NO_THROW(check_filestorage_text("", "x"));
}

TEST(FileStorageGuard, ChecksAFileAndNamesAMissingOne) {
  const auto dir = handsight::testing::temp_dir("filestorage_guard");
  const auto bad = dir / "hang.yml";
  std::ofstream(bad) << "%YAML:1.0\n r:x\n---\n -1";
  EXPECT_THROW(check_filestorage_file(bad.string(), "palette"), InputError);
  expect_input_error([&] { check_filestorage_file((dir / "missing.yml").string(), "palette"); }, {"missing.yml"});
}

TEST(FileStorageGuard, EveryKnownHangIsRefusedByTheReaderThatMetIt) {
  // fuzz/known-hangs/: inputs that made OpenCV 4.6's parser spin. Each must now be a clear
  // error (without the guard this test does not end: ctest's timeout fails it).
  const std::filesystem::path dir = std::filesystem::path(handsight_test_source_dir()) / "fuzz" / "known-hangs";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().extension() != ".yaml") continue;
    ++n;
    EXPECT_THROW(check_filestorage_file(e.path().string(), "known hang"), InputError) << e.path();
  }
  EXPECT_GE(n, 2);
}

TEST(FileStorageGuard, PassesOpenCVsXmlAndRefusesUnfinishedMarkup) {
  const std::string written = written_by_opencv(".xml", {{"name", "a<b>&\"c'"}});
  ASSERT_EQ(written.rfind("<?xml", 0), 0u);
  EXPECT_NO_THROW(check_filestorage_text(written, "calibration"));
  EXPECT_NO_THROW(check_filestorage_text(
      "<!-- note -->\n<opencv_storage><a x = 'y' z=\"w\"/><b><![CDATA[<]]></b></opencv_storage>", "x"));
  // fuzz board_models-crash-93cf5b55: OpenCV's XML parser read through a null pointer on it.
  expect_input_error([] { check_filestorage_text("<?xmlM\ns=", "board model"); },
                     {"board model", "line 2", "not quoted"});
  for (const char* bad : {"<a", "<a b=>", "<a b=\"x>", "<a b>", "<!-- x", "< a>", "<a>\n<![CDATA[x", "<?xml v='1'",
                          "<?xml\r?>\ns=", "<opencv_storage>", "<opencv_storage/><a/>", "</opencv_storage>", "<?xml?>"})
    expect_input_error([&] { check_filestorage_text(bad, "x"); }, {"x: line"}, bad);
}

TEST(FileStorageGuard, OpensTextAndFilesOrSaysWhy) {
  EXPECT_EQ(static_cast<int>(open_filestorage_text("%YAML:1.0\n---\na: 1\n", "x")["a"]), 1);
  EXPECT_EQ(static_cast<int>(open_filestorage_text("{\"a\": 2}", "x")["a"]), 2);
  EXPECT_EQ(static_cast<int>(open_filestorage_text(written_by_opencv(".xml", {}), "x")["list"][1]), 2);
  // A list at the top: fs["key"] would assert, so a reader of keys refuses it; one that takes
  // any root reads it.
  expect_input_error([] { open_filestorage_text("%YAML:1.0\n---\n- 1\n- 2\n", "pose library"); },
                     {"pose library", "expected a map of keys"});
  EXPECT_TRUE(open_filestorage_text("%YAML:1.0\n---\n- 1\n- 2\n", "x", FileStorageRoot::Any).root().isSeq());
  expect_input_error([] { open_filestorage_text("this is { not yaml", "palette"); }, {"palette", "not an OpenCV"});
  expect_input_error([] { open_filestorage_text("%YAML:1.0\n o:d\n!r\n-", "skin"); }, {"skin", "indented"});
  const auto dir = handsight::testing::temp_dir("filestorage_open");
  const auto good = dir / "a.yml";
  std::ofstream(good) << written_by_opencv(".yml", {{"name", "n"}});
  EXPECT_EQ(static_cast<std::string>(open_filestorage_file(good.string(), "calibration")["name"]), "n");
  expect_input_error([&] { open_filestorage_file((dir / "missing.yml").string(), "calibration"); },
                     {"calibration", "missing.yml"});
  std::ofstream(dir / "list.yml") << "%YAML:1.0\n---\n- a\n";
  expect_input_error([&] { open_filestorage_file((dir / "list.yml").string(), "calibration"); },
                     {"calibration '", "list.yml'", "expected a map of keys"});
  std::filesystem::remove_all(dir);
}
