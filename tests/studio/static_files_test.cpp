// resolve_static: what a request target may reach in the asset folder (no sockets).
#include "handsight/studio/static_files.hpp"

#include <fstream>

#include <gtest/gtest.h>

#include "temp_dir.hpp"

namespace fs = std::filesystem;
using handsight::studio::resolve_static;
using R = handsight::studio::StaticLookup::Result;

namespace {
struct Tree {
  fs::path root, web;
  Tree() {
    root = handsight::testing::temp_dir("studio_static");
    fs::remove_all(root);
    web = root / "web";
    fs::create_directories(web / "js");
    std::ofstream(web / "index.html") << "<html>";
    std::ofstream(web / "js" / "a.js") << "x";
    std::ofstream(root / "secret.txt") << "secret";
    fs::create_symlink(root, web / "out");            // a symlink out of the folder
    fs::create_symlink(web / "js" / "a.js", web / "in.js");  // one that stays inside
  }
};
}  // namespace

TEST(StaticFiles, ServesFilesInsideTheFolder) {
  Tree t;
  EXPECT_EQ(resolve_static(t.web, "/").result, R::Found);
  EXPECT_EQ(resolve_static(t.web, "/").file.filename(), "index.html");
  EXPECT_EQ(resolve_static(t.web, "/js/a.js?v=1").result, R::Found);
  EXPECT_EQ(resolve_static(t.web, "/js/%61.js").result, R::Found);  // an encoded plain letter is fine
  EXPECT_EQ(resolve_static(t.web, "/in.js").result, R::Found);
  EXPECT_EQ(resolve_static(t.web, "/nope.html").result, R::NotFound);
  EXPECT_EQ(resolve_static(t.web, "/js").result, R::NotFound);  // a folder is no file
}

TEST(StaticFiles, RefusesPlainTraversal) {
  Tree t;
  EXPECT_EQ(resolve_static(t.web, "/../secret.txt").result, R::BadRequest);
  EXPECT_EQ(resolve_static(t.web, "/js/../../secret.txt").result, R::BadRequest);
  EXPECT_EQ(resolve_static(t.web, "/./index.html").result, R::BadRequest);
  EXPECT_EQ(resolve_static(t.web, "secret.txt").result, R::BadRequest);
}

TEST(StaticFiles, RefusesEncodedTraversal) {
  Tree t;
  EXPECT_EQ(resolve_static(t.web, "/%2e%2e/secret.txt").result, R::BadRequest);
  EXPECT_EQ(resolve_static(t.web, "/%2E%2E%2Fsecret.txt").result, R::BadRequest);
  EXPECT_EQ(resolve_static(t.web, "/..%2fsecret.txt").result, R::BadRequest);
  EXPECT_EQ(resolve_static(t.web, "/..%5csecret.txt").result, R::BadRequest);
  EXPECT_EQ(resolve_static(t.web, "/index.html%00.js").result, R::BadRequest);
  EXPECT_EQ(resolve_static(t.web, "/%zz").result, R::BadRequest);
}

TEST(StaticFiles, RefusesDoubleEncodedTraversal) {
  Tree t;
  EXPECT_EQ(resolve_static(t.web, "/%252e%252e/secret.txt").result, R::BadRequest);
  EXPECT_EQ(resolve_static(t.web, "/%252e%252e%252fsecret.txt").result, R::BadRequest);
}

TEST(StaticFiles, RefusesSymlinksOut) {
  Tree t;
  EXPECT_EQ(resolve_static(t.web, "/out/secret.txt").result, R::Forbidden);
}

TEST(StaticFiles, QueryValuesAreDecoded) {
  EXPECT_EQ(handsight::studio::query_value("/ws?a=1&token=x%20y", "token"), "x y");
  EXPECT_EQ(handsight::studio::query_value("/ws?tokens=1", "token"), "");
  EXPECT_EQ(handsight::studio::query_value("/ws", "token"), "");
}
