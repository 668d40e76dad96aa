// dyra bounds: robot model + the controller's estimate -> alpha_M, alpha_Psi (paper steps 2 and 3),
// with the configuration attaining each bound, and optionally a ready-to-run dyra config.

#include "dyra/bounds.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "common.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/estimate_spec.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/plot.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/version.hpp"

namespace dyra::cli {

namespace {

std::vector<int> parse_joints(const std::string& option, const std::string& text, int dof) {
  std::vector<int> joints;
  if (text.empty()) return joints;
  for (const std::string& part : split_text(text, ',')) {
    int j = 0;
    try {
      std::size_t used = 0;
      j = std::stoi(part, &used);
      if (used != part.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw ConfigError(fmt::format("{} '{}': '{}' is not a joint number", option, text, part));
    }
    if (j < 1 || j > dof) throw ConfigError(fmt::format("{} '{}': joint {} outside 1..{}", option, text, j, dof));
    if (std::find(joints.begin(), joints.end(), j - 1) != joints.end())
      throw ConfigError(fmt::format("{} '{}': joint {} listed twice", option, text, j));
    joints.push_back(j - 1);
  }
  return joints;
}

std::string vector_text(const Vector& v) {
  std::vector<std::string> parts;
  for (Index i = 0; i < v.size(); ++i) parts.push_back(fmt::format("{:.4f}", v(i)));
  return fmt::format("[{}]", fmt::join(parts, ", "));
}

std::string joints_text(const std::vector<int>& joints) {
  std::vector<int> one_based;
  for (int j : joints) one_based.push_back(j + 1);
  return fmt::format("[{}]", fmt::join(one_based, ", "));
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
  if (!cli.emit_config.empty()) command += fmt::format(" --emit-config {}", cli.emit_config);
  return command;
}

std::string emitted_config(const BoundsCliOptions& cli, const RobotFile& robot, const Estimate& estimate,
                           const BoundsSummary& s, double kp, double kd) {
  std::string out;
  out += fmt::format("# Written by dyra bounds {} on {}.\n", version(), utc_timestamp());
  out += fmt::format("# model {} (fnv1a {}), estimate '{}', v_max = {} rad/s, alpha_Psi by the {} bound.\n", robot.path,
                     robot.hash, estimate.spec, format_number(s.options.v_max), to_string(s.options.psi_method));
  out += fmt::format("# alpha_M = {} at q = {}; M_u = {} at q = {}\n", format_number(s.alpha_M.value),
                     vector_text(s.alpha_M.q), format_number(s.M_u.value), vector_text(s.M_u.q));
  out +=
      fmt::format("# alpha0 = {}, alpha1 = {}: alpha_Psi = {}\n", format_number(s.alpha0), format_number(s.alpha1),
                  s.options.psi_method == PsiMethod::kTightestMinv ? "||[alpha0, alpha1]|| (bound on ||M^-1 n_tilde||)"
                                                                   : "||[M_u alpha0, M_u alpha1]|| (B3)");
  out += fmt::format("# Rerun: {}\n", rerun_command(cli, s, kp, kd));
  if (!cli.trajectory.empty()) out += "# Bounds along the trajectory only: valid while the arm stays on it.\n";
  out += "[model]\n";
  const std::string name =
      cli.name.empty() ? fmt::format("{} {}", robot.robot.name, to_string(estimate.loop)) : cli.name;
  out += fmt::format("name = {}\n", json(name).dump());
  out += fmt::format("dof = {}\n", robot.robot.dof());
  out += fmt::format("structure = \"{}\"\n", to_string(s.options.structure));
  if (!s.options.psi_joints.empty()) out += fmt::format("psi_joints = {}\n", joints_text(s.options.psi_joints));
  if (!s.options.psi_velocities.empty())
    out += fmt::format("psi_velocities = {}\n", joints_text(s.options.psi_velocities));
  out += "\n[uncertainty]\n";
  out += fmt::format("alpha_M = {}\n", format_number(s.alpha_M.value));
  out += fmt::format("alpha_Psi = {}\n", format_number(s.alpha_Psi));
  out += "\n[controller]\ntype = \"pd\"\n";
  out += fmt::format("Kp = {}\nKd = {}\nKff = 0.0\n", format_number(kp), format_number(kd));
  out += "\n[sampling]\np = 0.9999\ndelta = 1e-4\nseed = 1\n";
  out += "\n# For dyra sweep, add axes, e.g.:\n# [[sweep.axis]]\n# key = \"controller.Kp\"\n# from = 10.0\n";
  out += "# to = 50000.0\n# steps = 40\n# scale = \"log\"\n";
  return out;
}

// --plot: the PNG, and beside it a tidy CSV (x_norm, largest value, which quantity) with provenance.
void write_bound_plot(const BoundsCliOptions& cli, const RobotFile& robot, const Estimate& estimate,
                      const BoundsSummary& s) {
  const std::filesystem::path png(cli.plot);  // its directory was checked before the searches
  const bool minv = s.options.psi_method == PsiMethod::kTightestMinv;
  const AffineBound& tight = minv ? s.tightest_minv : s.tightest;
  const std::string quantity = minv ? "minv_n_tilde" : "n_tilde";
  std::string csv = fmt::format("# dyra bounds {} on {}\n# model {} (fnv1a {}), estimate '{}', v_max {}\n", version(),
                                utc_timestamp(), robot.path, robot.hash, estimate.spec, format_number(s.options.v_max));
  csv += "quantity,x_norm,largest_value\n";
  for (const auto& [x, h] : tight.envelope)
    csv += fmt::format("{},{},{}\n", quantity, format_number(x), format_number(h));
  std::filesystem::path csv_path = png;
  csv_path.replace_extension(".csv");
  write_file_atomically(csv_path.string(), csv);
  AffineBoundPlot plot;
  plot.title = fmt::format("{} — {} — v_max {} rad/s", robot.robot.name, estimate.spec, format_number(s.options.v_max));
  plot.x_label = s.options.structure == Structure::kGeneral ? "||x|| = ||(q, q'_{sel})||" : "||x|| = ||q'_{sel}||";
  plot.y_label = minv ? "||M^{-1} ñ||" : "||ñ|| = ||n̂ - n||";
  plot.envelope = tight.envelope;
  plot.lines.push_back({tight.alpha0, tight.alpha1, minv ? "tightest on ||M^{-1}ñ||" : "tightest"});
  if (!minv) {
    plot.lines.push_back({s.a1.alpha0, s.a1.alpha1, "A1: g_{err} + (C_{err} v_{max} + F_{err}) ||x||"});
    plot.lines.push_back({s.table_c1.alpha0, s.table_c1.alpha1, "Table C1's construction"});
  }
  plot_affine_bound(plot, cli.plot);
}

}  // namespace

int run_bounds(const BoundsCliOptions& cli) {
  std::vector<std::string> inputs = {cli.model, cli.trajectory};
  if (cli.estimate.rfind("AID:", 0) == 0) inputs.push_back(cli.estimate.substr(4));
  if (std::filesystem::is_regular_file(cli.estimate)) inputs.push_back(cli.estimate);
  check_output_path("--emit-config", cli.emit_config, cli.force, inputs);
  check_output_path("--plot", cli.plot, cli.force, inputs);
  if (!cli.plot.empty())
    check_output_path("--plot (its CSV)", std::filesystem::path(cli.plot).replace_extension(".csv").string(), cli.force,
                      inputs);
  const RobotFile robot = load_robot_file(cli.model, cli.chain.chain());
  const Estimate estimate = parse_estimate(cli.estimate, robot);
  const RobotDescription truth = bounds_truth(robot, estimate);

  BoundsOptions options;
  if (!cli.trajectory.empty()) {
    if (cli.v_max) throw ConfigError("--vmax and --trajectory: give one (a trajectory sets its own top speed)");
    options.trajectory = load_trajectory_toml(cli.trajectory, truth.dof());
  }
  const SpeedLimit speed = resolve_v_max(truth, cli.v_max, !cli.trajectory.empty(), "--vmax");
  options.v_max = speed.v_max;
  const std::string& v_max_source = speed.source;
  if (!from_string(cli.structure, &options.structure))
    throw ConfigError(fmt::format("--structure '{}': expected {}", cli.structure, name_list(Structure{})));
  if (!from_string(cli.psi_method, &options.psi_method))
    throw ConfigError(fmt::format("--psi-method '{}': expected {}", cli.psi_method, name_list(PsiMethod{})));
  options.psi_joints = parse_joints("--psi-joints", cli.psi_joints, truth.dof());
  options.psi_velocities = parse_joints("--psi-velocities", cli.psi_velocities, truth.dof());
  options.sobol_points = cli.points;
  options.starts = cli.starts;
  std::string error;
  if (!options.IsValid(truth.dof(), &error)) throw ConfigError(error);
  if (!std::isfinite(cli.kp) || cli.kp <= 0.0) throw ConfigError(fmt::format("--kp {}: expected > 0", cli.kp));
  const double kd = cli.kd ? *cli.kd : 2.0 * std::sqrt(cli.kp);  // critical damping of the double integrator
  if (!std::isfinite(kd) || kd <= 0.0) throw ConfigError(fmt::format("--kd {}: expected > 0", kd));

  BoundsSummary s;
  try {
    s = compute_bounds(truth, estimate, options);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(fmt::format("{} (--estimate '{}'): {}", cli.model, estimate.spec, e.what()));
  }
  const bool payload = estimate.payload.has_value();
  // A bound that is not a finite number is never reported as a result or written into a config.
  for (const auto& [name, value] :
       {std::pair{"alpha_M", s.alpha_M.value}, std::pair{"alpha_Psi", s.alpha_Psi}, std::pair{"M_u", s.M_u.value},
        std::pair{"alpha0", s.alpha0}, std::pair{"alpha1", s.alpha1}})
    if (!std::isfinite(value))
      throw std::runtime_error(fmt::format(
          "{}: {} came out as {} (the model or the options drive the searches out of floating-point range); "
          "nothing was written",
          cli.model, name, value));

  if (!cli.emit_config.empty()) {
    write_file_atomically(cli.emit_config, emitted_config(cli, robot, estimate, s, cli.kp, kd));
  }

  if (!cli.plot.empty()) write_bound_plot(cli, robot, estimate, s);

  if (cli.json) {
    json j;
    j["version"] = version();
    j["model"] = robot.path;
    j["model_hash"] = robot.hash;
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
    j["Kp"] = cli.kp;
    j["Kd"] = kd;
    j["emitted_config"] = cli.emit_config;
    j["command"] = rerun_command(cli, s, cli.kp, kd);
    fmt::print("{}\n", j.dump(2));
    return 0;
  }

  fmt::print("dyra bounds: {} ({} joints), estimate {} ({}), v_max = {} rad/s (from {})\n", robot.robot.name,
             truth.dof(), estimate.spec, to_string(estimate.loop), format_number(s.options.v_max),
             cli.trajectory.empty() ? v_max_source : cli.trajectory);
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
  fmt::print("  errors of the estimate on rows {}:\n",
             joints_text(options.psi_joints.empty() ? std::vector<int>{} : options.psi_joints));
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
  fmt::print("  => alpha_M = {:.8g}, alpha_Psi = {:.8g} ({} bound){}\n", s.alpha_M.value, s.alpha_Psi,
             to_string(options.psi_method),
             cli.emit_config.empty() ? std::string() : fmt::format("; config written to {}", cli.emit_config));
  if (s.alpha_M.value >= 1.0) fmt::print("  => {}\n", mass_bound_note(s.alpha_M.value));
  fmt::print("  {} evaluations, {:.2f} s\n", s.evaluations, s.seconds);
  return 0;
}

}  // namespace dyra::cli
