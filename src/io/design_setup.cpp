#include "dyra/io/design_setup.hpp"

#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "dyra/core/version.hpp"
#include "dyra/io/checkpoint_file.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/gamma_source.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/network_file.hpp"
#include "dyra/io/q_file.hpp"
#include "dyra/io/robot_file.hpp"

namespace dyra {

std::vector<std::string> design_inputs(const std::string& path, const DesignFile& file) {
  std::vector<std::string> inputs = {path, file.config_path, file.model, file.trajectory};
  if (!file.compare_q.empty()) inputs.push_back(file.compare_q);
  for (const auto* list : {&file.train_trajectories, &file.test_trajectories})
    inputs.insert(inputs.end(), list->begin(), list->end());
  return inputs;
}

PreparedDesign prepare_design(const std::string& path, DesignFile file, const DesignOverrides& overrides) {
  QDesignOptions& o = file.options;
  if (overrides.order) o.parameterization.order = *overrides.order;
  if (overrides.budget) o.budget = *overrides.budget;
  if (overrides.rho) file.rho = {*overrides.rho};
  if (!overrides.method.empty() && !from_string(overrides.method, &o.method))
    throw ConfigError(fmt::format("--method {}: expected {}", overrides.method, name_list(DesignMethod{})));
  if (!overrides.family.empty() && !from_string(overrides.family, &o.family))
    throw ConfigError(fmt::format("--family {}: expected {}", overrides.family, name_list(DesignFamily{})));
  o.threads = overrides.threads;

  Config config = load_config(file.config_path);
  config.require_manipulator("a design (the robot closes the loop)");
  DualYoulaModel model = config.make_model();
  ScenarioSpec spec;
  spec.model = file.model;
  spec.estimate = file.estimate;
  spec.trajectory = file.trajectory;
  spec.q0 = file.q0;
  spec.qdot0 = file.qdot0;
  spec.coulomb_smoothing = file.coulomb_smoothing;
  LoadedScenario loaded = load_scenario(config, spec);
  const int n = loaded.robot.robot.dof();
  if (!loaded.scenario.estimate.payload && !loaded.robot.has_payload)
    for (const auto* list : {&o.train_payloads, &o.test_payloads})
      for (double p : *list)
        if (p != 0.0)
          throw ConfigError(fmt::format("{}: payload {} kg: the model {} has no [payload] block to say where it sits",
                                        path, p, file.model));
  o.simulation.duration = file.duration.value_or(loaded.scenario.reference.duration);
  for (const std::string& t : file.train_trajectories) o.train_trajectories.push_back(load_trajectory_toml(t, n));
  for (const std::string& t : file.test_trajectories) o.test_trajectories.push_back(load_trajectory_toml(t, n));
  if (!file.compare_q.empty()) o.compare = load_q_file(file.compare_q, model).q;
  if (file.gamma_source != "given") file.gamma = resolve_gamma(file.gamma_source, model, config, path);
  o.gamma = file.gamma;
  QDesignSweepOptions sweep;
  sweep.design = o;
  sweep.rho = file.rho;
  std::string error;
  if (!sweep.IsValid(&error)) throw ConfigError(fmt::format("{}: design: {}", path, error));
  std::string provenance =
      fmt::format("design {} (fnv1a {}); config {} (hash {}); model {} (fnv1a {}); estimate '{}'; trajectory {}", path,
                  file.hash, config.path, config.hash, file.model, loaded.robot.hash, file.estimate, file.trajectory);
  return PreparedDesign{path,
                        std::move(file),
                        std::move(config),
                        std::move(model),
                        std::move(loaded),
                        std::move(sweep),
                        std::move(provenance)};
}

DesignReportHeader design_report_header(const PreparedDesign& design) {
  const QDesignOptions& o = design.sweep.design;
  DesignReportHeader h;
  h.design = design.path;
  h.design_hash = design.file.hash;
  h.name = design.file.name;
  h.config = design.config.path;
  h.config_hash = design.config.hash;
  h.gamma_source = design.file.gamma_source;
  h.family = to_string(o.family);
  h.structure = o.family == DesignFamily::kNetwork ? design_family_text(o) : to_string(o.parameterization.structure);
  h.order = o.parameterization.order;
  h.method = to_string(o.method);
  h.budget = o.budget;
  h.seed = o.seed;
  h.compare_q = design.file.compare_q;
  h.version = version();
  return h;
}

std::string design_partial_signature(const PreparedDesign& design) {
  const QDesignOptions& o = design.sweep.design;
  std::string rho;
  for (double r : design.sweep.rho) rho += (rho.empty() ? "" : ";") + format_number(r);
  return fmt::format(
      "# dyra design partial: design {} config {} model {} gamma {} rho {} {} poles {};{} "
      "method {} budget {} starts {} seed {} version {}",
      design.file.hash, design.config.hash, design.loaded.robot.hash, format_number(o.gamma), rho,
      design_family_text(o), format_number(o.parameterization.pole_min), format_number(o.parameterization.pole_max),
      to_string(o.method), o.budget, o.starts, o.seed, version());
}

std::string design_partial_columns() { return "rho_index,evaluation,value,theta\n"; }

std::string design_partial_row(std::size_t rho_index, int evaluation, const RecordedEvaluation& e) {
  std::string theta;
  for (double t : e.theta) theta += (theta.empty() ? "" : ";") + format_number(t);
  return fmt::format("{},{},{},{}\n", rho_index, evaluation, format_number(e.value), theta);
}

namespace {

// One row, consistent with the rows before it (`replay`): the next evaluation of the current rho or
// the first of the next one, with as many numbers as the rows before it. False for anything else.
bool parse_design_partial_row(const std::string& line, std::vector<std::vector<RecordedEvaluation>>& replay) {
  const std::vector<std::string> cells = split_text(line, ',');
  if (cells.size() != 4) return false;
  double rho_index = 0.0, evaluation = 0.0;
  RecordedEvaluation e;
  if (!parse_number(cells[0], &rho_index) || !parse_number(cells[1], &evaluation) || !parse_number(cells[2], &e.value))
    return false;
  for (const std::string& cell : split_text(cells[3], ';')) {
    double t = 0.0;
    if (!parse_number(cell, &t) || !std::isfinite(t)) return false;
    e.theta.push_back(t);
  }
  const double next_rho = static_cast<double>(replay.size());
  if (rho_index == next_rho && evaluation == 1.0) {
    replay.emplace_back();
  } else if (replay.empty() || rho_index != next_rho - 1.0 ||
             evaluation != static_cast<double>(replay.back().size() + 1)) {
    return false;
  }
  if (!replay.back().empty() && replay.back().front().theta.size() != e.theta.size()) return false;
  replay.back().push_back(std::move(e));
  return true;
}

}  // namespace

DesignPartial read_design_partial(const std::string& path, const std::string& signature) {
  return parse_design_partial(read_input_file(path, "partial design file"), path, signature);
}

DesignPartial parse_design_partial(const std::string& text, const std::string& origin, const std::string& signature) {
  const CheckpointRows c = parse_checkpoint_rows(text, origin, "design", "design", signature, design_partial_columns());
  DesignPartial p;
  p.valid_bytes = c.header_bytes;
  for (std::size_t i = 0; i < c.rows.size(); ++i) {
    const bool read = parse_design_partial_row(c.rows[i], p.replay);
    if (!read || design_partial_row(p.replay.size() - 1, static_cast<int>(p.replay.back().size()),
                                    p.replay.back().back()) != c.rows[i] + "\n")
      throw ConfigError(
          fmt::format("{}: line {}: {}; the file is left as it is: restore the line, or delete the file to start over",
                      origin, checkpoint_line(c, i),
                      read ? "not as this design writes it (an edited value?)"
                           : "not the next evaluation of the design's columns (rho_index, evaluation, value, theta)"));
    ++p.rows;
    p.valid_bytes = c.ends[i];
  }
  return p;
}

bool design_is_certified(const PreparedDesign& design, const QDesignSummary& d) {
  return d.certified && design.file.gamma_source == "upper";
}

QDesignSummary reported_design(const PreparedDesign& design, const QDesignSummary& d) {
  QDesignSummary r = d;
  r.certified = design_is_certified(design, d);
  return r;
}

std::string design_certificate(const PreparedDesign& design, const QDesignSummary& d) {
  if (design.file.gamma_source != "upper")
    return fmt::format("none (gamma {} is not a certified upper bound)", design.file.gamma_source);
  if (d.network) return d.certified ? "certified (gamma_Q gamma_upper < 1)" : "none (gamma_Q gamma_upper >= 1)";
  return d.certified ? "certified (||Q||_inf gamma_upper < 1)" : "none (||Q||_inf gamma_upper >= 1)";
}

std::string design_family_text(const QDesignOptions& o) {
  if (o.family == DesignFamily::kNetwork)
    return fmt::format("network Q ({} tanh units, filter pole {} rad/s, inputs {})", o.network.hidden,
                       format_number(o.network.filter_pole), o.network.feedback_only ? "feedback" : "all");
  return fmt::format("{} Q of order {}", to_string(o.parameterization.structure), o.parameterization.order);
}

std::string design_q_file_text(const PreparedDesign& design, const QDesignSummary& d) {
  const QDesignOptions& o = design.sweep.design;
  const std::string comment = fmt::format(
      "dyra {} design: rho {}, {}, {} evaluations ({}, seed {})\n{}\n"
      "loop norm {} gamma = {} with gamma = {} ({}): {}\n"
      "held out: error {} against K0's {} ({:.4g} % better)",
      version(), format_number(d.rho), design_family_text(o), d.evaluations, to_string(o.method), o.seed,
      design.provenance, d.network ? "gamma_Q" : "||Q||_inf", format_number(d.loop_norm), format_number(d.gamma),
      design.file.gamma_source, design_certificate(design, d), format_number(d.test_error_design),
      format_number(d.test_error_q0), 100 * d.improvement);
  if (d.network) return network_file_text(*d.network, d.network_bound.gain, design.loaded.robot.robot.dof(), comment);
  return q_file_text(d.q, design.loaded.robot.robot.dof(), comment);
}

std::string design_csv(const PreparedDesign& design, const QDesignSweepSummary& sweep, const std::string& timestamp) {
  const DesignFile& f = design.file;
  const QDesignOptions& o = design.sweep.design;
  std::string csv =
      fmt::format("# dyra {} design '{}', written {}\n# {}\n", version(), f.name, timestamp, design.provenance);
  if (o.family == DesignFamily::kNetwork)
    csv += fmt::format("# gamma {} ({}); {}; {} from seed {}, budget {}, {} starts; q_norm is gamma_Q\n",
                       format_number(f.gamma), f.gamma_source, design_family_text(o), to_string(o.method), o.seed,
                       o.budget, o.starts);
  else
    csv +=
        fmt::format("# gamma {} ({}); {} Q of order {}, poles [{}, {}] rad/s; {} from seed {}, budget {}, {} starts\n",
                    format_number(f.gamma), f.gamma_source, to_string(o.parameterization.structure),
                    o.parameterization.order, format_number(o.parameterization.pole_min),
                    format_number(o.parameterization.pole_max), to_string(o.method), o.seed, o.budget, o.starts);
  csv += fmt::format("# v_max {} rad/s (the bounds' speed limit)\n", format_number(o.v_max));
  csv += "# test trajectories: ";
  if (f.test_trajectories.empty()) csv += "1 = " + f.trajectory;
  for (std::size_t i = 0; i < f.test_trajectories.size(); ++i)
    csv += fmt::format("{}{} = {}", i ? "; " : "", i + 1, f.test_trajectories[i]);
  csv += "\n";
  csv +=
      "rho,q_norm_limit,q_norm,loop_norm,certified,train_objective,evaluations,payload,trajectory,error_q0,"
      "error_design,error_compare,max_speed_design,verdict_design\n";
  for (const QDesignSummary& d : sweep.designs)
    for (const DesignTestRun& t : d.test)
      csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", format_number(d.rho),
                         format_number(d.rho / d.gamma), format_number(d.q_norm), format_number(d.loop_norm),
                         design_is_certified(design, d) ? "true" : "false", format_number(d.train_objective),
                         d.evaluations, format_number(t.payload), t.trajectory + 1, format_number(t.error_q0),
                         format_number(t.error_design), format_number(t.error_compare),
                         format_number(t.max_speed_design), to_string(t.verdict_design));
  return csv;
}

