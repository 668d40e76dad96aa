#pragma once
// A design config made ready to run, as dyra design and the Python module run it (the config, K0's
// model, the robot scenario, the trajectories, the comparison Q and gamma, with the caller's
// overrides applied), and the text of its outputs: the chosen design's Q file and the tidy CSV.

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/fields.hpp"
#include "dyra/core/report.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/design_file.hpp"
#include "dyra/io/plot.hpp"
#include "dyra/io/request_options.hpp"
#include "dyra/io/scenario_file.hpp"
#include "dyra/robot/q_design.hpp"

namespace dyra {

// What a caller may change from the file, as dyra design's flags do.
struct DesignOverrides {
  std::optional<int> order, budget;
  std::optional<double> rho;  // replaces the file's list by this one value
  std::string method;         // empty: the file's
  std::string family;         // empty: the file's
  int threads = 0;            // 0: all cores
};

struct PreparedDesign {
  std::string path;  // the design file
  DesignFile file;   // with the overrides and the resolved gamma
  Config config;
  DualYoulaModel model;
  LoadedScenario loaded;
  QDesignSweepOptions sweep;  // valid; progress and cancel are the caller's to set
  std::string provenance;     // every file read, with its hash
};

// Every file the design at `path` reads, for the output-path checks before anything runs.
std::vector<std::string> design_inputs(const std::string& path, const DesignFile& file);

// Loads what `file` (read from `path`) names and resolves its gamma ("upper" runs dyra certify,
// "hat" Algorithm 1). Throws ConfigError naming the file, the key or flag and what was expected.
PreparedDesign prepare_design(const std::string& path, DesignFile file, const DesignOverrides& overrides);

// The checkpoint of a design in progress (OUT.partial): a signature line (what the evaluations were
// computed for: the files' hashes, gamma, every search option and the version), a column line, then
// one row per objective evaluation, "rho_index,evaluation,value,theta_1;...;theta_d", appended with
// write and fsync as each completes. Resuming replays them (QDesignSweepOptions::replay).
std::string design_partial_signature(const PreparedDesign& design);
std::string design_partial_columns();  // with its newline
std::string design_partial_row(std::size_t rho_index, int evaluation, const RecordedEvaluation& e);

struct DesignPartial {
  std::vector<std::vector<RecordedEvaluation>> replay;  // per rho index, in evaluation order
  std::size_t rows = 0;
  std::size_t valid_bytes = 0;  // up to the last complete row (a row cut short after it is dropped)
};
// Throws ConfigError when the file's signature is not `signature`, it is not a design partial, or a
// complete line is not the next evaluation as this design writes it (damage or an edit anywhere;
// the file is then left as it is). The replay itself checks each recorded point against the search's.
DesignPartial read_design_partial(const std::string& path, const std::string& signature);
DesignPartial parse_design_partial(const std::string& text, const std::string& origin, const std::string& signature);

// What a design's report starts with (dyra design --json, dyra.design in Python): the files with
// their hashes and the search, from one field table.
struct DesignReportHeader {
  std::string design, design_hash, name, config, config_hash, gamma_source, family, structure;
  int order = 0;
  std::string method;
  int budget = 0;
  std::uint64_t seed = 0;
  std::string compare_q, version;
};
DesignReportHeader design_report_header(const PreparedDesign& design);

template <>
struct FieldTable<DesignReportHeader> {
  using S = DesignReportHeader;
  static constexpr auto fields = std::make_tuple(
      field("design", &S::design, kReported), field("design_hash", &S::design_hash, kReported),
      field("name", &S::name, kReported), field("config", &S::config, kReported),
      field("config_hash", &S::config_hash, kReported), field("gamma_source", &S::gamma_source, kReported),
      field("family", &S::family, kReported), field("structure", &S::structure, kReported),
      field("order", &S::order, kReported), field("method", &S::method, kReported),
      field("budget", &S::budget, kReported), field("seed", &S::seed, kReported),
      field("compare_q", &S::compare_q, kReported), field("version", &S::version, kReported));
};

// "certified (...)" or "none (...)": whether d's K(Q) carries the small-gain certificate, which
// needs gamma to be the certified upper bound.
std::string design_certificate(const PreparedDesign& design, const QDesignSummary& d);
bool design_is_certified(const PreparedDesign& design, const QDesignSummary& d);
// A design as both front ends report it: `certified` only when the loop norm is below 1 against a
// certified gamma_upper (design_is_certified); the weaker claim, ||Q||_inf gamma < 1 for the gamma
// given, is the library's own flag, reported as `certified_for_gamma`.
QDesignSummary reported_design(const PreparedDesign& design, const QDesignSummary& d);

// The Q file of design d, its comment recording the search, the provenance and the held-out result.
std::string design_q_file_text(const PreparedDesign& design, const QDesignSummary& d);
// What the design searches over, for headers: "decentralized Q of order 1" or "network Q (6 tanh
// units, filter pole 50 rad/s, inputs all)".
std::string design_family_text(const QDesignOptions& o);

// dyra design --json and the Python dict: the header, every design (reported_design, with
// certified_for_gamma and its certificate text) and the chosen one's index (null: none).
ReportValue design_sweep_report(const PreparedDesign& design, const QDesignSweepSummary& sweep);

// The Pareto plot's data: held-out improvement against the loop norm allowed, with the gamma borders.
DesignParetoPlot design_pareto_plot(const PreparedDesign& design, const QDesignSweepSummary& sweep);

// What the caller asks dyra design for, every option listed once (bind_design_request).
struct DesignRequest {
  std::string config;            // the design file
  std::string out_q, out, plot;  // the designed Q file, the tidy CSV, the Pareto PNG
  DesignOverrides overrides;     // --order, --budget, --rho, --method, --threads
  bool force = false;            // replace existing output files
  bool resume = false;           // continue from the checkpoint (--out's, else --out-q's .partial)
};
std::vector<BoundOption> bind_design_request(DesignRequest& request);

// dyra design whole, as both front ends run it: the output paths checked before anything runs, the
// search (with out or out_q, every evaluation is kept in a .partial checkpoint at once, one write and
// fsync, so an interrupted design resumes with `resume` by replaying them and ends with the same
// files), and the outputs written once it is complete (with no design qualifying for out_q, every
// other one). `progress` and `cancel` are the caller's (either may be empty).
struct DesignRun {
  std::optional<PreparedDesign> prepared;
  QDesignSweepSummary sweep;  // complete == false: interrupted, nothing but the checkpoint written
  std::string partial;        // the checkpoint's path (empty without out and out_q)
};
DesignRun run_design_request(const DesignRequest& request, OptionSpelling spelling,
                             const std::function<void(const PreparedDesign&, std::size_t rho_index, int done,
                                                      int budget, double best)>& progress,
                             const std::atomic<bool>* cancel);
// Once the report is out: a ConfigError when out_q was asked for and no design qualified.
void check_design_q_written(const DesignRequest& request, const DesignRun& run, OptionSpelling spelling);
// The report as dyra design prints it for a reader.
std::string design_text(const DesignRequest& request, const DesignRun& run);

// The tidy CSV: a commented header (version, name, `timestamp`, provenance, the search), then one
// row per design and held-out run.
std::string design_csv(const PreparedDesign& design, const QDesignSweepSummary& sweep, const std::string& timestamp);

}  // namespace dyra
