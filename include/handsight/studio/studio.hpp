#pragma once
// `handsight studio`: the server (server.hpp), one running app (pipeline_host.hpp) and the
// WebSocket protocol between them (docs/studio.md):
//   server -> page: binary messages = the newest frame as JPEG (overlays drawn in); text
//     messages = JSON {"type": "events"|"stats"|"status"|"reply"|"hello", ...}
//   page -> server: JSON commands {"cmd": NAME, "id": ANY, ...}; each gets one
//     {"type":"reply","cmd":NAME,"id":ANY,"ok":true|false,...} — malformed ones too.
// Commands run one at a time on the studio's command thread, never on the server's I/O
// threads, so a slow one (switching a camera) stalls neither the pipeline nor other pages.
// The one exception is cancel_calibration, which only sets a flag: it is answered at once, so
// it can stop the calibration the command thread is busy with.
#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "handsight/studio/pipeline_host.hpp"
#include "handsight/studio/server.hpp"

namespace handsight::studio {

class StudioTools;

struct StudioOptions {
  ServerOptions server;
  RunChoice run;                 ///< the app to start with
  std::filesystem::path out_dir;  ///< saved settings, palettes, libraries, captures go here
  int jpeg_quality = 80;
  size_t max_queued_commands = 64;  ///< more waiting = answered "busy" at once
};

class Studio final : public WebSocketHandler {
 public:
  /// Starts the app and the server. Throws what they throw (bad app/source/options, port).
  explicit Studio(StudioOptions options);
  ~Studio() override;
  uint16_t port() const { return server_->port(); }
  const StudioOptions& options() const { return opt_; }
  /// Stops the server, the encoder, the command thread and the app.
  void stop();

  /// One command (a JSON text) -> its reply object. What the WebSocket commands run; public
  /// for tests. Never throws.
  nlohmann::json execute(const std::string& text);
  /// How many frames the pipeline has published so far (tests: it never waits for a page).
  uint64_t latest_frame_seq() const { return host_->frames().latest().seq; }

  void on_open(const std::shared_ptr<Peer>& peer) override;
  void on_text(const std::shared_ptr<Peer>& peer, const std::string& text) override;

 private:
  using Command = std::function<nlohmann::json(const nlohmann::json&)>;
  void add_commands();
  void encode_loop();
  void command_loop();
  nlohmann::json hello() const;
  nlohmann::json options_json() const;
  void publish(const nlohmann::json& message);

  StudioOptions opt_;
  std::map<std::string, Command> commands_;
  std::unique_ptr<StudioTools> tools_;
  std::unique_ptr<PipelineHost> host_;
  std::unique_ptr<Server> server_;
  std::atomic<bool> stopping_{false};
  std::thread encoder_, worker_;
  std::mutex queue_m_;
  std::condition_variable queue_cv_;
  std::deque<std::function<void()>> queue_;
  mutable std::mutex status_m_;
  nlohmann::json status_ = nlohmann::json::object();
  std::atomic<bool> calibration_cancel_{false};  ///< set by cancel_calibration, read by the run
  std::mutex calibration_m_;
  std::string calibrating_;  ///< "screen" / "corners" while one runs; guarded by calibration_m_
};

}  // namespace handsight::studio
