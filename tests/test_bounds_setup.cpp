// dyra bounds made ready to run (the CLI's and the Python module's one preparation), and the text of
// its outputs: the emitted config reads back to the bounds and gains it was written with, the CSV
// holds the envelope.

#include <gtest/gtest.h>

#include <string>

#include "dyra/io/bounds_setup.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/input_error.hpp"
#include "scratch_files.hpp"

namespace dyra {
namespace {

using testing::source_path;

BoundsRequest elbow_request() {
  BoundsRequest r;
  r.model = source_path("models/elbow.toml");
  r.estimate = "AID:" + source_path("models/elbow_aid_estimate.toml");
  r.v_max = 5.1;
  r.points = 256;
  r.starts = 1;
  return r;
}

std::string error_of(const BoundsRequest& request, OptionSpelling names) {
  try {
    prepare_bounds(request, names);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(BoundsSetup, TheEmittedConfigReadsBackToTheBoundsAndGains) {
  const PreparedBounds prepared = prepare_bounds(elbow_request(), OptionSpelling::kFlag);
  EXPECT_EQ(prepared.options.v_max, 5.1);
  EXPECT_EQ(prepared.truth.dof(), 2);
  const BoundsSummary s = compute_bounds(prepared);
  ASSERT_GT(s.alpha_M.value, 0.0);
  ASSERT_GT(s.alpha_Psi, 0.0);
  const std::string text = bounds_config_text(prepared, s, 1000.0, 63.3, "", "dyra bounds ...");
  const Config c = parse_config(text, "emitted.toml");
  EXPECT_EQ(c.bounds.alpha_M(), s.alpha_M.value);  // format_number round-trips exactly
  EXPECT_EQ(c.bounds.alpha_Psi(), s.alpha_Psi);
  EXPECT_NE(text.find("# Rerun: dyra bounds ..."), std::string::npos);
  EXPECT_NE(text.find(prepared.robot.hash), std::string::npos);
  EXPECT_NO_THROW(c.make_model());

  const std::string csv = bounds_envelope_csv(prepared, s);
  const AffineBound& tight = s.tightest_minv;  // the default psi_method
  std::size_t rows = 0;
  for (char ch : csv.substr(csv.find("quantity,x_norm,largest_value\n"))) rows += ch == '\n';
  EXPECT_EQ(rows, tight.envelope.size() + 1);
  const AffineBoundPlot plot = bounds_plot(prepared, s);
  ASSERT_EQ(plot.lines.size(), 1u);  // tightest-minv: no A1 or Table C1 line (they bound ||n_tilde||)
  EXPECT_EQ(plot.lines[0].alpha0, tight.alpha0);
}

TEST(BoundsSetup, MessagesNameTheCallersFlagOrKeyword) {
  BoundsRequest both = elbow_request();
  both.trajectory = source_path("models/elbow_trajectory.toml");
  EXPECT_NE(error_of(both, OptionSpelling::kFlag).find("--vmax and --trajectory: give one"), std::string::npos);
  EXPECT_NE(error_of(both, OptionSpelling::kKeyword).find("v_max and trajectory: give one"), std::string::npos);
  BoundsRequest method = elbow_request();
  method.psi_method = "loose";
  EXPECT_NE(error_of(method, OptionSpelling::kFlag).find("--psi-method 'loose': expected"), std::string::npos);
  BoundsRequest joints = elbow_request();
  joints.psi_joints = {1, 1};
  EXPECT_NE(error_of(joints, OptionSpelling::kFlag).find("psi_joints: joint 1 listed twice"), std::string::npos);
  joints.psi_joints = {0};
  EXPECT_NE(error_of(joints, OptionSpelling::kFlag).find("joint 0 outside 1..2"), std::string::npos);
}

}  // namespace
}  // namespace dyra
