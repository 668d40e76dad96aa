#include "dyra/io/bounds_setup.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <utility>

#include "dyra/core/version.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/estimate_spec.hpp"
#include "dyra/io/input_error.hpp"

namespace dyra {

std::string payload_text(const PreparedBounds& bounds) {
  const RobotFile& robot = bounds.robot;
  const std::optional<PayloadRange>& range = bounds.estimate.payload;
  if (!range && !(robot.has_payload && robot.payload_mass > 0.0)) return "";
  const Eigen::Vector3d& at = range ? range->offset : robot.payload_offset;
  const LinkDescription& last = robot.robot.links.back();
  const std::string where =
      fmt::format("a point mass at [{}, {}, {}] m in the frame of joint '{}' (link '{}'), the last moving one",
                  format_number(at.x()), format_number(at.y()), format_number(at.z()), last.joint, last.name);
  if (range)
    return fmt::format("payload {} .. {} kg (the controller's {} kg), {}", format_number(range->min),
                       format_number(range->max), format_number(range->nominal), where);
  return fmt::format("payload {} kg (the model's [payload]), {}", format_number(robot.payload_mass), where);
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

std::vector<std::string> bounds_inputs(const BoundsRequest& request) {
  std::vector<std::string> inputs = {request.model, request.trajectory};
  if (request.estimate.rfind("AID:", 0) == 0) inputs.push_back(request.estimate.substr(4));
  if (std::filesystem::is_regular_file(request.estimate)) inputs.push_back(request.estimate);
  return inputs;
}

PreparedBounds prepare_bounds(const BoundsRequest& request, OptionSpelling spelling) {
  const auto name = [&](auto member) { return option_name(bounds_request_options(), member, spelling); };
  PreparedBounds b;
  b.robot = load_robot_file(request.model, request.chain);
  b.estimate = parse_estimate(request.estimate, b.robot);
  b.truth = bounds_truth(b.robot, b.estimate);
  BoundsOptions& o = b.options;
  if (!request.trajectory.empty()) {
    if (request.v_max)
      throw ConfigError(fmt::format("{} and {}: give one (a trajectory sets its own top speed)",
                                    name(&BoundsRequest::v_max), name(&BoundsRequest::trajectory)));
    o.trajectory = load_trajectory_toml(request.trajectory, b.truth.dof());
  }
  const SpeedLimit speed =
      resolve_v_max(b.truth, request.v_max, !request.trajectory.empty(), name(&BoundsRequest::v_max));
  o.v_max = speed.v_max;
  b.v_max_source = speed.source;
  if (!from_string(request.structure, &o.structure))
    throw ConfigError(fmt::format("{} '{}': expected {}", name(&BoundsRequest::structure), request.structure,
                                  name_list(Structure{})));
  if (!from_string(request.psi_method, &o.psi_method))
    throw ConfigError(fmt::format("{} '{}': expected {}", name(&BoundsRequest::psi_method), request.psi_method,
                                  name_list(PsiMethod{})));
  for (int j : request.psi_joints) o.psi_joints.push_back(j - 1);
  for (int j : request.psi_velocities) o.psi_velocities.push_back(j - 1);
  o.sobol_points = request.points;
  o.starts = request.starts;
  o.radii = request.radii;
  std::string error;
  if (!o.IsValid(b.truth.dof(), &error)) throw ConfigError(error);
  return b;
}

BoundsSummary compute_bounds(const PreparedBounds& b) {
  BoundsSummary s;
  try {
    s = compute_bounds(b.truth, b.estimate, b.options);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(fmt::format("{} (estimate '{}'): {}", b.robot.path, b.estimate.spec, e.what()));
  }
  for (const auto& [name, value] :
       {std::pair{"alpha_M", s.alpha_M.value}, std::pair{"alpha_Psi", s.alpha_Psi}, std::pair{"M_u", s.M_u.value},
        std::pair{"alpha0", s.alpha0}, std::pair{"alpha1", s.alpha1}})
    if (!std::isfinite(value))
      throw std::runtime_error(fmt::format(
          "{}: {} came out as {} (the model or the options drive the searches out of floating-point range); "
          "nothing was written",
          b.robot.path, name, value));
  return s;
}

ProvenBoundsSummary prove_bounds(const PreparedBounds& b, const BoundsSummary& searched,
                                 const ProvenBoundsOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw ConfigError("proven bounds: " + error);
  try {
    return prove_bounds(b.truth, b.estimate, b.options, searched, options);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(fmt::format("{} (estimate '{}'): {}", b.robot.path, b.estimate.spec, e.what()));
  }
}

bool proven_bounds_wanted(const PreparedBounds& b, const std::string& mode, const std::string& flag) {
  if (mode == "off") return false;
  const std::string why = proven_bounds_unsupported(b.truth, b.estimate, b.options);
  if (mode == "on") {
    if (!why.empty()) throw ConfigError(fmt::format("{} on: {}", flag, why));
    return true;
  }
  if (mode != "auto") throw ConfigError(fmt::format("{} '{}': expected on, off or auto", flag, mode));
  return why.empty() && b.truth.dof() <= 3;
}

std::string bounds_config_text(const PreparedBounds& b, const BoundsSummary& s, double kp, double kd,
                               const std::string& name, const std::string& rerun, const ProvenBoundsSummary* proven) {
  const bool is_proven = proven && proven->run;
  const double alpha_M = is_proven ? proven->alpha_M.proven : s.alpha_M.value;
  const double alpha_Psi = is_proven ? proven->alpha_Psi : s.alpha_Psi;
  const RobotFile& robot = b.robot;
  std::string out;
  out += fmt::format("# Written by dyra bounds {} on {}.\n", version(), utc_timestamp());
  out += fmt::format("# model {} (fnv1a {}), estimate '{}', v_max = {} rad/s, alpha_Psi by the {} bound.\n", robot.path,
                     robot.hash, b.estimate.spec, format_number(s.options.v_max), to_string(s.options.psi_method));
  for (const ModelWarning& w : robot.warnings) out += fmt::format("# warning: {}\n", w.message);
  out += fmt::format("# alpha_M = {} at q = {}; M_u = {} at q = {}\n", format_number(s.alpha_M.value),
                     vector_text(s.alpha_M.q), format_number(s.M_u.value), vector_text(s.M_u.q));
  out +=
      fmt::format("# alpha0 = {}, alpha1 = {}: alpha_Psi = {}\n", format_number(s.alpha0), format_number(s.alpha1),
                  s.options.psi_method == PsiMethod::kTightestMinv ? "||[alpha0, alpha1]|| (bound on ||M^-1 n_tilde||)"
                                                                   : "||[M_u alpha0, M_u alpha1]|| (B3)");
  if (is_proven)
    out += fmt::format(
        "# radii: proven from {} (fnv1a {}): alpha_M <= {} (searched {}, gap {:.3g}), alpha_Psi <= {} "
        "(tightest-minv, searched {}, gap {:.3g}); interval branch-and-bound, gap tolerance {}\n",
        robot.path, robot.hash, format_number(alpha_M), format_number(proven->alpha_M.searched), proven->alpha_M.gap,
        format_number(alpha_Psi), format_number(proven->tightest_minv.alpha_Psi.searched),
        proven->tightest_minv.alpha_Psi.gap, format_number(proven->options.gap_tolerance));
  else
    out += fmt::format("# radii: searched from {} (fnv1a {}): global-search maxima, lower estimates of the bounds\n",
                       robot.path, robot.hash);
  out += fmt::format("# Rerun: {}\n", rerun);
  if (s.options.trajectory) out += "# Bounds along the trajectory only: valid while the arm stays on it.\n";
  out += "[model]\n";
  const std::string model_name =
      name.empty() ? fmt::format("{} {}", robot.robot.name, to_string(b.estimate.loop)) : name;
  out += fmt::format("name = {}\n", nlohmann::json(model_name).dump());
  out += fmt::format("dof = {}\n", robot.robot.dof());
  out += fmt::format("structure = \"{}\"\n", to_string(s.options.structure));
  if (!s.options.psi_joints.empty()) out += fmt::format("psi_joints = {}\n", joints_text(s.options.psi_joints));
  if (!s.options.psi_velocities.empty())
    out += fmt::format("psi_velocities = {}\n", joints_text(s.options.psi_velocities));
  out += "\n[uncertainty]\n";
  out += fmt::format("alpha_M = {}\n", format_number(alpha_M));
  out += fmt::format("alpha_Psi = {}\n", format_number(alpha_Psi));
  out += fmt::format("source = \"{}\"\n", is_proven ? "proven" : "searched");
  out += fmt::format("source_model = {}\n", nlohmann::json(robot.path).dump());
  out += fmt::format("source_hash = \"{}\"\n", robot.hash);
  out += "\n[controller]\ntype = \"pd\"\n";
  out += fmt::format("Kp = {}\nKd = {}\nKff = 0.0\n", format_number(kp), format_number(kd));
  out += "\n[sampling]\np = 0.9999\ndelta = 1e-4\nseed = 1\n";
  out += "\n# For dyra sweep, add axes, e.g.:\n# [[sweep.axis]]\n# key = \"controller.Kp\"\n# from = 10.0\n";
  out += "# to = 50000.0\n# steps = 40\n# scale = \"log\"\n";
  return out;
}

AffineBoundPlot bounds_plot(const PreparedBounds& b, const BoundsSummary& s) {
  const bool minv = s.options.psi_method == PsiMethod::kTightestMinv;
  const AffineBound& tight = minv ? s.tightest_minv : s.tightest;
  AffineBoundPlot plot;
  plot.title =
      fmt::format("{} — {} — v_max {} rad/s", b.robot.robot.name, b.estimate.spec, format_number(s.options.v_max));
  plot.x_label = s.options.structure == Structure::kGeneral ? "||x|| = ||(q, q'_{sel})||" : "||x|| = ||q'_{sel}||";
  plot.y_label = minv ? "||M^{-1} ñ||" : "||ñ|| = ||n̂ - n||";
  plot.envelope = tight.envelope;
  plot.lines.assign(minv ? 1 : 3, AffineBoundPlot::Line{});
  plot.lines[0] = {tight.alpha0, tight.alpha1, minv ? "tightest on ||M^{-1}ñ||" : "tightest"};
  if (!minv) {
    plot.lines[1] = {s.a1.alpha0, s.a1.alpha1, "A1: g_{err} + (C_{err} v_{max} + F_{err}) ||x||"};
    plot.lines[2] = {s.table_c1.alpha0, s.table_c1.alpha1, "Table C1's construction"};
  }
  return plot;
}

std::string bounds_envelope_csv(const PreparedBounds& b, const BoundsSummary& s) {
  const bool minv = s.options.psi_method == PsiMethod::kTightestMinv;
  const AffineBound& tight = minv ? s.tightest_minv : s.tightest;
  std::string csv =
      fmt::format("# dyra bounds {} on {}\n# model {} (fnv1a {}), estimate '{}', v_max {}\n", version(),
                  utc_timestamp(), b.robot.path, b.robot.hash, b.estimate.spec, format_number(s.options.v_max));
  csv += "quantity,x_norm,largest_value\n";
  for (const auto& [x, h] : tight.envelope)
    csv += fmt::format("{},{},{}\n", minv ? "minv_n_tilde" : "n_tilde", format_number(x), format_number(h));
  return csv;
}

}  // namespace dyra
