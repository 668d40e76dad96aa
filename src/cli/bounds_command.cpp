// dyra bounds: robot model + the controller's estimate -> alpha_M, alpha_Psi (paper steps 2 and 3),
// with the configuration attaining each bound, and optionally a ready-to-run dyra config.

#include <fmt/format.h>
#include <unistd.h>

#include "common.hpp"
#include "dyra/io/bounds_setup.hpp"
#include "interrupt.hpp"

namespace dyra::cli {

int run_bounds(const BoundsRequest& request, bool json_output) {
  const InterruptFlag interrupt;
  ProvenBoundsOptions hooks;
  hooks.cancel = interrupt.cancel();
  const bool tty = !json_output && isatty(STDERR_FILENO);
  if (tty)
    hooks.progress = [](const std::string& bound, long boxes, double gap) {
      fmt::print(stderr, "\r  proving {:<10} {:>10} boxes, gap {:<10.3g}", bound, boxes, gap);
    };
  const BoundsRun run = run_bounds_request(request, OptionSpelling::kFlag, hooks);
  if (tty && run.proven.run) fmt::print(stderr, "\r{:60}\r", "");
  if (run.proven.cancelled)
    fmt::print(stderr, "dyra bounds: interrupted; the proven values below hold but stopped above the gap\n");
  if (json_output)
    print_json(bounds_report(request, run), nullptr, 2);
  else
    fmt::print("{}", bounds_text(request, run));
  return run.proven.cancelled ? 130 : 0;
}

}  // namespace dyra::cli
