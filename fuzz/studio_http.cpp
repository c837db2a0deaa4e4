// The studio's HTTP request handling (studio/http_gate.hpp) on raw bytes, as a client sends
// them: parsing with the size limits, token, Host, Origin, methods and the static file lookup
// under the real page folder. Two servers' rules: loopback without a token, and a token.
#include "fuzz_util.hpp"
#include "handsight/studio/http_gate.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsight::studio;
  static const std::vector<std::string> hosts = {"127.0.0.1:8080", "localhost:8080", "[::1]:8080"};
  static ServerOptions open = [] {
    ServerOptions o;
    o.web_root = std::filesystem::path(HANDSIGHT_FUZZ_SOURCE_DIR) / "studio" / "web";
    return o;
  }();
  static ServerOptions guarded = [] {
    ServerOptions o = open;
    o.address = "0.0.0.0";
    o.token = "s3cret";
    return o;
  }();
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  judge_request_bytes(open, hosts, bytes);
  const HttpVerdict v = judge_request_bytes(guarded, hosts, bytes);
  // Only the token opens the guarded server: a verdict other than a refusal needs it in the bytes.
  if (v.action != HttpVerdict::Action::Refuse && bytes.find("s3cret") == std::string_view::npos &&
      bytes.find('%') == std::string_view::npos)
    __builtin_trap();
  return 0;
}
