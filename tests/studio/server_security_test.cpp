// The studio's server over real sockets: every attack is refused and the server goes on serving.
// A studio runs the view app on sim:testpattern; each test checks `GET /` still answers 200.
#include <fstream>
#include <thread>
#include <utility>  // before Asio: its awaitable.hpp uses std::exchange without including it

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "handsight/core/error.hpp"
#include "handsight/geometry/calibration.hpp"
#include "handsight/studio/studio.hpp"
#include "temp_dir.hpp"

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace fs = std::filesystem;
using tcp = asio::ip::tcp;
using namespace handsight::studio;

namespace {
fs::path make_web_root(const std::string& name) {
  const fs::path root = handsight::testing::temp_dir(name);
  fs::remove_all(root);
  fs::create_directories(root / "web");
  std::ofstream(root / "web" / "index.html") << "<html><body>studio</body></html>";
  std::ofstream(root / "secret.txt") << "secret";
  fs::create_symlink(root, root / "web" / "out");
  return root;
}

std::unique_ptr<Studio> start_studio(const fs::path& root, const std::string& address = "127.0.0.1",
                                     const std::string& token = "") {
  StudioOptions o;
  o.server.address = address;
  o.server.port = 0;
  o.server.token = token;
  o.server.web_root = root / "web";
  o.run.app = "view";
  o.run.source = "sim:testpattern?frames=-1&width=160&height=120";
  o.out_dir = root / "out";
  return std::make_unique<Studio>(std::move(o));
}

/// Sends raw bytes, returns the status code of the answer (0 when the connection closed first).
int raw_request(uint16_t port, const std::string& bytes) {
  asio::io_context ioc;
  tcp::socket s(ioc);
  s.connect({asio::ip::make_address("127.0.0.1"), port});
  boost::system::error_code ec;
  asio::write(s, asio::buffer(bytes), ec);  // the server may close before it has read everything
  beast::flat_buffer buf;
  http::response<http::string_body> res;
  http::read(s, buf, res, ec);
  return ec ? 0 : res.result_int();
}

int get(uint16_t port, const std::string& target, const std::string& extra_headers = "") {
  return raw_request(port, "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) + "\r\n" +
                               extra_headers + "Connection: close\r\n\r\n");
}

struct WsClient {
  asio::io_context ioc;
  websocket::stream<tcp::socket> ws{ioc};
  /// Throws on a refused handshake.
  WsClient(uint16_t port, const std::string& origin, const std::string& target = "/ws") {
    ws.next_layer().connect({asio::ip::make_address("127.0.0.1"), port});
    ws.set_option(websocket::stream_base::decorator([origin](websocket::request_type& req) {
      if (!origin.empty()) req.set(http::field::origin, origin);
    }));
    ws.handshake("127.0.0.1:" + std::to_string(port), target);
  }
  /// The next text message that is JSON of `type` (frames and other messages are skipped).
  nlohmann::json next(const std::string& type) {
    for (int i = 0; i < 200; ++i) {
      beast::flat_buffer b;
      ws.read(b);
      if (!ws.got_text()) continue;
      auto j = nlohmann::json::parse(beast::buffers_to_string(b.data()));
      if (j.value("type", "") == type) return j;
    }
    throw std::runtime_error("no " + type + " message");
  }
  void send(const std::string& text) {
    ws.text(true);
    ws.write(asio::buffer(text));
  }
};

class StudioServer : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = make_web_root("studio_server");
    studio_ = start_studio(root_);
    port_ = studio_->port();
  }
  void TearDown() override {
    EXPECT_EQ(get(port_, "/"), 200) << "the server stopped serving";
    studio_->stop();
  }
  std::string own_origin() const { return "http://127.0.0.1:" + std::to_string(port_); }
  fs::path root_;
  std::unique_ptr<Studio> studio_;
  uint16_t port_ = 0;
};
}  // namespace

TEST_F(StudioServer, ServesTheIndex) { EXPECT_EQ(get(port_, "/"), 200); }

TEST_F(StudioServer, RefusesPlainTraversal) {
  EXPECT_EQ(get(port_, "/../secret.txt"), 400);
  EXPECT_EQ(get(port_, "/../../../../etc/passwd"), 400);
}

