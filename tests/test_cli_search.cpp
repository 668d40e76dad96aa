// dyra refine, margin, certify and gamma --bracket end to end: JSON contracts, witnesses replayed
// by eval, and the bracket in the table.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_fixture.hpp"
#include "cli_sweep_fixture.hpp"
#include "sanitizers.hpp"

namespace {

TEST(CliRefine, JsonContractAndTheWitnessReproducesUnderEval) {
  const std::string delta = (scratch_dir() / "refine_delta.txt").string();
  const CliRun r = run("refine --config " + config("elbow_aid") + " --samples 2000 --json --out-delta " + delta);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"gamma_mc", "gamma_lower", "destabilizing", "max_real_part", "peak_frequency", "delta_file",
                          "evaluations", "seconds", "seed", "version"})
    EXPECT_TRUE(j.contains(key)) << key;
  ASSERT_FALSE(j["destabilizing"].get<bool>());
  EXPECT_GE(j["gamma_lower"].get<double>(), j["gamma_mc"].get<double>());
  EXPECT_LT(j["max_real_part"].get<double>(), 0.0);
  EXPECT_EQ(j["delta_file"], delta);
  const CliRun e = run("eval --config " + config("elbow_aid") + " --delta " + delta + " --json");
  ASSERT_EQ(e.status, 0) << e.err;
  const auto ej = nlohmann::json::parse(e.out);
  EXPECT_EQ(ej["hinf"], j["gamma_lower"]);  // the same computation on the same bits
  EXPECT_TRUE(ej["within_bounds"].get<bool>());
}

TEST(CliRefine, DestabilizingWitnessIsReportedAsInfAndEvalAgrees) {
  const std::string delta = (scratch_dir() / "refine_unstable.txt").string();
  const std::string args =
      " --config " + config("elbow_aid") + " --set uncertainty.alpha_M=0.9 --set uncertainty.alpha_Psi=0";
  const CliRun r = run("refine" + args + " --samples 300 --json --out-delta " + delta);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["destabilizing"].get<bool>());
  EXPECT_EQ(j["gamma_lower"], "inf");
  EXPECT_EQ(j["gamma_mc"].is_number(), true) << "300 samples miss the instability";
  EXPECT_GT(j["max_real_part"].get<double>(), 0.0);
  const CliRun e = run("eval" + args + " --delta " + delta + " --json");
  ASSERT_EQ(e.status, 0) << e.err;
  const auto ej = nlohmann::json::parse(e.out);
  EXPECT_FALSE(ej["stable"].get<bool>());
  EXPECT_TRUE(ej["within_bounds"].get<bool>());
}

TEST(CliMargin, PlanarElbowMarginsAndTheirWitness) {
  const std::string delta = (scratch_dir() / "margin_delta.txt").string();
  const CliRun r = run("margin --config " + config("elbow_aid") +
                       " --set uncertainty.alpha_Psi=0 --axis uncertainty.alpha_M --json --out-delta " + delta);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "bracketed");
  const double lower = j["lower"].get<double>(), upper = j["upper"].get<double>();
  EXPECT_LE(upper - lower, 1e-4 * upper);
  EXPECT_LE(lower, 0.866192);  // the eigenvalue-disk bound 0.8661909 (tests/test_refine.cpp)
  EXPECT_GE(upper, 0.866190);
  EXPECT_TRUE(j["lower_certified"].get<bool>()) << "the lower end is proven robustly stable";
  const CliRun e = run("eval --config " + config("elbow_aid") + " --set uncertainty.alpha_Psi=0" +
                       j["eval_overrides"].get<std::string>() + " --delta " + delta + " --json");
  ASSERT_EQ(e.status, 0) << e.err;
  const auto ej = nlohmann::json::parse(e.out);
  EXPECT_FALSE(ej["stable"].get<bool>());
  EXPECT_TRUE(ej["within_bounds"].get<bool>());

  const CliRun psi = run("margin --config " + config("elbow_aid") +
                         " --set uncertainty.alpha_M=0 --axis uncertainty.alpha_Psi --json");
  ASSERT_EQ(psi.status, 0) << psi.err;
  const auto pj = nlohmann::json::parse(psi.out);
  EXPECT_LE(pj["lower"].get<double>(), 63.3);  // Kd: the Lyapunov bound and a diagonal witness meet
  EXPECT_GE(pj["upper"].get<double>(), 63.3);
}

TEST(CliMargin, NothingFoundUpToTheEndIsSaidPlainly) {
  // Below the elbow's margin 0.866 the scaled small-gain test proves robust stability...
  const CliRun proven = run("margin --config " + config("elbow_aid") +
                            " --set uncertainty.alpha_Psi=0 --axis uncertainty.alpha_M --to 0.5");
  ASSERT_EQ(proven.status, 0) << proven.err;
  EXPECT_NE(proven.out.find("none found up to 0.5"), std::string::npos) << proven.out;
  EXPECT_NE(proven.out.find("proven"), std::string::npos) << proven.out;
  // ... at 2.5 times the AID bounds (margin 2.53) it cannot: then it is only a search result.
  const CliRun searched = run("margin --config " + config("elbow_aid") + " --axis uncertainty.scale --to 2.5 --json");
  ASSERT_EQ(searched.status, 0) << searched.err;
  const auto j = nlohmann::json::parse(searched.out);
  EXPECT_EQ(j["status"], "not_found");
  EXPECT_FALSE(j["lower_certified"].get<bool>());
  EXPECT_GE(j["lower_certificate_value"].get<double>(), 1.0);
  const CliRun human = run("margin --config " + config("elbow_aid") + " --axis uncertainty.scale --to 2.5");
  EXPECT_NE(human.out.find("not a proof"), std::string::npos) << human.out;
}

