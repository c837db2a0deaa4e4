// App option files and --set values (core/config.hpp, core/options.hpp): the input is a
// config file when it starts with '%' (FileStorage YAML), otherwise lines of KEY=VALUE; both
// are read through every app's options table (range checks, unknown keys).
#include <sstream>

#include "fuzz_util.hpp"
#include "handsight/apps/board/board.hpp"
#include "handsight/apps/desk/desk.hpp"
#include "handsight/apps/gestures/gestures.hpp"
#include "handsight/apps/glove/glove.hpp"
#include "handsight/apps/mocap/mocap.hpp"
#include "handsight/apps/registry.hpp"
#include "handsight/core/config.hpp"
#include "handsight/core/options.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace handsight;
  fuzz::expect_clean([&] {
    Config c;
    if (size > 0 && data[0] == '%') {
      c = Config::load(fuzz::as_file(data, size, ".yml"));
    } else {
      std::istringstream in(fuzz::text(data, size));
      for (std::string line; std::getline(in, line);) c.set_override(line);
    }
    for (const auto& spec : app_specs())
      if (spec.options) fuzz::expect_clean([&] { check_known_keys(c, spec.options(), spec.name); });
    fuzz::expect_clean([&] { glove_app_schema().read(c); });
    fuzz::expect_clean([&] { board_app_schema().read(c); });
    fuzz::expect_clean([&] { desk_app_schema().read(c); });
    fuzz::expect_clean([&] { mocap_app_schema().read(c); });
    fuzz::expect_clean([&] { read_gesture_options(c); });
  });
  return 0;
}
