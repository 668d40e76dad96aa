// A design file made ready to run (dyra design's and the Python module's one preparation), and the
// text of its outputs: the Q file reads back to the design's Q, the CSV has one row per held-out run.

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "dyra/io/design_setup.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/q_file.hpp"
#include "scratch_files.hpp"

namespace dyra {
namespace {

using testing::source_path;
using testing::write_scratch;

std::string design_text(const std::string& extra) {
  return "[design]\nname = \"setup\"\nconfig = \"" + source_path("configs/p560.toml") +
         "\"\ngamma = 0.1137\norder = 0\nbudget = 4\nstarts = 2\ntrain_payloads = [0.6]\n"
         "test_payloads = [0.9, 1.2]\n" +
         extra + "[scenario]\nmodel = \"" + source_path("models/p560.toml") +
         "\"\nestimate = \"payload:min=0.5,max=1.5\"\ntrajectory = \"" + source_path("models/p560_trajectory.toml") +
         "\"\nduration = 0.3\n";
}

TEST(DesignSetup, OverridesReplaceTheFilesValuesAndTheInputsListEveryFileRead) {
  const std::string extra_trajectory = source_path("models/p560_trajectory.toml");
  const std::string path =
      write_scratch("setup_overrides.toml", design_text("train_trajectories = [\"" + extra_trajectory +
                                                        "\"]\ntest_trajectories = [\"" + extra_trajectory + "\"]\n"));
  DesignFile file = load_design_file(path);
  const std::vector<std::string> inputs = design_inputs(path, file);
  EXPECT_EQ(inputs.front(), path);
  EXPECT_EQ(inputs.size(), 6u);  // the design, its config, model, trajectory, training and test trajectory
  EXPECT_EQ(inputs[1], source_path("configs/p560.toml"));

  DesignOverrides overrides;
  overrides.order = 2;
  overrides.budget = 9;
  overrides.rho = 0.5;
  overrides.method = "global";
  overrides.threads = 1;
  const PreparedDesign d = prepare_design(path, std::move(file), overrides);
  EXPECT_EQ(d.sweep.design.parameterization.order, 2);
  EXPECT_EQ(d.sweep.design.budget, 9);
  EXPECT_EQ(d.sweep.rho, std::vector<double>{0.5});
  EXPECT_STREQ(to_string(d.sweep.design.method), "global");
  EXPECT_EQ(d.sweep.design.threads, 1);
  EXPECT_EQ(d.sweep.design.gamma, 0.1137);
  EXPECT_EQ(d.sweep.design.train_trajectories.size(), 1u);
  EXPECT_EQ(d.sweep.design.test_trajectories.size(), 1u);
  EXPECT_DOUBLE_EQ(d.sweep.design.simulation.duration, 0.3);
  std::string error;
  EXPECT_TRUE(d.sweep.IsValid(&error)) << error;
  EXPECT_NE(d.provenance.find(d.file.hash), std::string::npos) << d.provenance;
  EXPECT_NE(d.provenance.find(d.loaded.robot.hash), std::string::npos) << d.provenance;
  EXPECT_EQ(design_certificate(d, QDesignSummary{}), "none (gamma given is not a certified upper bound)");
}

// design.v_max was documented in design_file.hpp and refused as an unknown key.
TEST(DesignSetup, VMaxIsAKeyOfTheDesignFile) {
  const DesignFile file = load_design_file(write_scratch("setup_vmax.toml", design_text("v_max = 5.0\n")));
  EXPECT_EQ(file.options.v_max, 5.0);
}

// gamma = nan said "expected a string" (the number's error swallowed, then the string's raised).
TEST(DesignSetup, AGammaThatIsNeitherANumberNorANameQuotesItsValue) {
  for (const auto& [value, expected] : std::vector<std::pair<std::string, std::string>>{
           {"nan", "key 'design.gamma' = nan: expected a finite number > 0, \"upper\" (certify) or \"hat\""},
           {"true", "key 'design.gamma' = true: expected a finite number > 0"},
           {"\"upperr\"", "key 'design.gamma' = \"upperr\": expected a number > 0, \"upper\" (certify) or \"hat\""},
           {"-1.0", "key 'design.gamma' = -1.0: expected a number > 0"}}) {
    std::string text = design_text("");
    text.replace(text.find("gamma = 0.1137"), 14, "gamma = " + value);
    try {
      load_design_file(write_scratch("setup_gamma.toml", text));
      ADD_FAILURE() << "accepted gamma = " << value;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

TEST(DesignSetup, BadOverridesAndValuesAreNamed) {
  const std::string path = write_scratch("setup_bad.toml", design_text(""));
  DesignOverrides bad_method;
  bad_method.method = "annealing";
  try {
    prepare_design(path, load_design_file(path), bad_method);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--method annealing: expected"), std::string::npos) << e.what();
  }
  DesignOverrides uncertified;
  uncertified.rho = 1.5;
  try {
    prepare_design(path, load_design_file(path), uncertified);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": design:"), std::string::npos) << e.what();
  }
}

TEST(DesignSetup, TheQFileReadsBackToTheDesignsQAndTheCsvHasARowPerHeldOutRun) {
  const std::string path = write_scratch("setup_run.toml", design_text("rho = [0.5, 0.9]\n"));
  DesignOverrides overrides;
  overrides.threads = 1;
  const PreparedDesign d = prepare_design(path, load_design_file(path), overrides);
  const QDesignSweepSummary sweep = design_q_sweep(d.model, d.loaded.scenario, d.sweep);
  ASSERT_TRUE(sweep.complete);
  ASSERT_TRUE(sweep.chosen.has_value());
  const QDesignSummary& chosen = sweep.designs[*sweep.chosen];
  const QFile back = parse_q_file(design_q_file_text(d, chosen), "q text", d.model);
  EXPECT_EQ(back.q.system.A, chosen.q.system.A);
  EXPECT_EQ(back.q.system.D, chosen.q.system.D);

  const std::string csv = design_csv(d, sweep, "2026-01-01T00:00:00Z");
  EXPECT_EQ(csv.rfind("# dyra ", 0), 0u);
  EXPECT_NE(csv.find("written 2026-01-01T00:00:00Z"), std::string::npos);
  EXPECT_NE(csv.find(d.provenance), std::string::npos);
  const std::string columns = "rho,q_norm_limit,q_norm,loop_norm,certified,";
  const std::size_t header = csv.find(columns);
  ASSERT_NE(header, std::string::npos);
  std::size_t rows = 0;
  for (std::size_t at = csv.find('\n', header) + 1; at < csv.size(); at = csv.find('\n', at) + 1) {
    ++rows;
    EXPECT_TRUE(csv.compare(at, 4, "0.5,") == 0 || csv.compare(at, 4, "0.9,") == 0) << csv.substr(at, 40);
    EXPECT_NE(csv.find(",false,", at), std::string::npos);  // gamma is given: no certificate
  }
  EXPECT_EQ(rows, 2u * 2u);  // two rho, two held-out payloads each
}

// The checkpoint's rows read back exactly; a torn or inconsistent row ends what is kept; another
// design's signature is refused.
TEST(DesignSetup, ThePartialFileReadsBackItsRowsDropsATornOneAndRefusesAnyOtherDamage) {
  const std::string path = write_scratch("setup_partial.toml", design_text("rho = [0.5, 0.9]\n"));
  const PreparedDesign d = prepare_design(path, load_design_file(path), DesignOverrides{});
  const std::string signature = design_partial_signature(d);
  EXPECT_NE(signature.find(d.file.hash), std::string::npos);
  const RecordedEvaluation a{{0.1, -1.0 / 3.0, 1e-300}, 0.912259356779995};
  const RecordedEvaluation b{{-0.75, 2.0 / 3.0, 0.0}, 1.0};
  std::string text = signature + "\n" + design_partial_columns() + design_partial_row(0, 1, a) +
                     design_partial_row(0, 2, b) + design_partial_row(1, 1, a);
  const std::size_t consistent = text.size();
  const std::string partial = write_scratch("setup.partial", text + "1,2,0.5,1;2");  // torn: no newline
  const DesignPartial p = read_design_partial(partial, signature);
  ASSERT_EQ(p.replay.size(), 2u);
  ASSERT_EQ(p.replay[0].size(), 2u);
  ASSERT_EQ(p.replay[1].size(), 1u);
  EXPECT_EQ(p.rows, 3u);
  EXPECT_EQ(p.valid_bytes, consistent);
  EXPECT_EQ(p.replay[0][0].theta, a.theta);
  EXPECT_EQ(p.replay[0][0].value, a.value);
  EXPECT_EQ(p.replay[0][1].theta, b.theta);
  EXPECT_EQ(p.replay[1][0].value, a.value);

  // A complete row that is not the next evaluation, garbage, a blank line or an edited spelling of a
  // number, anywhere: an error naming the line (the reader never decides to cut it).
  const std::string head = signature + "\n" + design_partial_columns() + design_partial_row(0, 1, a);
  const struct {
    std::string text, expect;
  } damaged[] = {
      {text + design_partial_row(1, 3, b), "line 6: not the next evaluation"},
      {head + "garbage\n" + design_partial_row(0, 2, b), "line 4: not the next evaluation"},
      {head + "\n" + design_partial_row(0, 2, b), "line 4: not the next evaluation"},
      {head + std::string("0,2,1.0,-0.75;0.6666666666666666;0\n"), "line 4: not as this design writes it"},
  };
  for (const auto& c : damaged) {
    const std::string file = write_scratch("setup_damaged.partial", c.text);
    try {
      read_design_partial(file, signature);
      ADD_FAILURE() << "accepted: " << c.expect;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
    }
  }

  const std::string other = write_scratch("setup_other.partial", "# dyra design partial: another\n");
  try {
    read_design_partial(other, signature);
    ADD_FAILURE() << "another design's partial file was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("written for another design run"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dyra