TEST(CliMargin, BadAxesAndRangesAreErrors) {
  const CliRun text_key = run("margin --config " + config("elbow_aid") + " --axis model.structure");
  EXPECT_EQ(text_key.status, 2);
  EXPECT_NE(text_key.err.find("model.structure"), std::string::npos) << text_key.err;
  EXPECT_NE(text_key.err.find("numeric config key"), std::string::npos) << text_key.err;
  const CliRun unknown = run("margin --config " + config("elbow_aid") + " --axis uncertainty.alpha");
  EXPECT_EQ(unknown.status, 2);
  const CliRun reversed =
      run("margin --config " + config("elbow_aid") + " --axis uncertainty.alpha_M --from 1 --to 0.5");
  EXPECT_EQ(reversed.status, 2);
  EXPECT_NE(reversed.err.find("to"), std::string::npos) << reversed.err;
  const CliRun negative = run("margin --config " + config("elbow_aid") + " --axis uncertainty.alpha_M --from -1");
  EXPECT_EQ(negative.status, 2);
  EXPECT_NE(negative.err.find("uncertainty.alpha_M"), std::string::npos) << negative.err;
  const CliRun gain = run("margin --config " + config("elbow_aid") + " --axis controller.Kp --from -5 --to 10");
  EXPECT_EQ(gain.status, 2);
}

TEST(CliCertify, JsonContractAndNoCertificateCase) {
  const CliRun r = run("certify --config " + config("elbow_aid") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"gamma_upper", "q_bound_certified", "scalings", "hinf_scaled", "evaluations", "seconds",
                          "status", "version", "config_hash"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["status"], "certified");
  EXPECT_LT(j["hinf_scaled"].get<double>(), 1.0);
  EXPECT_NEAR(j["q_bound_certified"].get<double>() * j["gamma_upper"].get<double>(), 1.0, 1e-12);
  EXPECT_GT(j["scalings"]["d_M"].get<double>(), 0.0);
  const CliRun sid = run("certify --config " + config("elbow_sid") + " --json");
  ASSERT_EQ(sid.status, 0) << sid.err;
  const auto sj = nlohmann::json::parse(sid.out);
  EXPECT_EQ(sj["gamma_upper"], "inf");
  EXPECT_EQ(sj["q_bound_certified"], 0.0);
  const CliRun human = run("certify --config " + config("elbow_sid"));
  EXPECT_NE(human.out.find("no scaled small-gain certificate"), std::string::npos) << human.out;
}

TEST(CliBracket, OrdersTheThreeBoundsAndExplainsThem) {
  const CliRun r = run("gamma --bracket --config " + config("elbow_aid") + " --samples 3000 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const double lower = j["gamma_lower"].get<double>(), hat = j["gamma_hat"].get<double>(),
               upper = j["gamma_upper"].get<double>();
  EXPECT_LE(hat, lower);
  EXPECT_LE(lower, upper);
  EXPECT_EQ(j["unstable"], 0);
  EXPECT_EQ(j["unstable_fraction_ci95"][0], 0.0);
  EXPECT_GT(j["unstable_fraction_ci95"][1].get<double>(), 0.0);
  const CliRun human = run("gamma --bracket --config " + config("elbow_sid") + " --samples 3000");
  ASSERT_EQ(human.status, 0) << human.err;
  for (const char* phrase :
       {"gamma_lower", "gamma_hat", "gamma_upper", "Clopper-Pearson", "certified", "probabilistic"})
    EXPECT_NE(human.out.find(phrase), std::string::npos) << phrase << "\n" << human.out;
}

TEST(CliBracket, TableAddsTheBracketAndKeepsAlgorithm1sColumns) {
  static const auto dir = scratch_dir();
  const std::string plain = (dir / "table_plain.csv").string(), bracketed = (dir / "table_bracket.csv").string();
  const std::string configs = config("elbow_pfl") + " " + config("elbow_aid") + " " + config("elbow_sid");
  const std::string samples = " --samples " + std::to_string(sanitizer_scaled(3000));
  ASSERT_EQ(run("table " + configs + samples + " --out " + plain).status, 0);
  const CliRun r = run("table " + configs + samples + " --bracket --out " + bracketed);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* column : {"gamma_lower", "gamma_hat", "gamma_upper", "||Q||< cert"})
    EXPECT_NE(r.out.find(column), std::string::npos) << column << "\n" << r.out;
  const auto a = csv_rows(plain), b = csv_rows(bracketed);
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), 4u);
  ASSERT_EQ(b[0].size(), a[0].size() + 3);
  EXPECT_EQ(b[0][a[0].size()], "gamma_lower");
  EXPECT_EQ(b[0][a[0].size() + 1], "gamma_upper");
  EXPECT_EQ(b[0][a[0].size() + 2], "q_bound_certified");
  const std::size_t seconds = a[0].size() - 1;
  for (std::size_t row = 0; row < a.size(); ++row)
    for (std::size_t k = 0; k < seconds; ++k) EXPECT_EQ(a[row][k], b[row][k]) << a[0][k] << " row " << row;
  // The AID row's bounds are gamma --bracket's, to the last bit.
  const auto j =
      nlohmann::json::parse(run("gamma --bracket --config " + config("elbow_aid") + samples + " --json").out);
  EXPECT_EQ(std::stod(b[2][a[0].size()]), j["gamma_lower"].get<double>());
  EXPECT_EQ(std::stod(b[2][a[0].size() + 1]), j["gamma_upper"].get<double>());
  EXPECT_EQ(std::stod(b[2][a[0].size() + 2]), j["q_bound_certified"].get<double>());
  EXPECT_EQ(b[3][a[0].size()], "inf");  // SID: a destabilizing Delta
  EXPECT_EQ(b[3][a[0].size() + 2], "0");
}

}  // namespace
