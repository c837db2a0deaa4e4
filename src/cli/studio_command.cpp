// handsight studio [--port 8080] [--source SRC] [--app APP] [--listen ADDR --token T]: the
// local web studio (src/studio/, docs/studio.md).
#include <csignal>
#include <cstdio>
#include <thread>

#include "cli.hpp"
#include "handsight/apps/registry.hpp"
#include "handsight/core/error.hpp"
#include "handsight/studio/static_files.hpp"
#include "handsight/studio/studio.hpp"

namespace handsight::cli {

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

void register_studio_command(Cli& cli) {
  struct Args {
    int port = 8080;
    std::string listen = "127.0.0.1";
    std::string token;
    std::string app = "glove";
    std::string source;
    std::string config;
    std::vector<std::string> set;
    std::string calibration;
    std::string out = "studio-out";
    std::string web;
  };
  auto a = std::make_shared<Args>();
  auto* c = cli.studio;
  c->description(
      "the local web studio: live view, settings, calibration and every app's page in the browser "
      "(open http://127.0.0.1:PORT/)");
  c->add_option("--port,-p", a->port, "TCP port (0 = any free port)")->capture_default_str()->check(CLI::Range(0, 65535));
  c->add_option("--app", a->app, "the app to start with (switch on the Live page)")->capture_default_str();
  c->add_option("--source,-s", a->source, "its source (default: the app's simulator scene)");
  c->add_option("--listen", a->listen,
                "address to listen on; anything but loopback needs --token (and every request must carry it)")
      ->capture_default_str();
  c->add_option("--token", a->token, "secret every request must carry (?token=T, Authorization: Bearer T)");
  c->add_option("--config,-c", a->config, "app config file (OpenCV FileStorage YAML)");
  c->add_option("--set", a->set, "override a config key: --set KEY=VALUE (repeatable)");
  c->add_option("--calibration", a->calibration, "camera or stereo calibration for the source");
  c->add_option("--out,-o", a->out, "folder for what the studio saves (settings, palettes, libraries, captures)")
      ->capture_default_str();
  c->add_option("--web", a->web, "page folder (default: the one installed beside the program)");
  c->callback([a] {
    studio::StudioOptions o;
    o.server.address = a->listen;
    o.server.port = static_cast<uint16_t>(a->port);
    o.server.token = a->token;
    o.server.web_root = a->web.empty() ? studio::find_web_root() : std::filesystem::path(a->web);
    o.run.app = a->app;
    o.run.source = a->source;
    o.run.config_file = a->config;
    o.run.calibration = a->calibration;
    for (const auto& kv : a->set) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) throw InputError("--set needs KEY=VALUE, got '" + kv + "'");
      o.run.overrides[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    o.out_dir = a->out;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    studio::Studio s(std::move(o));
    const std::string host = studio::is_loopback_address(a->listen) ? "127.0.0.1" : a->listen;
    std::fprintf(stderr, "handsight studio: http://%s:%u/%s  (pages: %s; saves to %s; Ctrl-C stops)\n", host.c_str(),
                 static_cast<unsigned>(s.port()), a->token.empty() ? "" : "?token=...",
                 s.options().server.web_root.string().c_str(), a->out.c_str());
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::fprintf(stderr, "handsight studio: stopping\n");
    s.stop();
  });
}

}  // namespace handsight::cli
