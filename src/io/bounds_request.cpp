// dyra bounds' options, listed once, and the whole run both front ends call.

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "dyra/io/bounds_setup.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/plot.hpp"

namespace dyra {

namespace {

using R = BoundsRequest;

// The dyra bounds command line that reproduces `run` (every option that changes the result).
std::string rerun_command(BoundsRequest r, const BoundsSummary& s, double kd) {
  std::string command = fmt::format("dyra bounds --model {} --estimate '{}'", r.model, r.estimate);
  if (!r.chain.root.empty()) command += fmt::format(" --root {}", r.chain.root);
  if (!r.chain.tip.empty()) command += fmt::format(" --tip {}", r.chain.tip);
  if (!r.chain.freeze.empty()) command += fmt::format(" --freeze {}", option_value_text(&r.chain.freeze));
  if (r.trajectory.empty())
    command += fmt::format(" --vmax {}", format_number(s.options.v_max));
  else
    command += fmt::format(" --trajectory {}", r.trajectory);
  command +=
      fmt::format(" --psi-method {} --structure {}", to_string(s.options.psi_method), to_string(s.options.structure));
  if (!r.psi_joints.empty()) command += fmt::format(" --psi-joints {}", option_value_text(&r.psi_joints));
  if (!r.psi_velocities.empty()) command += fmt::format(" --psi-velocities {}", option_value_text(&r.psi_velocities));
  command += fmt::format(" --points {} --starts {}", r.points, r.starts);
  if (r.radii != BoundsRequest{}.radii) command += fmt::format(" --radii {}", r.radii);
  command += fmt::format(" --kp {} --kd {}", format_number(r.kp), format_number(kd));
  command += fmt::format(" --proven {}", r.proven);
  if (r.proven != "off")
    command += fmt::format(" --gap {} --proven-boxes {} --proven-seconds {}", format_number(r.gap), r.proven_boxes,
                           format_number(r.proven_seconds));
  if (!r.emit_config.empty()) command += fmt::format(" --emit-config {}", r.emit_config);
  return command;
}

}  // namespace

const RequestOptions<BoundsRequest>& bounds_request_options() {
  static const RequestOptions<BoundsRequest> options = {
      {{.flag = "--model",
        .keyword = "model",
        .help = "robot model: DH table in TOML, URDF, MJCF (.xml), or an overlay (TOML) on a URDF or MJCF",
        .required = true},
       &R::model},
      {{.flag = "--estimate",
        .keyword = "estimate",
        .help = "PFL | SID[:diag=..] | DS[:diag=..] | GC | NID | [AID:]FILE | payload:nominal=..,min=..,max=..",
        .required = true},
       &R::estimate},
      {{.flag = "--vmax",
        .keyword = "v_max",
        .help = "joint speed bound ||q'|| <= v_max in rad/s (default: the norm of the model's joint velocity limits "
                "when every joint has one, else 10)"},
       &R::v_max},
      {{.flag = "--trajectory",
        .keyword = "trajectory",
        .help = "bounds along a sinusoidal task trajectory (TOML [trajectory]) instead of the workspace"},
       &R::trajectory},
      {{.flag = "--psi-method",
        .keyword = "psi_method",
        .help = "alpha0, alpha1 for alpha_Psi: tightest-minv (never looser), tightest, A1 or table-c1"},
       &R::psi_method},
      {{.flag = "--structure", .keyword = "structure", .help = "revolute (||x|| = ||q'||) or general"}, &R::structure},
      {{.flag = "--psi-joints", .keyword = "psi_joints", .help = "joints where w_Psi enters, e.g. 1,2,3 (default all)"},
       &R::psi_joints},
      {{.flag = "--psi-velocities", .keyword = "psi_velocities", .help = "joints whose q' is in x (default all)"},
       &R::psi_velocities},
      {{.flag = "--points", .keyword = "points", .help = "Sobol points per search", .min = 16, .max = 1 << 24},
       &R::points},
      {{.flag = "--starts", .keyword = "starts", .help = "local refinements per search", .min = 1, .max = 1000},
       &R::starts},
      {{.flag = "--radii",
        .keyword = "radii",
        .help = "radii per Sobol direction in the searches over ||x|| (alpha0, alpha1)",
        .min = 1,
        .max = 1024},
       &R::radii},
      {{.flag = "--kp", .keyword = "kp", .help = "Kp of the emitted config"}, &R::kp},
      {{.flag = "--kd", .keyword = "kd", .help = "Kd of the emitted config (default 2 sqrt(Kp))"}, &R::kd},
      {{.flag = "--name", .keyword = "name", .help = "model name in the emitted config"}, &R::name},
      {{.flag = "--emit-config", .keyword = "emit_config", .help = "write a dyra config with these bounds"},
       &R::emit_config},
      {{.flag = "--plot",
        .keyword = "plot",
        .help = "PNG of ||n_tilde|| against ||x|| with the affine bounds (and its data as a CSV beside it)"},
       &R::plot},
      {{.flag = "--proven",
        .keyword = "proven",
        .help = "prove upper bounds by interval branch-and-bound (auto: on for up to 3 joints)",
        .choices = {"auto", "on", "off"}},
       &R::proven},
      {{.flag = "--gap", .keyword = "gap", .help = "proven bounds: stop at this relative gap to the search"}, &R::gap},
      {{.flag = "--proven-seconds",
        .keyword = "proven_seconds",
        .help = "proven bounds: wall-clock budget per bound (a run it stops depends on the machine)"},
       &R::proven_seconds},
      {{.flag = "--proven-boxes", .keyword = "proven_boxes", .help = "proven bounds: boxes per bound (deterministic)"},
       &R::proven_boxes},
      {{.flag = "--threads",
        .keyword = "threads",
        .help = "proven bounds: threads (0: all cores; same result)",
        .min = 0,
        .max = 4096},
       &R::threads},
      {{.flag = "--force", .keyword = "force", .help = "replace existing --emit-config and --plot files"}, &R::force},
  };
  return options;
}

std::vector<BoundOption> bind_bounds_request(BoundsRequest& request) {
  std::vector<BoundOption> bound = bind_options(request, bounds_request_options());
  const std::vector<BoundOption> chain = bind_options(request.chain, urdf_chain_options());
  bound.insert(bound.begin() + 2, chain.begin(), chain.end());  // after --model and --estimate, as in the help
  return bound;
}

BoundsRun run_bounds_request(const BoundsRequest& request, OptionSpelling spelling, const ProvenBoundsOptions& hooks) {
  BoundsRequest checked = request;
  check_options(bind_bounds_request(checked), spelling);
  const auto name = [&](auto member) { return option_name(bounds_request_options(), member, spelling); };
  if (!std::isfinite(request.kp) || request.kp <= 0.0)
    throw ConfigError(fmt::format("{} {}: expected > 0", name(&R::kp), request.kp));
  BoundsRun run;
  run.kd = request.kd ? *request.kd : 2.0 * std::sqrt(request.kp);
  if (!std::isfinite(run.kd) || run.kd <= 0.0)
    throw ConfigError(fmt::format("{} {}: expected > 0", name(&R::kd), run.kd));
  const std::vector<std::string> inputs = bounds_inputs(request);
  const std::string plot_csv = std::filesystem::path(request.plot).replace_extension(".csv").string();
  const std::vector<OutputPath> outputs = {{name(&R::emit_config), request.emit_config},
                                           {name(&R::plot), request.plot},
                                           {name(&R::plot) + " (its CSV)", request.plot.empty() ? "" : plot_csv}};
  check_output_paths(outputs, request.force, inputs);
  run.prepared = prepare_bounds(request, spelling);
  check_outputs_not_read(outputs);
  const bool want_proven = proven_bounds_wanted(run.prepared, request.proven, name(&R::proven));
  run.searched = compute_bounds(run.prepared);
  if (want_proven) {
    ProvenBoundsOptions po = hooks;
    po.gap_tolerance = request.gap;
    po.max_boxes = request.proven_boxes;
    po.max_seconds = request.proven_seconds;
    po.threads = request.threads;
    run.proven = prove_bounds(run.prepared, run.searched, po);
  }
  run.command = rerun_command(request, run.searched, run.kd);
  if (!request.emit_config.empty())
    write_file_atomically(request.emit_config, bounds_config_text(run.prepared, run.searched, request.kp, run.kd,
                                                                  request.name, run.command, &run.proven));
  if (!request.plot.empty()) {
    write_file_atomically(plot_csv, bounds_envelope_csv(run.prepared, run.searched));
    plot_affine_bound(bounds_plot(run.prepared, run.searched), request.plot);
  }
  return run;
}

}  // namespace dyra
