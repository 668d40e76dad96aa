// dyra command-line interface: flag parsing and dispatch. Each command is one file, named after it.

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "dyra/core/dual_youla.hpp"
#include "dyra/core/hinf.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/bounds_setup.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/delta_file.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/plot.hpp"
#include "dyra/io/simulation_setup.hpp"
#include "dyra/io/sweep_csv.hpp"
#include "dyra/io/sweep_file.hpp"
#include "dyra/mpi/distributed.hpp"
#include "dyra/search/bracket.hpp"
#include "request_flags.hpp"

using namespace dyra::cli;

int main(int argc, char** argv) {
  // An exception that escapes a thread or a noexcept boundary ends here, with a message and exit 1,
  // not with std::terminate's SIGABRT.
  std::set_terminate([] {
    std::string what = "unknown error";
    if (const std::exception_ptr e = std::current_exception()) {
      try {
        std::rethrow_exception(e);
      } catch (const std::exception& x) {
        what = x.what();
      } catch (...) {
      }
    }
    std::fprintf(stderr, "dyra: fatal error: %s\n", what.c_str());
    std::fflush(stderr);
    std::_Exit(1);
  });
  dyra::Cluster::init(&argc, &argv);
  struct Finalize {
    ~Finalize() { dyra::Cluster::finalize(); }
  } finalize;
  CLI::App app{"dyra: double-Youla robustness analyzer (gamma_S of the dual-Youla parameter S(Delta))"};
  app.set_version_flag("--version", std::string(dyra::version()));
  app.require_subcommand(1);

  CommonOptions common;
  dyra::SamplingRequest sampling;
  auto add_common = [&](CLI::App* sub, bool with_config) {
    if (with_config) sub->add_option("--config", common.config, "TOML config file")->required();
    sub->add_option("--set", common.overrides, "override a config key: TABLE.KEY=VALUE (repeatable)");
  };
  auto add_sampling = [&](CLI::App* sub) {
    add_request_flags(sub, dyra::bind_options(sampling, dyra::sampling_request_options()));
  };

  CLI::App* gamma = app.add_subcommand("gamma", "Algorithm 1: gamma_hat = max ||S(Delta)||_inf over uniform samples");
  add_common(gamma, true);
  add_sampling(gamma);
  gamma->add_flag("--json", common.json, "print one JSON object");
  std::string worst_delta;
  gamma->add_option("--worst-delta", worst_delta, "write the worst sample's Delta (eval format)");
  gamma->add_flag("--force", common.force, "replace an existing --worst-delta file");
  bool bracket = false;
  gamma->add_flag("--bracket", bracket,
                  "report gamma_lower (refine), gamma_hat, gamma_upper (certify) and the unstable fraction together");

  CLI::App* eval = app.add_subcommand("eval", "evaluate ||S(Delta)||_inf for one given Delta (witness re-check)");
  std::string delta_path;
  add_common(eval, true);
  eval->add_option("--delta", delta_path, "Delta file")->required();
  eval->add_flag("--json", common.json, "print one JSON object");

  CLI::App* table = app.add_subcommand("table", "gamma for several configs, as a table and a CSV");
  std::vector<std::string> table_configs;
  std::string table_out;
  table->add_option("configs", table_configs, "config files")->required();
  add_common(table, false);
  add_sampling(table);
  table->add_option("--out", table_out, "CSV output file");
  table->add_flag("--force", common.force, "replace an existing --out file");
  bool table_bracket = false;
  table->add_flag("--bracket", table_bracket,
                  "also refine and certify each config: gamma_lower, gamma_upper and the certified ||Q|| bound");

  CLI::App* sweep = app.add_subcommand("sweep", "gamma over the [[sweep.axis]] grid of the config, as a tidy CSV");
  SweepCliOptions sweep_cli;
  add_common(sweep, true);
  add_sampling(sweep);
  sweep->add_option("--out", sweep_cli.out, "CSV output (default sweep.csv)");
  sweep->add_flag("--resume", sweep_cli.resume, "continue an interrupted sweep in --out");
  sweep->add_flag("--quiet", sweep_cli.quiet, "no progress line");
  sweep->add_flag("--progress", sweep_cli.progress, "progress line even when stderr is not a terminal");

  CLI::App* refine = app.add_subcommand(
      "refine", "Algorithm 1, then L-BFGS searches for the worst ||S(Delta)||_inf and for a destabilizing Delta");
  dyra::RefineRequest refine_request;
  add_common(refine, true);
  add_sampling(refine);
  add_request_flags(refine, dyra::bind_refine_request(refine_request));
  refine->add_flag("--json", common.json, "print one JSON object");

  CLI::App* margin = app.add_subcommand(
      "margin", "robust stability margin along one config key: the smallest value with a destabilizing Delta");
  dyra::MarginRequest margin_request;
  add_common(margin, true);
  add_request_flags(margin, dyra::bind_margin_request(margin_request));
  margin->add_flag("--json", common.json, "print one JSON object");

  CLI::App* certify = app.add_subcommand(
      "certify", "deterministic upper bound gamma_upper >= ||S(Delta)||_inf for all Delta (scaled small gain)");
  add_common(certify, true);
  certify->add_flag("--json", common.json, "print one JSON object");

  CLI::App* bounds = app.add_subcommand(
      "bounds", "robot model + the controller's estimate -> alpha_M, alpha_Psi (Assumption 1, (A1), (B3))");
  dyra::BoundsRequest bounds_request;
  bool bounds_json = false;
  add_request_flags(bounds, dyra::bind_bounds_request(bounds_request));
  bounds->add_flag("--json", bounds_json, "print one JSON object");

  CLI::App* controller = app.add_subcommand(
      "controller", "K(Q) = F_l(J, Q) from a Q file, ||Q||_inf, and whether K(Q) is in the certified set K_R");
  dyra::ControllerRequest controller_request;
  add_common(controller, true);
  add_sampling(controller);
  add_request_flags(controller, dyra::bind_controller_request(controller_request));
  controller->add_flag("--json", common.json, "print one JSON object (with the realizations)");

  CLI::App* simulate = app.add_subcommand(
      "simulate", "nonlinear closed loop: the robot model under its inner loop and K(Q) (K0 without --q)");
  dyra::SimulationRequest simulate_request;
  add_common(simulate, true);
  add_request_flags(simulate, dyra::bind_simulation_request(simulate_request));
  simulate->add_flag("--json", common.json, "print one JSON object");

  CLI::App* qstudy =
      app.add_subcommand("qstudy", "Figure 9: closed-loop simulations with random stable Q over loop-norm thresholds");
  dyra::StudyRequest study_request;
  ProgressFlags study_flags;
  add_request_flags(qstudy, dyra::bind_study_request(study_request));
  qstudy->add_flag("--quiet", study_flags.quiet, "no progress line");
  qstudy->add_flag("--progress", study_flags.progress, "progress line even when stderr is not a terminal");
  qstudy->add_flag("--json", study_flags.json, "print the facts as one JSON object");

  CLI::App* design = app.add_subcommand(
      "design", "step 5: design Q inside the certified set for the nonlinear loop's tracking error (NLopt)");
  dyra::DesignRequest design_request;
  ProgressFlags design_flags;
  add_request_flags(design, dyra::bind_design_request(design_request));
  design->add_flag("--quiet", design_flags.quiet, "no progress line");
  design->add_flag("--progress", design_flags.progress, "progress line even when stderr is not a terminal");
  design->add_flag("--json", design_flags.json, "print the designs as one JSON object");

  CLI::App* plot = app.add_subcommand("plot", "PNG of a sweep CSV (line plot for one axis, heatmap for two)");
  std::string plot_csv, plot_png, plot_title;
  plot->add_option("csv", plot_csv, "sweep CSV")->required();
  plot->add_option("--out", plot_png, "PNG output")->required();
  plot->add_option("--title", plot_title, "title (default: from the CSV header)");
  bool plot_force = false;
  plot->add_flag("--force", plot_force, "replace an existing PNG");

  // Paths, names and specs go into output headers, where a newline could forge a line.
  for (int i = 1; i < argc; ++i)
    if (const int ch = dyra::first_control_character(argv[i]); ch >= 0) {
      std::fprintf(stderr, "dyra: error: argument %d '%s' has a control character (code %d); expected one line\n", i,
                   dyra::printable(argv[i]).c_str(), ch);
      return kExitUsage;
    }
  // CLI11 reports a misspelt command as a missing one; name it and the commands that exist.
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      std::fprintf(stderr, "dyra: error: unknown command '%s'; expected one of %s\n", argv[1],
                   fmt::format("{}", fmt::join(names, ", ")).c_str());
      return kExitUsage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "dyra: error: %s\nRun with --help for more information.\n", e.what());
    return kExitUsage;
  }

  // Under mpirun, gamma (without --bracket) and sweep spread their work over the ranks; every other
  // command runs on rank 0 alone.
  const bool spread = (*gamma && !bracket) || *sweep;
  if (dyra::Cluster::rank() != 0 && !spread) return 0;
  const bool report = dyra::Cluster::rank() == 0;  // one copy of each error message
  // A command's report is only delivered once its stream is flushed: a full disk or a closed pipe on
  // stdout is a failure (exit 1), not a silent success.
  const auto delivered = [](int status) {
    std::cout.flush();
    if (std::fflush(stdout) != 0 || std::ferror(stdout) || !std::cout) {
      std::fprintf(stderr, "dyra: error: writing the standard output failed\n");
      return 1;
    }
    return status;
  };
  try {
    if (*gamma) return delivered(bracket ? run_bracket(common, sampling) : run_gamma(common, sampling, worst_delta));
    if (*certify) return delivered(run_certify(common));
    if (*eval) return delivered(run_eval(common, delta_path));
    if (*table)
      return delivered(run_table(table_configs, common.overrides, sampling, table_bracket, table_out, common.force));
    if (*sweep) return delivered(run_sweep(common, sampling, sweep_cli));
    if (*plot) return delivered(run_plot(plot_csv, plot_png, plot_title, plot_force));
    if (*refine) return delivered(run_refine(common, sampling, refine_request));
    if (*margin) return delivered(run_margin(common, margin_request));
    if (*bounds) return delivered(run_bounds(bounds_request, bounds_json));
    if (*controller) return delivered(run_controller(common, sampling, controller_request));
    if (*simulate) return delivered(run_simulate(common, simulate_request));
    if (*qstudy) return delivered(run_study(study_request, study_flags));
    if (*design) return delivered(run_design(design_request, design_flags));
  } catch (const dyra::ConfigError& e) {
    // Under MPI a rank that just returned would wait in MPI_Finalize for ranks waiting for it.
    if (dyra::Cluster::distributed())
      dyra::Cluster::abort(report ? fmt::format("dyra: error: {}", e.what()) : std::string(), kExitUsage);
    if (report) std::fprintf(stderr, "dyra: error: %s\n", e.what());
    return kExitUsage;
  } catch (const std::invalid_argument& e) {
    if (dyra::Cluster::distributed())
      dyra::Cluster::abort(report ? fmt::format("dyra: error: {}", e.what()) : std::string(), kExitUsage);
    if (report) std::fprintf(stderr, "dyra: error: %s\n", e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dyra: error (rank %d): %s\n", dyra::Cluster::rank(), e.what());
    if (dyra::Cluster::distributed()) dyra::Cluster::abort("dyra: ending every rank", 1);
    return 1;
  }
  return 0;
}
