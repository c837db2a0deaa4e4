// handsight studio — the local web studio (not built yet).
#include "cli.hpp"
#include "handsight/core/error.hpp"

namespace handsight::cli {

void register_studio_command(Cli& cli) {
  cli.studio->callback([] { throw InputError("the studio is not built yet"); });
}

}  // namespace handsight::cli
