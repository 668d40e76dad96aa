#pragma once
// A study config made ready to run, as dyra qstudy and the Python module run it (the config, K0's
// model, the robot scenario and gamma), and the text of its outputs: the tidy CSV, the best Q inside
// K_R as a Q file, the report's header, and the signature of its checkpoint.

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/fields.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/q_study_csv.hpp"
#include "dyra/io/request_options.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/io/study_file.hpp"
#include "dyra/robot/q_study.hpp"

namespace dyra {

struct PreparedStudy {
  std::string path;  // the study file
  StudyFile file;    // gamma resolved; options valid (progress, cancel and on_run are the caller's)
  Config config;
  DualYoulaModel model;
  RobotFile robot;
  RobotScenario scenario;  // valid, with its M_hat diagonal resolved
};

// Every file the study at `path` reads, for the output-path checks before anything runs.
std::vector<std::string> study_inputs(const std::string& path, const StudyFile& file);

// Loads what `file` (read from `path`) names and resolves its gamma ("upper" runs dyra certify,
// "hat" Algorithm 1). Throws ConfigError naming the file, the key and what was expected.
PreparedStudy prepare_study(const std::string& path, StudyFile file, int threads);

// The first line of the study's checkpoint: what its rows were computed for.
std::string study_partial_signature(const PreparedStudy& study);

// The runs of the study's checkpoint at `path` (read_q_study_partial), each also checked against
// what the study draws for it (completed_run_mismatch: group, threshold, order, payload, q_norm,
// loop_norm): a ConfigError names the line and the column, and the file is left as it is.
QStudyPartial read_study_checkpoint(const PreparedStudy& study, const std::string& path);

// The tidy CSV: a commented header (version, name, `timestamp`, provenance, the facts), the column
// line, one row per run.
std::string study_csv(const PreparedStudy& study, const QStudySummary& summary, const std::string& timestamp);

// The best run inside K_R as a Q file. Needs a stable run inside K_R (facts.inside > inside_unstable).
std::string study_best_q_text(const PreparedStudy& study, const QStudySummary& summary);

// What a study's report holds (dyra qstudy --json, dyra.study in Python), from one field table.
struct StudyReport {
  std::string study, study_hash, name, config, config_hash;
  double gamma = 0.0;
  std::string gamma_source;
  std::size_t runs = 0;
  std::uint64_t seed = 0;
  double nominal_payload = 0.0, nominal_error_l2 = 0.0;
  QStudyFacts facts;
  double seconds = 0.0;
  int threads = 0;
  std::string version;
};
StudyReport study_report(const PreparedStudy& study, const QStudySummary& summary);

// What the caller asks dyra qstudy for, every option listed once (bind_study_request).
struct StudyRequest {
  std::string config;             // the study file
  std::string out, plot, best_q;  // the tidy CSV (and its .partial checkpoint), the PNG, the best Q file
  int threads = 0;                // 0: all cores; the result does not depend on it
  bool force = false;             // replace existing output files
  bool resume = false;            // continue from --out's .partial
};
std::vector<BoundOption> bind_study_request(StudyRequest& request);

// dyra qstudy whole, as both front ends run it: the output paths checked before anything runs, the
// study (with `out`, every finished run is kept in OUT.partial at once, one write and fsync, so an
// interrupted study resumes with `resume` where it stopped and ends with the same CSV), and its
// outputs written once it is complete. `progress` and `cancel` are the caller's (either may be empty).
struct StudyRun {
  std::optional<PreparedStudy> prepared;
  QStudySummary summary;  // complete == false: interrupted, nothing but the checkpoint written
  std::string partial;    // the checkpoint's path (empty without `out`)
};
StudyRun run_study_request(const StudyRequest& request, OptionSpelling spelling,
                           const std::function<void(std::size_t, std::size_t)>& progress,
                           const std::atomic<bool>* cancel);
// The report as dyra qstudy prints it for a reader.
std::string study_text(const StudyRequest& request, const StudyRun& run);

template <>
struct FieldTable<StudyReport> {
  using S = StudyReport;
  static constexpr auto fields =
      std::make_tuple(field("study", &S::study, kReported), field("study_hash", &S::study_hash, kReported),
                      field("name", &S::name, kReported), field("config", &S::config, kReported),
                      field("config_hash", &S::config_hash, kReported), field("gamma", &S::gamma, kReported),
                      field("gamma_source", &S::gamma_source, kReported), field("runs", &S::runs, kReported),
                      field("seed", &S::seed, kReported), field("nominal_payload", &S::nominal_payload, kReported),
                      field("nominal_error_l2", &S::nominal_error_l2, kReported),
                      field("facts", &S::facts, kReported | kInlined), field("seconds", &S::seconds, kReported),
                      field("threads", &S::threads, kReported), field("version", &S::version, kReported));
};

}  // namespace dyra
