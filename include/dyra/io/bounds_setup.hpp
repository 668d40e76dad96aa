#pragma once
// dyra bounds made ready to run, as the CLI and the Python module run it (the robot file, the
// estimate, the true robot it is compared with, the options), the run itself (a bound that is not a
// finite number is an error, never a result), and the text of its outputs: a ready-to-run dyra
// config and the tightest bound's envelope as a tidy CSV beside its plot.

#include <optional>
#include <string>
#include <vector>

#include "dyra/core/report.hpp"
#include "dyra/io/plot.hpp"
#include "dyra/io/request_options.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/robot/bounds.hpp"
#include "dyra/robot/proven_bounds.hpp"

namespace dyra {

// What the caller asks dyra bounds for: every option, listed once in bounds_request_options() (joints
// 1-based). The initializers are the defaults.
struct BoundsRequest {
  std::string model, estimate;
  UrdfChain chain;              // --root, --tip, --freeze (urdf_chain_options)
  std::optional<double> v_max;  // absent: from the model's velocity limits
  std::string trajectory;       // empty: every configuration with ||q'|| <= v_max
  std::string psi_method = "tightest-minv", structure = "revolute";
  std::vector<int> psi_joints, psi_velocities;
  int points = 1 << 14, starts = 8;
  int radii = BoundsOptions{}.radii;
  double kp = 1000.0;
  std::optional<double> kd;  // absent: 2 sqrt(kp), critical damping of the double integrator
  std::string name, emit_config, plot;
  std::string proven = "off";
  double gap = 0.01, proven_seconds = 900.0;
  long proven_boxes = 4000000;
  int threads = 0;
  bool force = false;  // replace existing --emit-config and --plot files
};
const RequestOptions<BoundsRequest>& bounds_request_options();
// The request's options and its chain's, bound to `request`, as a front end fills them.
std::vector<BoundOption> bind_bounds_request(BoundsRequest& request);

struct PreparedBounds {
  RobotFile robot;
  Estimate estimate;
  RobotDescription truth;  // bounds_truth(robot, estimate)
  BoundsOptions options;   // valid
  std::string v_max_source;
};

// The files the request reads, for the output-path checks before anything runs.
std::vector<std::string> bounds_inputs(const BoundsRequest& request);

// Throws ConfigError naming the file, the flag or keyword (as `spelling` spells it) and what was
// expected.
PreparedBounds prepare_bounds(const BoundsRequest& request, OptionSpelling spelling);

// compute_bounds on the prepared robot; an estimate the searches reject is a ConfigError naming the
// model and the estimate, and a bound that comes out as inf or NaN a std::runtime_error.
BoundsSummary compute_bounds(const PreparedBounds& bounds);

// prove_bounds on the prepared robot for the searched summary; options the proven path does not cover
// (a trajectory, general structure, some velocities) and bad budgets are ConfigErrors naming them.
ProvenBoundsSummary prove_bounds(const PreparedBounds& bounds, const BoundsSummary& searched,
                                 const ProvenBoundsOptions& options);

// Whether the proven path runs: "on", "off", or "auto" (on for at most 3 joints and a whole-workspace
// search it covers). Throws ConfigError for "on" with options it does not cover.
bool proven_bounds_wanted(const PreparedBounds& bounds, const std::string& mode, const std::string& flag);

// dyra bounds whole, as both front ends run it: the output paths checked before anything runs, the
// search, the proof when `request.proven` asks for it (`hooks` gives its cancel flag and progress), and
// the --emit-config and --plot files written. Interrupted (proven.cancelled): the files are written,
// their proven values hold but stopped above the gap.
struct BoundsRun {
  PreparedBounds prepared;
  BoundsSummary searched;
  ProvenBoundsSummary proven;
  double kd = 0.0;      // as used
  std::string command;  // the dyra bounds command line that reproduces this run
};
BoundsRun run_bounds_request(const BoundsRequest& request, OptionSpelling spelling,
                             const ProvenBoundsOptions& hooks = {});

// dyra bounds --json and the Python dict: one report.
ReportValue bounds_report(const BoundsRequest& request, const BoundsRun& run);
// The report as dyra bounds prints it for a reader.
std::string bounds_text(const BoundsRequest& request, const BoundsRun& run);

// A dyra config with the bounds, PD gains (kp, kd) and the paper's sampling level; its comments
// record the model with its hash, the estimate, where each bound is attained and `rerun`, the
// command that reproduces it. `name` empty: "<robot> <inner loop>".
// With `proven` (run), the config holds the proven alpha_M and alpha_Psi and its header says so;
// without, the searched ones, marked as searched.
std::string bounds_config_text(const PreparedBounds& bounds, const BoundsSummary& s, double kp, double kd,
                               const std::string& name, const std::string& rerun,
                               const ProvenBoundsSummary* proven = nullptr);

// The tightest bound (on ||n_tilde||, or on ||M^-1 n_tilde|| for tightest-minv) with its envelope,
// and for ||n_tilde|| the A1 and Table C1 lines beside it; and the envelope as a tidy CSV
// (quantity, x_norm, largest_value) with the version, model, hash and estimate in its header.
AffineBoundPlot bounds_plot(const PreparedBounds& bounds, const BoundsSummary& s);
std::string bounds_envelope_csv(const PreparedBounds& bounds, const BoundsSummary& s);

// Where the payload of the prepared bounds sits and what it weighs, for the report: "payload 0 .. 0.5
// kg (the controller's 0.25 kg), a point mass at [0, 0, 0.05] m in the frame of joint 'wrist_3_joint'
// (link 'wrist_3_link')"; empty when there is none.
std::string payload_text(const PreparedBounds& bounds);

// How the config's comments and dyra bounds' report print a witness configuration ("[0.1000, -2.0000]")
// and a 0-based joint list (as 1-based "[1, 3]").
std::string vector_text(const Vector& v);
std::string joints_text(const std::vector<int>& joints);

}  // namespace dyra
