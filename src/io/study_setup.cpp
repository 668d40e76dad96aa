#include "dyra/io/study_setup.hpp"

#include <fmt/format.h>

#include <utility>

#include "dyra/core/version.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/estimate_spec.hpp"
#include "dyra/io/gamma_source.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/q_file.hpp"
#include "dyra/io/q_study_csv.hpp"

namespace dyra {

std::vector<std::string> study_inputs(const std::string& path, const StudyFile& file) {
  return {path, file.config_path, file.model, file.trajectory};
}

PreparedStudy prepare_study(const std::string& path, StudyFile file, int threads) {
  Config config = load_config(file.config_path);
  config.require_manipulator("a Q study (the robot closes the loop)");
  DualYoulaModel model = config.make_model();
  RobotFile robot = load_robot_file(file.model);
  const int n = robot.robot.dof();
  if (config.plant.dof != n)
    throw ConfigError(fmt::format("{}: study.config {} has model.dof = {}, the robot {} has {} joints", path,
                                  config.path, config.plant.dof, file.model, n));
  QStudyOptions& o = file.options;
  RobotScenario scenario;
  scenario.unloaded = robot.robot;
  scenario.estimate = parse_estimate(file.estimate, robot);
  scenario.reference = load_trajectory_toml(file.trajectory, n);
  scenario.coulomb_smoothing = file.coulomb_smoothing;
  scenario.payload_offset = scenario.estimate.payload ? scenario.estimate.payload->offset : robot.payload_offset;
  if (!scenario.estimate.payload && !robot.has_payload && (o.payload_min != 0.0 || o.payload_max != 0.0))
    throw ConfigError(
        fmt::format("{}: study.payload: the model {} has no [payload] block to say where it sits", path, file.model));
  if (!scenario.estimate.payload && robot.has_payload && !(o.payload_max > 0.0))
    o.payload_min = o.payload_max = robot.payload_mass;
  scenario.x0 = Vector::Zero(2 * n);
  if (file.q0 && file.q0->size() != n)
    throw ConfigError(fmt::format("{}: scenario.q0: {} values, expected {}", path, file.q0->size(), n));
  if (file.qdot0 && file.qdot0->size() != n)
    throw ConfigError(fmt::format("{}: scenario.qdot0: {} values, expected {}", path, file.qdot0->size(), n));
  scenario.x0.head(n) = file.q0 ? *file.q0 : scenario.reference.q0;
  if (file.qdot0) scenario.x0.tail(n) = *file.qdot0;
  o.simulation.duration = file.duration.value_or(scenario.reference.duration);
  scenario.payload = o.payload_min;
  std::string error;
  if (!scenario.IsValid(&error)) throw ConfigError(fmt::format("{}: {}", path, error));
  scenario.diagonal = resolve_diagonal(scenario.truth(), scenario.estimate);

  if (file.gamma_source != "given") file.gamma = resolve_gamma(file.gamma_source, model, config, path);
  o.gamma = file.gamma;
  o.threads = threads;
  if (!o.IsValid(&error)) throw ConfigError(fmt::format("{}: {}", path, error));
  return PreparedStudy{
      path, std::move(file), std::move(config), std::move(model), std::move(robot), std::move(scenario)};
}

std::string study_partial_signature(const PreparedStudy& study) {
  const StudyFile& f = study.file;
  return fmt::format("# dyra qstudy partial: study {} config {} gamma {} seed {} runs {} version {}", f.hash,
                     study.config.hash, format_number(f.gamma), f.options.seed, f.options.runs(), version());
}

QStudyPartial read_study_checkpoint(const PreparedStudy& study, const std::string& path) {
  const QStudyPartial p = read_q_study_partial(path, study_partial_signature(study), study.file.options.v_max);
  std::vector<std::size_t> line_of(study.file.options.runs(), 0);  // 0: not yet seen
  for (std::size_t k = 0; k < p.runs.size(); ++k) {
    const QStudyRun& r = p.runs[k];
    if (r.run >= study.file.options.runs())
      throw ConfigError(
          fmt::format("{}: line {}: run {} is not one of the study's {} runs; the file is left as it is: "
                      "restore the line, or delete the file to start over",
                      path, p.lines[k], r.run, study.file.options.runs()));
    if (const std::string why = completed_run_mismatch(study.model, study.file.options, r); !why.empty())
      throw ConfigError(
          fmt::format("{}: line {}: run {} has {}; the file is left as it is: restore the line, or "
                      "delete the file to start over",
                      path, p.lines[k], r.run, why));
    if (line_of[r.run] != 0)
      throw ConfigError(
          fmt::format("{}: line {}: run {} is already on line {}; the file is left as it is: restore "
                      "the line, or delete the file to start over",
                      path, p.lines[k], r.run, line_of[r.run]));
    line_of[r.run] = p.lines[k];
  }
  return p;
}

std::string study_csv(const PreparedStudy& study, const QStudySummary& s, const std::string& timestamp) {
  const StudyFile& study_file = study.file;
  const QStudyOptions& o = study_file.options;
  const QStudyFacts& f = s.facts;
  std::string csv = fmt::format("# dyra {} qstudy '{}', written {}\n", version(), study_file.name, timestamp);
  csv += fmt::format("# study {} (fnv1a {}); config {} (hash {}); model {} (fnv1a {}); estimate '{}'; trajectory {}\n",
                     study.path, study_file.hash, study.config.path, study.config.hash, study_file.model,
                     study.robot.hash, study_file.estimate, study_file.trajectory);
  csv += fmt::format("# gamma {} ({}), seed {}, {} runs = {} thresholds x {}, order [{}, {}], payload [{}, {}] kg\n",
                     format_number(study_file.gamma), study_file.gamma_source, o.seed, o.runs(), o.thresholds.size(),
                     o.runs_per_threshold, o.order_min, o.order_max, format_number(o.payload_min),
                     format_number(o.payload_max));
  csv += fmt::format("# ts {} s ({} controller), T {} s, Q_ff = 0; K0 at the nominal payload {} kg: error_l2 {}\n",
                     format_number(o.simulation.ts), o.simulation.continuous_controller ? "continuous" : "discrete",
                     format_number(o.simulation.duration), format_number(s.nominal_payload),
                     format_number(s.nominal_error_l2));
  csv += fmt::format(
      "# facts: inside K_R {} (unstable {}, worse than Q = 0 {}, best improvement {}); outside {} (unstable {}, "
      "better {}); first unstable loop norm {}\n",
      f.inside, f.inside_unstable, f.inside_worse, format_number(f.inside_best_improvement), f.outside,
      f.outside_unstable, f.outside_better, format_number(f.first_unstable_loop_norm));
  csv += q_study_columns();
  for (const QStudyRun& r : s.runs) csv += q_study_row(r, o.v_max);
  return csv;
}

std::string study_best_q_text(const PreparedStudy& study, const QStudySummary& s) {
  const StudyFile& file = study.file;
  const QStudyFacts& f = s.facts;
  const YoulaParameter q = study_parameter(study.model, file.options, f.best_inside_run);
  return q_file_text(
      q, study.robot.robot.dof(),
      fmt::format("dyra {} qstudy {}: run {}, the best K(Q) inside K_R ({:.4g} % better than Q = 0)\n"
                  "loop norm ||Q||_inf gamma = {} with gamma = {} ({})",
                  version(), study.path, f.best_inside_run, 100 * f.inside_best_improvement,
                  format_number(s.runs[f.best_inside_run].loop_norm), format_number(file.gamma), file.gamma_source));
}

StudyReport study_report(const PreparedStudy& study, const QStudySummary& s) {
  StudyReport r;
  r.study = study.path;
  r.study_hash = study.file.hash;
  r.name = study.file.name;
  r.config = study.config.path;
  r.config_hash = study.config.hash;
  r.gamma = study.file.gamma;
  r.gamma_source = study.file.gamma_source;
  r.runs = s.runs.size();
  r.seed = study.file.options.seed;
  r.nominal_payload = s.nominal_payload;
  r.nominal_error_l2 = s.nominal_error_l2;
  r.facts = s.facts;
  r.seconds = s.seconds;
  r.threads = s.threads;
  r.version = version();
  return r;
}

}  // namespace dyra