TEST_F(StudioServer, RefusesEncodedTraversal) {
  EXPECT_EQ(get(port_, "/%2e%2e/secret.txt"), 400);
  EXPECT_EQ(get(port_, "/%2e%2e%2f%2e%2e%2fetc%2fpasswd"), 400);
}

TEST_F(StudioServer, RefusesDoubleEncodedTraversal) { EXPECT_EQ(get(port_, "/%252e%252e/secret.txt"), 400); }

TEST_F(StudioServer, RefusesSymlinkOut) { EXPECT_EQ(get(port_, "/out/secret.txt"), 403); }

TEST_F(StudioServer, RefusesOversizedHeader) {
  const int code = get(port_, "/", "X-Big: " + std::string(100000, 'b') + "\r\n");
  EXPECT_TRUE(code == 431 || code == 0) << code;
}

TEST_F(StudioServer, RefusesOversizedBody) {
  const std::string body(1 << 20, 'x');
  const int code = raw_request(port_, "POST / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port_) +
                                          "\r\nContent-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body);
  EXPECT_TRUE(code == 413 || code == 0) << code;
}

TEST_F(StudioServer, RefusesPost) {
  EXPECT_EQ(raw_request(port_, "POST / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port_) +
                                   "\r\nContent-Length: 2\r\nConnection: close\r\n\r\n{}"),
            405);
}

TEST_F(StudioServer, RefusesForeignHost) {
  // DNS rebinding: a page from elsewhere reaches 127.0.0.1 but names its own host.
  EXPECT_EQ(raw_request(port_, "GET / HTTP/1.1\r\nHost: evil.example\r\nConnection: close\r\n\r\n"), 403);
}

TEST_F(StudioServer, RefusesGarbage) {
  // A TLS ClientHello's first bytes (with a NUL) and junk: the length is the literal's, not
  // counted by hand (18 read one byte past it: ASan in check-sanitize).
  static const char garbage[] = "\x16\x03\x01\x02\x00garbage\r\n\r\n";
  EXPECT_EQ(raw_request(port_, std::string(garbage, sizeof garbage - 1)), 0);
}

TEST_F(StudioServer, RefusesUpgradeFromAnotherOrigin) {
  EXPECT_THROW(WsClient(port_, "http://evil.example"), boost::system::system_error);
  EXPECT_THROW(WsClient(port_, "http://127.0.0.1:1"), boost::system::system_error);
  WsClient own(port_, own_origin());
  EXPECT_EQ(own.next("hello")["app"], "view");
}

TEST_F(StudioServer, SendsFramesAsJpeg) {
  WsClient c(port_, own_origin());
  for (int i = 0; i < 100; ++i) {
    beast::flat_buffer b;
    c.ws.read(b);
    if (c.ws.got_text()) continue;
    const std::string jpeg = beast::buffers_to_string(b.data());
    ASSERT_GE(jpeg.size(), 4u);
    EXPECT_EQ(static_cast<unsigned char>(jpeg[0]), 0xFF);
    EXPECT_EQ(static_cast<unsigned char>(jpeg[1]), 0xD8);
    return;
  }
  FAIL() << "no frame";
}

TEST_F(StudioServer, AnswersMalformedJsonWithAnErrorFrame) {
  WsClient c(port_, own_origin());
  c.next("hello");
  for (const std::string bad : {"{not json", "[1,2,3]", "42", R"({"cmd":"no_such_command","id":7})", R"({"id":1})",
                                R"({"cmd":"set","values":"min_colors"})", R"({"cmd":"palette_sample","box":[1]})"}) {
    c.send(bad);
    const auto r = c.next("reply");
    EXPECT_FALSE(r["ok"].get<bool>()) << bad;
    EXPECT_FALSE(r.value("error", "").empty()) << bad;
  }
  c.send(R"({"cmd":"hello","id":"x"})");
  const auto r = c.next("reply");
  EXPECT_TRUE(r["ok"].get<bool>());
  EXPECT_EQ(r["id"], "x");
}

TEST_F(StudioServer, ClosesOnHugeMessageAndServesTheNextClient) {
  {
    WsClient c(port_, own_origin());
    c.next("hello");
    const std::string huge = "{\"cmd\":\"hello\",\"pad\":\"" + std::string(2 << 20, 'x') + "\"}";
    boost::system::error_code ec;
    c.ws.text(true);
    c.ws.write(asio::buffer(huge), ec);
    beast::flat_buffer b;
    for (int i = 0; i < 500 && !ec; ++i) c.ws.read(b, ec), b.consume(b.size());
    EXPECT_TRUE(ec) << "the connection stayed open after a 2 MiB message";
  }
  WsClient next(port_, own_origin());
  EXPECT_EQ(next.next("hello")["app"], "view");
}

TEST_F(StudioServer, ASlowBrowserLosesFramesNotThePipeline) {
  // A client that never reads: its socket fills, its frames are replaced, the pipeline goes on.
  studio_->execute(R"({"cmd":"switch","source":"sim:testpattern?frames=-1&width=640&height=480"})");
  WsClient stalled(port_, own_origin());
  const uint64_t before = studio_->latest_frame_seq();
  std::this_thread::sleep_for(std::chrono::seconds(3));
  EXPECT_GT(studio_->latest_frame_seq(), before + 20) << "the pipeline waited for the stalled client";
  WsClient reading(port_, own_origin());
  for (int i = 0; i < 100; ++i) {
    beast::flat_buffer b;
    reading.ws.read(b);
    if (!reading.ws.got_text()) return SUCCEED();
  }
  FAIL() << "the reading client got no frame";
}

TEST_F(StudioServer, RefusesAnUnknownOptionAndKeepsRunning) {
  const auto r = studio_->execute(R"({"cmd":"set","values":{"no_such_key":5}})");
  EXPECT_FALSE(r["ok"].get<bool>());
  const auto h = studio_->execute(R"({"cmd":"hello"})");
  EXPECT_EQ(h["app"], "view");
}

TEST(StudioToken, NonLoopbackListenerNeedsAToken) {
  const fs::path root = make_web_root("studio_token_missing");
  EXPECT_THROW(start_studio(root, "0.0.0.0", ""), handsight::InputError);
  // It travels in URLs, headers and a cookie: no character that needs escaping there.
  EXPECT_THROW(start_studio(root, "0.0.0.0", "a;b"), handsight::InputError);
  EXPECT_THROW(start_studio(root, "0.0.0.0", "a b"), handsight::InputError);
}

TEST(StudioToken, EveryRequestMustCarryIt) {
  const fs::path root = make_web_root("studio_token");
  // Listening on every address, reached here through loopback only.
  auto studio = start_studio(root, "0.0.0.0", "s3cret-token");
  const uint16_t port = studio->port();
  EXPECT_EQ(get(port, "/"), 401);
  EXPECT_EQ(get(port, "/?token=wrong"), 401);
  EXPECT_EQ(get(port, "/?token=s3cret-toke"), 401);
  EXPECT_EQ(get(port, "/?token=s3cret-token"), 200);
  EXPECT_EQ(get(port, "/", "Authorization: Bearer s3cret-token\r\n"), 200);
  EXPECT_EQ(get(port, "/", "Cookie: handsight_token=s3cret-token\r\n"), 200);
  EXPECT_THROW(WsClient(port, ""), boost::system::system_error);
  EXPECT_THROW(WsClient(port, "", "/ws?token=wrong"), boost::system::system_error);
  WsClient ok(port, "", "/ws?token=s3cret-token");
  EXPECT_EQ(ok.next("hello")["app"], "view");
  EXPECT_EQ(get(port, "/"), 401);  // still refused without it
  studio->stop();
}

TEST_F(StudioServer, CalibratesTheBoardCornersOnItsSimulator) {
  // The page's command: the same run as `handsight calibrate corners`, progress per corner
  // broadcast, the file under --out; the running app goes on.
  WsClient watcher(port_, own_origin());
  watcher.next("hello");
  const auto r = studio_->execute(R"({"cmd":"calibrate_corners","source":"sim:board","name":"my corners"})");
  ASSERT_TRUE(r["ok"].get<bool>()) << r.dump();
  EXPECT_EQ(r["path"], (root_ / "out" / "my_corners.yml").string());
  EXPECT_TRUE(fs::exists(r["path"].get<std::string>()));
  EXPECT_LT(r["residual_px"].get<double>(), 0.5);
  EXPECT_EQ(r["marks"].size(), 4u);
  for (int k = 0; k < 4; ++k) {
    const auto p = watcher.next("calibration");
    EXPECT_EQ(p["kind"], "corners");
    EXPECT_EQ(p["corner"], k);
    EXPECT_TRUE(p["marked"].get<bool>());
  }
  EXPECT_EQ(studio_->execute(R"({"cmd":"hello"})")["app"], "view");
}

TEST_F(StudioServer, RefusesCalibrationsOnTheWrongSource) {
  // sim:testpattern shows no board and no circles: clear errors, nothing written.
  auto r = studio_->execute(R"({"cmd":"calibrate_screen","source":"sim:desk","name":"s"})");
  EXPECT_FALSE(r["ok"].get<bool>());
  EXPECT_NE(r["error"].get<std::string>().find("circles=1"), std::string::npos) << r.dump();
  r = studio_->execute(R"({"cmd":"calibrate_screen","name":"s"})");  // the running sim:testpattern
  EXPECT_FALSE(r["ok"].get<bool>());
  r = studio_->execute(R"({"cmd":"calibrate_corners","source":"sim:testpattern?frames=2","mode":"laser"})");
  EXPECT_FALSE(r["ok"].get<bool>());
  r = studio_->execute(R"({"cmd":"calibrate_corners","source":"sim:board","name":"../x"})");
  EXPECT_TRUE(r["ok"].get<bool>()) << r.dump();
  EXPECT_EQ(r["path"], (root_ / "out" / "x.yml").string());
  EXPECT_FALSE(fs::exists(root_ / "out" / "s.yml"));
}

TEST(StudioDisparity, SavesTheTunedMatcherIntoTheRigFile) {
  // The stereo page's Save: the settings land in the stereo calibration's "disparity" map,
  // which read_stereo_calibration (what the stereo code loads) reads back.
  const fs::path root = make_web_root("studio_disparity");
  StudioOptions o;
  o.server.port = 0;
  o.server.web_root = root / "web";
  o.run.app = "view";
  o.run.source = "sim:mocap?frames=-1";
  o.out_dir = root / "out";
  Studio studio(std::move(o));
  auto r = studio.execute(
      R"({"cmd":"disparity_save","params":{"algorithm":"bm","num_disparities":64,"block_size":9},"name":"rig"})");
  ASSERT_TRUE(r["ok"].get<bool>()) << r.dump();
  const std::string path = (root / "out" / "rig.yml").string();
  EXPECT_EQ(r["path"], path);
  auto c = handsight::geometry::read_stereo_calibration(path);
  EXPECT_EQ(c.disparity.algorithm, "bm");
  EXPECT_EQ(c.disparity.num_disparities, 64);
  EXPECT_EQ(c.disparity.block_size, 9);
  EXPECT_GT(c.rig.baseline(), 0);
  // Saving again updates the same file (its rig kept); a bad value changes nothing.
  r = studio.execute(R"({"cmd":"disparity_save","params":{"num_disparities":96},"name":"rig"})");
  ASSERT_TRUE(r["ok"].get<bool>()) << r.dump();
  EXPECT_EQ(handsight::geometry::read_stereo_calibration(path).disparity.num_disparities, 96);
  r = studio.execute(R"({"cmd":"disparity_save","params":{"num_disparities":100},"name":"rig"})");
  EXPECT_FALSE(r["ok"].get<bool>());
  r = studio.execute(R"({"cmd":"disparity_save","params":{"no_such_key":1},"name":"rig"})");
  EXPECT_FALSE(r["ok"].get<bool>());
  r = studio.execute(R"({"cmd":"disparity_save","name":"rig"})");
  EXPECT_FALSE(r["ok"].get<bool>());
  EXPECT_EQ(handsight::geometry::read_stereo_calibration(path).disparity.num_disparities, 96);
  studio.stop();
}

TEST_F(StudioServer, RefusesToSaveTheMatcherWithoutAStereoRig) {
  const auto r = studio_->execute(R"({"cmd":"disparity_save","params":{"num_disparities":64}})");
  EXPECT_FALSE(r["ok"].get<bool>());
  EXPECT_FALSE(fs::exists(root_ / "out" / "stereo.yml"));
}
