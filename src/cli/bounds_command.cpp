// dyra bounds: robot model + the controller's estimate -> alpha_M, alpha_Psi (paper steps 2 and 3),
// with the configuration attaining each bound, and optionally a ready-to-run dyra config.

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "common.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/bounds_setup.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/estimate_spec.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/plot.hpp"
#include "dyra/io/robot_file.hpp"
#include "interrupt.hpp"

namespace dyra::cli {

namespace {

// A comma list of 1-based joint numbers (their range is the library's check, once the model is read).
std::vector<int> parse_joints(const std::string& option, const std::string& text) {
  std::vector<int> joints;
  if (text.empty()) return joints;
  for (const std::string& part : split_text(text, ',')) {
    try {
      std::size_t used = 0;
      joints.push_back(std::stoi(part, &used));
      if (used != part.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw ConfigError(fmt::format("{} '{}': '{}' is not a joint number", option, text, part));
    }
  }
  return joints;
}

// The dyra bounds command line that reproduces `s` (every option that changes the result).
std::string rerun_command(const BoundsCliOptions& cli, const BoundsSummary& s, double kp, double kd) {
  std::string command = fmt::format("dyra bounds --model {} --estimate '{}'", cli.model, cli.estimate);
  if (!cli.chain.root.empty()) command += fmt::format(" --root {}", cli.chain.root);
  if (!cli.chain.tip.empty()) command += fmt::format(" --tip {}", cli.chain.tip);
  if (!cli.chain.freeze.empty()) command += fmt::format(" --freeze {}", cli.chain.freeze);
  if (cli.trajectory.empty())
    command += fmt::format(" --vmax {}", format_number(s.options.v_max));
  else
    command += fmt::format(" --trajectory {}", cli.trajectory);
  command +=
      fmt::format(" --psi-method {} --structure {}", to_string(s.options.psi_method), to_string(s.options.structure));
  if (!cli.psi_joints.empty()) command += fmt::format(" --psi-joints {}", cli.psi_joints);
  if (!cli.psi_velocities.empty()) command += fmt::format(" --psi-velocities {}", cli.psi_velocities);
  command += fmt::format(" --points {} --starts {} --kp {} --kd {}", cli.points, cli.starts, format_number(kp),
                         format_number(kd));
  command += fmt::format(" --proven {}", cli.proven);
  if (cli.proven != "off")
    command += fmt::format(" --gap {} --proven-boxes {} --proven-seconds {}", format_number(cli.gap), cli.proven_boxes,
                           format_number(cli.proven_seconds));
  if (!cli.emit_config.empty()) command += fmt::format(" --emit-config {}", cli.emit_config);
  return command;
}

}  // namespace

int run_bounds(const BoundsCliOptions& cli) {
  BoundsRequest request;
  request.model = cli.model;
  request.estimate = cli.estimate;
  request.trajectory = cli.trajectory;
  request.chain = cli.chain.chain();
  request.v_max = cli.v_max;
  request.structure = cli.structure;
  request.psi_method = cli.psi_method;
  request.points = cli.points;
  request.starts = cli.starts;
  const std::vector<std::string> inputs = bounds_inputs(request);
  const std::string plot_csv = std::filesystem::path(cli.plot).replace_extension(".csv").string();
  const std::vector<OutputPath> outputs = {
      {"--emit-config", cli.emit_config}, {"--plot", cli.plot}, {"--plot (its CSV)", cli.plot.empty() ? "" : plot_csv}};
  check_output_paths(outputs, cli.force, inputs);
  // The joint lists are parsed before the model is read, so a typo costs nothing; the range is the
  // library's check.
  request.psi_joints = parse_joints("--psi-joints", cli.psi_joints);
  request.psi_velocities = parse_joints("--psi-velocities", cli.psi_velocities);
  if (!std::isfinite(cli.kp) || cli.kp <= 0.0) throw ConfigError(fmt::format("--kp {}: expected > 0", cli.kp));
  const double kd = cli.kd ? *cli.kd : 2.0 * std::sqrt(cli.kp);  // critical damping of the double integrator
  if (!std::isfinite(kd) || kd <= 0.0) throw ConfigError(fmt::format("--kd {}: expected > 0", kd));
  const PreparedBounds prepared = prepare_bounds(request, kBoundsFlagNames);
  check_outputs_not_read(outputs);
  const RobotFile& robot = prepared.robot;
  const Estimate& estimate = prepared.estimate;
  const RobotDescription& truth = prepared.truth;
  const BoundsOptions& options = prepared.options;
  const std::string& v_max_source = prepared.v_max_source;
  const bool want_proven = proven_bounds_wanted(prepared, cli.proven, "--proven");
  const BoundsSummary s = compute_bounds(prepared);
  ProvenBoundsSummary proven;
  if (want_proven) {
    const InterruptFlag interrupt;
    ProvenBoundsOptions po;
    po.cancel = interrupt.cancel();
    po.gap_tolerance = cli.gap;
    po.max_boxes = cli.proven_boxes;
    po.max_seconds = cli.proven_seconds;
    po.threads = cli.threads;
    const bool tty = !cli.json && isatty(STDERR_FILENO);
    if (tty)
      po.progress = [](const std::string& bound, long boxes, double gap) {
        fmt::print(stderr, "\r  proving {:<10} {:>10} boxes, gap {:<10.3g}", bound, boxes, gap);
      };
    proven = prove_bounds(prepared, s, po);
    if (tty) fmt::print(stderr, "\r{:60}\r", "");
    if (proven.cancelled)
      fmt::print(stderr, "dyra bounds: interrupted; the proven values below hold but stopped above the gap\n");
  }
  const int exit_code = proven.cancelled ? 130 : 0;

  if (!cli.emit_config.empty())
    write_file_atomically(cli.emit_config, bounds_config_text(prepared, s, cli.kp, kd, cli.name,
                                                              rerun_command(cli, s, cli.kp, kd), &proven));
  if (!cli.plot.empty()) {
    write_file_atomically(plot_csv, bounds_envelope_csv(prepared, s));
    plot_affine_bound(bounds_plot(prepared, s), cli.plot);
  }

  const bool payload = estimate.payload.has_value();

  if (cli.json) {
    json j;
    j["version"] = version();
    j["model"] = robot.path;
    j["model_hash"] = robot.hash;
    j["model_warnings"] = json::array();
    for (const ModelWarning& w : robot.warnings) j["model_warnings"].push_back(w.message);
    j["robot"] = robot.robot.name;
    j["dof"] = truth.dof();
    j["estimate"] = estimate.spec;
    j["inner_loop"] = to_string(estimate.loop);
    j["v_max"] = s.options.v_max;
    j["v_max_source"] = v_max_source;
    j["trajectory"] = cli.trajectory;
    j["certifiable"] = s.alpha_M.value < 1.0;
    if (s.alpha_M.value >= 1.0) j["why_not_certifiable"] = mass_bound_note(s.alpha_M.value);
    j["structure"] = to_string(options.structure);
    j["psi_joints"] = options.psi_joints;
    j["psi_velocities"] = options.psi_velocities;
    j["psi_method"] = to_string(options.psi_method);
    add_reported_fields(j, s);
    j["proven_run"] = proven.run;
    if (proven.run) {
      json p;
      add_reported_fields(p, proven);
      p["gap_tolerance"] = proven.options.gap_tolerance;
      p["max_boxes"] = proven.options.max_boxes;
      p["max_seconds"] = proven.options.max_seconds;
      j["proven"] = p;
      j["certifiable"] = proven.alpha_M.proven < 1.0;
    }
    j["radii_source"] = proven.run ? "proven" : "searched";
    j["Kp"] = cli.kp;
    j["Kd"] = kd;
    j["emitted_config"] = cli.emit_config;
    j["command"] = rerun_command(cli, s, cli.kp, kd);
    fmt::print("{}\n", j.dump(2));
    return exit_code;
  }

  fmt::print("dyra bounds: {} ({} joints), estimate {} ({}), v_max = {} rad/s (from {})\n", robot.robot.name,
             truth.dof(), estimate.spec, to_string(estimate.loop), format_number(s.options.v_max),
             cli.trajectory.empty() ? v_max_source : cli.trajectory);
  for (const ModelWarning& w : robot.warnings) fmt::print("  warning: {}\n", w.message);
  if (const std::string p = payload_text(prepared); !p.empty()) fmt::print("  {}\n", p);
  auto line = [&](const char* what, const BoundWitness& w, bool with_qdot) {
    fmt::print("  {:<10} {:<14.8g} at q = {}{}{}\n", what, w.value, vector_text(w.q),
               with_qdot ? fmt::format(", q' = {}", vector_text(w.qdot)) : std::string(),
               payload ? fmt::format(", payload {:.4g} kg", w.payload) : std::string());
  };
  line("alpha_M", s.alpha_M, false);
  line("M_u", s.M_u, false);
  line("M_l", s.M_l, false);
  line("C_u", s.C_u, true);
  fmt::print("  {:<10} {:.8g}   (viscous; Coulomb part ||f_c|| <= {:.6g})\n", "F_u", s.F_u, s.coulomb_u);
  line("g_u", s.g_u, false);
  fmt::print("  errors of the estimate on {}:\n",
             options.psi_joints.empty() ? std::string("every row") : "rows " + joints_text(options.psi_joints));
  line("g_err", s.g_err, false);
  line("C_err", s.C_err, true);
  fmt::print("  {:<10} {:.8g}   (Coulomb {:.6g})\n", "F_err", s.F_err, s.coulomb_err);
  fmt::print("  (10) ||n_tilde|| <= alpha0 + alpha1 ||x||:\n");
  fmt::print("    tightest  alpha0 {:<12.8g} alpha1 {:<12.8g} -> alpha_Psi {:.8g}\n", s.tightest.alpha0,
             s.tightest.alpha1, s.alpha_psi(PsiMethod::kTightest));
  for (const BoundWitness& w : s.tightest.active)
    fmt::print("              touches ||n_tilde|| = {:.8g} at q = {}, q' = {}\n", w.value, vector_text(w.q),
               vector_text(w.qdot));
  fmt::print("    tightest-minv (||M^-1 n_tilde|| directly) alpha0 {:.8g} alpha1 {:.8g} -> alpha_Psi {:.8g}\n",
             s.tightest_minv.alpha0, s.tightest_minv.alpha1, s.alpha_psi(PsiMethod::kTightestMinv));
  fmt::print("    A1        alpha0 {:<12.8g} alpha1 {:<12.8g} -> alpha_Psi {:.8g}\n", s.a1.alpha0, s.a1.alpha1,
             s.alpha_psi(PsiMethod::kA1));
  fmt::print("    table-c1  alpha0 {:<12.8g} alpha1 {:<12.8g} -> alpha_Psi {:.8g}\n", s.table_c1.alpha0,
             s.table_c1.alpha1, s.alpha_psi(PsiMethod::kTableC1));
  for (const AffineBound* bound : {&s.tightest, &s.tightest_minv})
    if (!bound->converged)
      fmt::print("  warning: a tightest search stopped after {} rounds with a violation of {:.3g}; try more --points\n",
                 bound->rounds, bound->max_violation);
  if (s.n_tilde_outside > 0.0)
    fmt::print("  note: ||n_tilde|| reaches {:.6g} on rows outside --psi-joints; those are not covered by alpha_Psi\n",
               s.n_tilde_outside);
  if (proven.run) {
    fmt::print("  proven by interval branch-and-bound (gap tolerance {}):\n",
               format_number(proven.options.gap_tolerance));
    fmt::print("    {:<10} {:>14} {:>14} {:>10} {:>10} {:>6} {:>9}\n", "bound", "searched", "proven", "gap", "boxes",
               "depth", "seconds");
    auto row = [](const char* name, const ProvenValue& v) {
      fmt::print("    {:<10} {:>14.8g} {:>14.8g} {:>10.3g} {:>10} {:>6} {:>9.2f}{}\n", name, v.searched, v.proven,
                 v.gap, v.boxes, v.depth, v.seconds,
                 v.search_missed ? "  (a box centre beat the search: it missed this peak)" : "");
    };
    row("alpha_M", proven.alpha_M);
    row("M_u", proven.M_u);
    row("alpha_Psi", proven.tightest_minv.alpha_Psi);
    fmt::print("    tightest-minv proven: alpha0 {:.8g}, alpha1 {:.8g}\n", proven.tightest_minv.alpha0,
               proven.tightest_minv.alpha1);
    if (!proven.complete)
      fmt::print("  note: a proven bound stopped above the gap tolerance (budget spent); it is still an upper bound\n");
  }
  const double alpha_M_out = proven.run ? proven.alpha_M.proven : s.alpha_M.value;
  const double alpha_Psi_out = proven.run ? proven.alpha_Psi : s.alpha_Psi;
  fmt::print("  => alpha_M = {:.8g}, alpha_Psi = {:.8g} ({}, {} bound){}\n", alpha_M_out, alpha_Psi_out,
             proven.run ? "proven" : "searched: lower estimates, not proven", to_string(options.psi_method),
             cli.emit_config.empty() ? std::string() : fmt::format("; config written to {}", cli.emit_config));
  if (s.alpha_M.value >= 1.0) fmt::print("  => {}\n", mass_bound_note(s.alpha_M.value));
  fmt::print("  {} evaluations, {:.2f} s\n", s.evaluations, s.seconds);
  return exit_code;
}

}  // namespace dyra::cli
