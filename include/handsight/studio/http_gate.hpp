#pragma once
// The studio's decision on one HTTP request, apart from any socket (server.cpp calls it on
// every request it reads; tests and fuzz/studio_http.cpp call it on bytes): the token, the
// Host check, the WebSocket endpoint and Origin, the methods, and the static file lookup, in
// that order (the rules are listed in server.hpp).
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <boost/beast/http.hpp>

#include "handsight/studio/server.hpp"

namespace handsight::studio {

struct HttpVerdict {
  enum class Action { Refuse, Upgrade, Serve };
  Action action = Action::Refuse;
  int status = 400;         ///< the refusal's HTTP status (Refuse)
  std::string why;          ///< the refusal's reason, for the body
  bool keep_alive = false;  ///< keep the connection after the answer
  std::filesystem::path file;  ///< Serve: the file under the web root
  bool set_token_cookie = false;  ///< Serve: give the token back as a cookie
};

/// `allowed_hosts`: the Host values accepted without a token (HOST:PORT of this server).
HttpVerdict judge_request(const ServerOptions& options, const std::vector<std::string>& allowed_hosts,
                          const boost::beast::http::request<boost::beast::http::string_body>& req);

/// Parses `bytes` as one request with the options' size limits (431 / 413 / 400 for what does
/// not parse), then judge_request. Never throws.
HttpVerdict judge_request_bytes(const ServerOptions& options, const std::vector<std::string>& allowed_hosts,
                                std::string_view bytes);

/// The cookie that carries the studio's token.
inline constexpr char kTokenCookie[] = "handsight_token";

}  // namespace handsight::studio