ReportValue design_sweep_report(const PreparedDesign& design, const QDesignSweepSummary& sweep) {
  ReportValue j = report_of(design_report_header(design));
  ReportValue list = ReportValue::list();
  for (const QDesignSummary& d : sweep.designs) {
    ReportValue e = report_of(reported_design(design, d));
    e.set("certified_for_gamma", report_value(d.certified));
    e.set("certificate", report_value(design_certificate(design, d)));
    list.items.push_back(std::move(e));
  }
  j.set("designs", list);
  j.set("chosen", sweep.chosen ? report_value(*sweep.chosen) : ReportValue{});
  return j;
}

DesignParetoPlot design_pareto_plot(const PreparedDesign& prepared, const QDesignSweepSummary& sweep) {
  const DesignFile& design = prepared.file;
  DesignParetoPlot plot;
  plot.title = design.name;
  for (const QDesignSummary& d : sweep.designs)
    plot.points.push_back({d.rho / d.gamma, d.improvement, design_is_certified(prepared, d)});
  plot.borders.push_back(
      {design.gamma, fmt::format("this design's γ_{{{}}} = {:.4g}", design.gamma_source, design.gamma)});
  for (std::size_t i = 0; i < design.reference_gammas.size(); ++i)
    plot.borders.push_back({design.reference_gammas[i],
                            fmt::format("{} = {:.4g}", design.reference_labels[i], design.reference_gammas[i])});
  if (prepared.sweep.design.compare)
    plot.compare = std::make_pair(sweep.designs.front().compare_loop_norm / design.gamma,
                                  sweep.designs.front().compare_improvement);
  return plot;
}

}  // namespace dyra
