// End-to-end checks of step 5's commands: dyra controller, dyra simulate and dyra qstudy (exit codes,
// messages, the JSON and CSV contracts, nothing written on bad input, a study's witness Q rerun).

#include <gtest/gtest.h>
#include <signal.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "sanitizers.hpp"

namespace {

const std::string kElbow = " --model " + source_path("models/elbow.toml") +
                           " --estimate AID:" + source_path("models/elbow_aid_estimate.toml") + " --trajectory " +
                           source_path("models/elbow_trajectory.toml");

std::string elbow_config() { return source_path("configs/elbow_aid.toml"); }

// A first-order Q on r_fb of the planar elbow: s = c / (s + 2) (q1 - x_a,1), scaled by `gain`.
std::string write_q(const std::string& name, double gain, double pole = -2.0) {
  return write(name, "[q]\ninputs = \"feedback\"\nA = [[" + std::to_string(pole) + "]]\nB = [[1, 0, 0, 0]]\nC = [[" +
                         std::to_string(gain) + "], [0]]\n");
}

TEST(CliController, CertifiesASmallQAndNotALargeOne) {
  const CliRun small =
      run("controller --config " + elbow_config() + " --q " + write_q("small.toml", 10.0) + " --samples 2000 --json");
  ASSERT_EQ(small.status, 0) << small.err;
  const auto j = nlohmann::json::parse(small.out);
  EXPECT_NEAR(j["q_norm"].get<double>(), 5.0, 1e-8);  // 10 / 2 at w = 0
  EXPECT_EQ(j["order"], 4 + 1);                       // x_a (2n) and Q
  EXPECT_EQ(j["realization"]["A"].size(), 5u);
  EXPECT_EQ(j["realization"]["B"][0].size(), 10u);
  // The radii of configs/elbow_aid.toml are typed in: K(Q) is in K_R for them, but "certified" end
  // to end needs radii proven from the robot model.
  EXPECT_TRUE(j["certified_for_radii"].get<bool>());
  EXPECT_FALSE(j["certified"].get<bool>());
  EXPECT_EQ(j["radii_source"], "given");
  EXPECT_NEAR(j["loop_norm_upper"].get<double>(), 5.0 * j["gamma_upper"].get<double>(), 1e-9);
  for (const char* key : {"gamma_hat", "loop_norm_hat", "q_hash", "config_hash", "version"})
    EXPECT_TRUE(j.contains(key)) << key;
  const CliRun large =
      run("controller --config " + elbow_config() + " --q " + write_q("large.toml", 1000.0) + " --samples 2000 --json");
  ASSERT_EQ(large.status, 0) << large.err;
  EXPECT_FALSE(nlohmann::json::parse(large.out)["certified"].get<bool>());
}

TEST(CliController, CertifiedEndToEndOnlyWithProvenRadiiThatNoOverrideChanged) {
  std::string text = read_text(elbow_config());
  const std::string table = "[uncertainty]\n";
  ASSERT_NE(text.find(table), std::string::npos);
  text.replace(text.find(table), table.size(),
               table + "source = \"proven\"\nsource_model = \"models/elbow.toml\"\nsource_hash = \"0123\"\n");
  const std::string proven = write("proven_radii.toml", text);
  const std::string q = write_q("small_proven.toml", 10.0);
  const std::string samples = " --samples " + std::to_string(sanitizer_scaled(2000)) + " --json";
  const CliRun r = run("controller --config " + proven + " --q " + q + samples);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["certified"].get<bool>());
  EXPECT_EQ(j["radii_provenance"], "proven from models/elbow.toml (fnv1a 0123)");
  // A changed radius is the user's, whatever the file says.
  const CliRun changed =
      run("controller --config " + proven + " --q " + q + " --set uncertainty.alpha_Psi=1" + samples);
  ASSERT_EQ(changed.status, 0) << changed.err;
  const auto k = nlohmann::json::parse(changed.out);
  EXPECT_FALSE(k["certified"].get<bool>());
  EXPECT_TRUE(k["certified_for_radii"].get<bool>());
  EXPECT_EQ(k["radii_source"], "given");
  // A proven source without its model is refused.
  std::string bare = read_text(elbow_config());
  bare.replace(bare.find(table), table.size(), table + "source = \"proven\"\n");
  const CliRun refused = run("certify --config " + write("proven_without_model.toml", bare));
  EXPECT_EQ(refused.status, 2);
  EXPECT_NE(refused.err.find("uncertainty.source"), std::string::npos) << refused.err;
}

TEST(CliController, BadQFilesExitWithTwoAndNameTheFile) {
  const std::string unstable = write_q("unstable.toml", 1.0, 3.0);
  CliRun r = run("controller --config " + elbow_config() + " --q " + unstable);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(unstable + ": Q is not stable"), std::string::npos) << r.err;
  const std::string wrong = write("wrong.toml", "[q]\nA = [[-1]]\nB = [[1, 0, 0]]\nC = [[1], [0]]\n");
  r = run("controller --config " + elbow_config() + " --q " + wrong);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("q.B"), std::string::npos) << r.err;
  const std::string nan = write("nan.toml", "[q]\ninputs = \"feedback\"\nD = [[nan, 0, 0, 0], [0, 0, 0, 0]]\n");
  r = run("controller --config " + elbow_config() + " --q " + nan);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("not a finite number"), std::string::npos) << r.err;
  r = run("controller --config " + elbow_config() + " --q " + scratch_dir().string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
}

// One unit convention (SI, with _deg forms) and an initial velocity, both in the report.
TEST(CliSimulate, TheInitialStateIsInRadiansOrDegreesAndReported) {
  const std::string base = "simulate --config " + elbow_config() + kElbow + " --duration 0.5 --json";
  const CliRun rad = run(base + " --q0 1,-0.5 --qdot0 0.2,0");
  ASSERT_EQ(rad.status, 0) << rad.err;
  const CliRun deg = run(base + " --q0-deg 57.29577951308232,-28.64788975654116 --qdot0-deg 11.459155902616464,0");
  ASSERT_EQ(deg.status, 0) << deg.err;
  const auto jr = nlohmann::json::parse(rad.out), jd = nlohmann::json::parse(deg.out);
  EXPECT_EQ(jr["q0"], nlohmann::json::parse("[1.0, -0.5]"));
  EXPECT_EQ(jr["qdot0"], nlohmann::json::parse("[0.2, 0.0]"));
  EXPECT_NEAR(jd["q0"][0].get<double>(), 1.0, 1e-15);
  EXPECT_NEAR(jd["qdot0"][0].get<double>(), 0.2, 1e-15);
  EXPECT_NEAR(jd["error_l2"].get<double>(), jr["error_l2"].get<double>(), 1e-9 * jr["error_l2"].get<double>());
  const CliRun rest = run(base + " --q0 1,-0.5");
  ASSERT_EQ(rest.status, 0) << rest.err;
  const auto js = nlohmann::json::parse(rest.out);
  EXPECT_EQ(js["qdot0"], nlohmann::json::parse("[0.0, 0.0]"));
  EXPECT_NE(js["error_l2"], jr["error_l2"]);  // the velocity is used
  const CliRun wrong = run(base + " --qdot0 1,2,3");
  EXPECT_EQ(wrong.status, 2);
  EXPECT_NE(wrong.err.find("--qdot0 '1,2,3': 3 values; expected 2 (one per joint, rad/s)"), std::string::npos)
      << wrong.err;
  EXPECT_NE(run(base + " --q0 1,0 --q0-deg 1,0").status, 0);
}

// The flags that switch a default: --no-joint-limits turns the range check off (its default is on),
// --continuous-controller turns the continuous controller on.
TEST(CliSimulate, FlagsSwitchTheirDefaults) {
  const std::string base = "simulate --config " + elbow_config() + kElbow + " --duration 0.5 --json";
  const auto verdict = [&](const std::string& flags) {
    const CliRun r = run(base + flags);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out);
  };
  EXPECT_EQ(verdict(" --q0 10,0")["verdict"], "left_joint_limits");
  EXPECT_NE(verdict(" --q0 10,0 --no-joint-limits")["verdict"], "left_joint_limits");
  EXPECT_EQ(verdict("")["controller_mode"], "discrete");
  EXPECT_EQ(verdict(" --continuous-controller")["controller_mode"], "continuous");
}

TEST(CliSimulate, WritesATidyCsvWithProvenanceAndTheJsonContract) {
  const std::string out = (scratch_dir() / "sim.csv").string();
  std::filesystem::remove(out);
  const CliRun r = run("simulate --config " + elbow_config() + kElbow + " --q " + write_q("q.toml", 10.0) +
                       " --duration 2 --out " + out + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["verdict"], "stable");
  EXPECT_GT(j["error_l2"].get<double>(), 0.0);
  EXPECT_EQ(j["controller_mode"], "discrete");
  for (const char* key : {"model_hash", "trajectory_hash", "q_hash", "config_hash", "version", "steps", "error_grid"})
    EXPECT_TRUE(j.contains(key)) << key;
  // The config's radii play no part in a simulation (issue 37 item 14: they read as the estimate's).
  for (const char* key : {"alpha_M", "alpha_Psi", "radii_source", "radii_provenance"})
    EXPECT_FALSE(j.contains(key)) << key;
  const std::string csv = read_text(out);
  EXPECT_NE(csv.find("# dyra "), std::string::npos);
  EXPECT_NE(csv.find("\nt,joint,q,qdot,q_d,error,tau\n"), std::string::npos);
  std::size_t rows = 0;
  for (char c : csv) rows += c == '\n';
  EXPECT_GT(rows, 2 * 401u);  // 401 samples x 2 joints, plus the header
  // An existing output is not replaced without --force; with it, it is.
  const CliRun again = run("simulate --config " + elbow_config() + kElbow + " --duration 2 --out " + out);
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.err.find("exists; pass --force"), std::string::npos) << again.err;
  EXPECT_EQ(read_text(out), csv);
  EXPECT_EQ(run("simulate --config " + elbow_config() + kElbow + " --duration 2 --force --out " + out).status, 0);
}

// SID and DS hold M_hat diagonal: the report says which one ran and where it came from (issue 37
// item 16: the workspace mean used without diag= was not reported).
TEST(CliSimulate, SidReportsTheDiagonalItUsedAndWhereItCameFrom) {
  const std::string base = " --model " + source_path("models/elbow.toml") + " --trajectory " +
                           source_path("models/elbow_trajectory.toml") + " --duration 0.5 --json";
  const CliRun mean = run("simulate --config " + source_path("configs/elbow_sid.toml") + base + " --estimate SID");
  ASSERT_EQ(mean.status, 0) << mean.err;
  const auto jm = nlohmann::json::parse(mean.out);
  ASSERT_EQ(jm["inner_loop_diagonal"].size(), 2u);
  EXPECT_GT(jm["inner_loop_diagonal"][0].get<double>(), jm["inner_loop_diagonal"][1].get<double>());
  EXPECT_NE(jm["diagonal_source"].get<std::string>().find("mean of diag M(q)"), std::string::npos);
  const CliRun given =
      run("simulate --config " + source_path("configs/elbow_sid.toml") + base + " --estimate SID:diag=2.5,0.75");
  ASSERT_EQ(given.status, 0) << given.err;
  const auto jg = nlohmann::json::parse(given.out);
  EXPECT_EQ(jg["inner_loop_diagonal"], nlohmann::json::parse("[2.5, 0.75]"));
  EXPECT_NE(jg["diagonal_source"].get<std::string>().find("diag="), std::string::npos);
  EXPECT_NE(jg["error_l2"], jm["error_l2"]);  // the diagonal is the one that ran
  const CliRun aid = run("simulate --config " + elbow_config() + kElbow + " --duration 0.5 --json");
  ASSERT_EQ(aid.status, 0) << aid.err;
  EXPECT_TRUE(nlohmann::json::parse(aid.out)["inner_loop_diagonal"].empty());
}

// --engine mujoco: MuJoCo integrates the robot; the CSV and the JSON say so, and the P560's inertias
// MuJoCo cannot hold are balanced with a warning that names the links.
TEST(CliSimulate, TheMujocoEngineIsRecordedAndItsChangesSaid) {
  const std::string out = (scratch_dir() / "mujoco.csv").string();
  const CliRun r = run("simulate --config " + elbow_config() + kElbow +
                       " --duration 0.5 --engine mujoco --json --force --out " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"engine\":\"mujoco 2.2.2, RK4 at most 0.00025 s per step\""), std::string::npos) << r.out;
  std::ifstream csv(out);
  const std::string text((std::istreambuf_iterator<char>(csv)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("# robot integrated by MuJoCo 2.2.2 (RK4, at most 0.00025 s per step)"), std::string::npos);
  const CliRun p560 = run("simulate --config " + source_path("configs/p560.toml") + " --model " +
                          source_path("models/p560.toml") + " --estimate payload:min=0.5,max=1.5 --trajectory " +
                          source_path("models/p560_trajectory.toml") + " --duration 0.2 --engine mujoco");
  ASSERT_EQ(p560.status, 0) << p560.err;
  EXPECT_NE(p560.out.find("--engine mujoco: link 'link1'"), std::string::npos) << p560.out;
  EXPECT_NE(p560.out.find("--engine mujoco: link 'link3'"), std::string::npos) << p560.out;
}

// A network Q of the planar elbow: z = 1 / (s + 2) (q1 - x_a,1), s = (2 (tanh(3 z + 0.5) - tanh(0.5)), 0):
// gamma_Q <= 2 * 3 * 1/2 = 3. `recorded` is the file's gain_bound.
std::string write_network(const std::string& name, double recorded) {
  return write(name, "[network]\ninputs = \"feedback\"\ngain_bound = " + std::to_string(recorded) +
                         "\n[network.filter]\nA = [[-2]]\nB = [[1, 0, 0, 0]]\nC = [[1]]\n"
                         "[network.layer1]\nW = [[3]]\nb = [0.5]\nactivation = \"tanh\"\n"
                         "[network.layer2]\nW = [[2], [0]]\nactivation = \"identity\"\n");
}

TEST(CliNetworkQ, ControllerCertifiesItsGainBoundAndSimulateRunsIt) {
  const std::string net = write_network("net.toml", 3.001);
  const CliRun c = run("controller --config " + elbow_config() + " --q " + net + " --samples 2000 --json");
  ASSERT_EQ(c.status, 0) << c.err;
  const auto cj = nlohmann::json::parse(c.out);
  EXPECT_EQ(cj["q_kind"], "network");
  EXPECT_EQ(cj["q_norm"], 3.001);
  EXPECT_NEAR(cj["network"]["computed_gain"].get<double>(), 3.0, 1e-8);
  EXPECT_NEAR(cj["loop_norm_upper"].get<double>(), 3.001 * cj["gamma_upper"].get<double>(), 1e-12);
  EXPECT_TRUE(cj["certified_for_radii"].get<bool>());
  EXPECT_FALSE(cj.contains("realization"));
  const CliRun text = run("controller --config " + elbow_config() + " --q " + net + " --samples 2000");
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("gamma_Q gamma_upper"), std::string::npos) << text.out;

  const CliRun s = run("simulate --config " + elbow_config() + kElbow + " --duration 1 --q " + net + " --json");
  ASSERT_EQ(s.status, 0) << s.err;
  const auto sj = nlohmann::json::parse(s.out);
  EXPECT_EQ(sj["controller_mode"], "J and the network Q in continuous time");
  EXPECT_EQ(sj["verdict"], "stable");
  EXPECT_EQ(sj["q_norm"], 3.001);
  EXPECT_GT(sj["network"]["output_energy"].get<double>(), 0.0);
  EXPECT_LE(sj["network"]["measured_gain"].get<double>(), sj["network"]["computed_gain"].get<double>());
}

TEST(CliNetworkQ, WeightsPastTheRecordedBoundAndOptionsThatCannotApplyAreRefused) {
  const std::string out = (scratch_dir() / "net_out.csv").string();
  std::filesystem::remove(out);
  const CliRun low = run("simulate --config " + elbow_config() + kElbow + " --q " + write_network("net_low.toml", 2.5) +
                         " --out " + out);
  EXPECT_EQ(low.status, 2);
  EXPECT_NE(low.err.find("exceed the recorded bound"), std::string::npos) << low.err;
  EXPECT_NE(low.err.find("net_low.toml"), std::string::npos) << low.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  const std::string net = write_network("net_ok.toml", 3.001);
  const CliRun ts = run("controller --config " + elbow_config() + " --q " + net + " --ts 0.005");
  EXPECT_EQ(ts.status, 2);
  EXPECT_NE(ts.err.find("no discrete implementation"), std::string::npos) << ts.err;
  const CliRun tank = run("simulate --config " + elbow_config() + kElbow + " --q " + net + " --tank-gain 5");
  EXPECT_EQ(tank.status, 2);
  EXPECT_NE(tank.err.find("--tank-gain with the network Q file"), std::string::npos) << tank.err;
  const CliRun mujoco = run("simulate --config " + elbow_config() + kElbow + " --q " + net + " --engine mujoco");
  EXPECT_EQ(mujoco.status, 2);
  EXPECT_NE(mujoco.err.find("--engine mujoco with the network Q file"), std::string::npos) << mujoco.err;
}

// --learner: an online learner is the Q, behind the tank; it tracks better than K0 over the run.
TEST(CliSimulate, AnOnlineLearnerBehindTheTankTracksBetterThanK0) {
  const CliRun k0 = run("simulate --config " + elbow_config() + kElbow + " --duration 10 --json");
  const CliRun learner = run("simulate --config " + elbow_config() + kElbow +
                             " --duration 10 --learner fxlms --tank-gain 69.8 --tank-budget 1e-4 --json");
  ASSERT_EQ(k0.status, 0) << k0.err;
  ASSERT_EQ(learner.status, 0) << learner.err;
  const auto a = nlohmann::json::parse(k0.out), b = nlohmann::json::parse(learner.out);
  EXPECT_EQ(b["controller_mode"], "J continuous, an online learner sampled behind a gain tank");
  EXPECT_LT(b["error_l2"].get<double>(), 0.8 * a["error_l2"].get<double>());
  EXPECT_LE(b["tank"]["worst_excess"].get<double>(), 1e-12);
  const CliRun both =
      run("simulate --config " + elbow_config() + kElbow + " --learner fxlms --q " + write_q("learner_q.toml", 1.0));
  EXPECT_EQ(both.status, 2);
  EXPECT_NE(both.err.find("--learner and --q"), std::string::npos) << both.err;
  const CliRun rate = run("simulate --config " + elbow_config() + kElbow + " --learner fxlms --learner-rate 2.5");
  EXPECT_EQ(rate.status, 2);
  EXPECT_NE(rate.err.find("--learner-rate"), std::string::npos) << rate.err;
}

// --tank-gain: J in continuous time, Q sampled behind the tank; the JSON reports what the tank did,
// and its energy inequality held at every instant.
TEST(CliSimulate, TheGainTankReportsWhatItDid) {
  const std::string q = write_q("tank_q.toml", 10.0);
  const std::string tank_out = (scratch_dir() / "tank.csv").string();
  std::filesystem::remove(tank_out);
  const CliRun r = run("simulate --config " + elbow_config() + kElbow + " --duration 1 --q " + q +
                       " --tank-gain 5 --tank-budget 0.001 --json --tank-out " + tank_out);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["controller_mode"], "J continuous, Q sampled behind a gain tank");
  EXPECT_EQ(j["tank"]["gain"], 5.0);
  EXPECT_EQ(j["tank"]["budget"], 0.001);
  EXPECT_EQ(j["tank"]["samples"], 201);
  EXPECT_LE(j["tank"]["worst_excess"].get<double>(), 1e-12);
  EXPECT_GE(j["tank"]["final_level"].get<double>(), -1e-12);
  // The record per instant: a header, then one row per instant whose energies keep the inequality.
  std::ifstream csv(tank_out);
  std::string line;
  int rows = 0;
  bool header = false;
  while (std::getline(csv, line)) {
    if (line.rfind('#', 0) == 0) continue;
    if (!header) {
      EXPECT_EQ(line, "t,scale,level,s_norm,input_energy,output_energy");
      header = true;
      continue;
    }
    double t, scale, level, s_norm, in, out;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &t, &scale, &level, &s_norm, &in, &out), 6) << line;
    EXPECT_LE(out, (25.0 * in + 0.001) * (1 + 1e-12)) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 201);
  const CliRun again = run("simulate --config " + elbow_config() + kElbow + " --duration 1 --q " + q +
                           " --tank-gain 5 --tank-out " + tank_out);
  EXPECT_EQ(again.status, 2);  // an existing file is kept without --force
  EXPECT_EQ(run("simulate --config " + elbow_config() + kElbow + " --tank-out " + tank_out + "x").status, 2);
  const CliRun mujoco =
      run("simulate --config " + elbow_config() + kElbow + " --q " + q + " --tank-gain 5 --engine mujoco");
  EXPECT_EQ(mujoco.status, 2);
  EXPECT_NE(mujoco.err.find("--tank-gain with --engine mujoco"), std::string::npos) << mujoco.err;
  EXPECT_EQ(run("simulate --config " + elbow_config() + kElbow + " --tank-gain -1").status, 2);
}

TEST(CliSimulate, BadInputExitsWithTwoAndWritesNothing) {
  const std::string out = (scratch_dir() / "never.csv").string();
  std::filesystem::remove(out);
  const std::string base = "simulate --config " + elbow_config() + kElbow + " --out " + out;
  const std::string bad_trajectory =
      write("bad_trajectory.toml", "[trajectory]\nq0 = [0]\namplitude = [1]\nfrequency_hz = [1]\n");
  const std::string p560 = " --config " + source_path("configs/p560.toml") + " --model " +
                           source_path("models/p560.toml") + " --estimate payload:min=0.5,max=1.5 --trajectory " +
                           source_path("models/p560_trajectory.toml");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {base + " --ts 0", "ts = 0"},
      {base + " --ts -0.001", "ts = -0.001"},
      {base + " --duration 0", "duration T = 0"},
      {base + " --q " + write_q("unstable2.toml", 1.0, 3.0), "Q is not stable"},
      {"simulate --config " + elbow_config() + " --model " + source_path("models/elbow.toml") +
           " --estimate PFL --trajectory " + bad_trajectory + " --out " + out,
       "bad_trajectory.toml"},
      {"simulate" + p560 + " --payload 2.0 --out " + out, "outside the estimate's range [0.5, 1.5]"},
      {base + " --q0 1,2,3", "--q0"},
      {"simulate --config " + elbow_config() + kElbow + " --out " + elbow_config() + " --force",
       "input of this command"},
      {base + " --engine mujoco --continuous-controller", "--engine mujoco with --continuous-controller"},
      {base + " --engine bullet", "--engine 'bullet'"},
      {base + " --engine mujoco --mujoco-timestep 0", "--mujoco-timestep 0"},
  };
  for (const auto& [args, message] : cases) {
    const CliRun r = run(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
}

std::string study_config(const std::string& name) {
  return write(name, "[study]\nname = \"test\"\nconfig = \"" + elbow_config() +
                         "\"\ngamma = 0.0071657\nthresholds = [0.5, 1.0, 1000.0]\nruns_per_threshold = 3\n"
                         "[scenario]\nmodel = \"" +
                         source_path("models/elbow.toml") +
                         "\"\nestimate = \"AID:" + source_path("models/elbow_aid_estimate.toml") +
                         "\"\ntrajectory = \"" + source_path("models/elbow_trajectory.toml") + "\"\nduration = 2.0\n");
}

TEST(CliQStudy, SameCsvForAnyThreadCountAndTheBestQReruns) {
  const std::string cfg = study_config("study.toml");
  const auto dir = scratch_dir();
  const std::string one = (dir / "s1.csv").string(), two = (dir / "s2.csv").string();
  const std::string best = (dir / "best_q.toml").string();
  for (const auto& p : {one, two, best}) std::filesystem::remove(p);
  const CliRun a = run("qstudy --config " + cfg + " --threads 1 --quiet --out " + one + " --best-q " + best);
  ASSERT_EQ(a.status, 0) << a.err;
  const CliRun b = run("qstudy --config " + cfg + " --threads 2 --quiet --json --out " + two);
  ASSERT_EQ(b.status, 0) << b.err;
  auto body = [](const std::string& text) { return text.substr(text.find("\nrun,")); };  // without the dated header
  EXPECT_EQ(body(read_text(one)), body(read_text(two)));
  const auto j = nlohmann::json::parse(b.out);
  EXPECT_EQ(j["runs"], 9);
  EXPECT_EQ(j["inside"], 6);
  EXPECT_EQ(j["inside_unstable"], 0);
  // The witness: dyra simulate with the written Q gives the study's own error for that run.
  const std::size_t run_index = j["best_inside_run"].get<std::size_t>();
  const std::string csv = read_text(one);
  std::istringstream lines(csv.substr(csv.find("\nrun,") + 1));
  std::string line;
  std::getline(lines, line);  // columns
  double study_error = -1.0;
  while (std::getline(lines, line)) {
    if (std::stoul(line.substr(0, line.find(','))) != run_index) continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    study_error = std::stod(fields[9]);  // error_l2
  }
  const CliRun sim = run("simulate --config " + elbow_config() + kElbow + " --duration 2 --q " + best + " --json");
  ASSERT_EQ(sim.status, 0) << sim.err;
  EXPECT_NEAR(nlohmann::json::parse(sim.out)["error_l2"].get<double>(), study_error, 1e-12 * study_error);
}

// Rows of a checkpoint file after its signature and column lines.
std::size_t checkpoint_rows(const std::string& path) {
  const std::string text = read_text(path);
  std::size_t n = 0;
  for (char c : text) n += c == '\n';
  return n >= 2 ? n - 2 : 0;
}

// Runs dyra with `args` as a child process and SIGKILLs it once its checkpoint `partial` holds at
// least `rows` rows (120 s bound a hang); returns the rows it left.
std::size_t kill_after_rows(const std::vector<std::string>& args, const std::string& partial, std::size_t rows) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv = {const_cast<char*>(DYRA_CLI)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(DYRA_CLI, argv.data());
    ::_exit(127);
  }
  for (int i = 0; i < 6000 && checkpoint_rows(partial) < rows; ++i) ::usleep(20000);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return checkpoint_rows(partial);
}

// A study killed mid-run (SIGKILL, with a row torn mid-write) resumes from OUT.partial to the CSV of
// an uninterrupted run; a partial file of another study is refused.
TEST(CliQStudy, ResumeAfterSigkillEqualsAnUninterruptedRun) {
  const auto dir = scratch_dir();
  const std::string cfg = write("study_kill.toml", read_text(study_config("study_kill_base.toml")));
  std::string slow = read_text(cfg);
  slow.replace(slow.find("duration = 2.0"), 14, "duration = 8.0\nrtol = 1e-8");
  const int runs = sanitizer_scaled(30, 4);  // 3 thresholds: 90 rows (24 under the sanitizers)
  slow.replace(slow.find("runs_per_threshold = 3"), 22, "runs_per_threshold = " + std::to_string(runs));
  const std::string slow_cfg = write("study_slow.toml", slow);
  const std::string full = (dir / "study_full.csv").string(), cut = (dir / "study_cut.csv").string();
  for (const auto& p : {full, cut, cut + ".partial"}) std::filesystem::remove(p);
  ASSERT_EQ(run("qstudy --config " + slow_cfg + " --threads 2 --quiet --out " + full).status, 0);
  const std::size_t before =
      kill_after_rows({"qstudy", "--config", slow_cfg, "--out", cut, "--quiet", "--threads", "1"}, cut + ".partial", 3);
  ASSERT_GE(before, 3u);
  ASSERT_LT(before, 3u * runs) << "the study finished before the kill; make it slower";
  EXPECT_FALSE(std::filesystem::exists(cut));
  std::ofstream(cut + ".partial", std::ios::app) << "7,3,1000,4,0,1";  // torn row, no newline
  const CliRun no_flag = run("qstudy --config " + slow_cfg + " --quiet --out " + cut);
  EXPECT_EQ(no_flag.status, 2);
  EXPECT_NE(no_flag.err.find("pass --resume"), std::string::npos) << no_flag.err;
  const CliRun other = run("qstudy --config " + cfg + " --quiet --resume --out " + cut);
  EXPECT_EQ(other.status, 2);
  EXPECT_NE(other.err.find("written for another study run"), std::string::npos) << other.err;
  // Damage anywhere but a row cut short at the end is an error that leaves the file as it is: a
  // garbage line in the middle, an edited drawn column (order), an edited derived one (in_KR).
  const std::string kept = read_text(cut + ".partial");
  auto line_start = [&](int line) {  // 1-based
    std::size_t at = 0;
    for (int k = 1; k < line; ++k) at = kept.find('\n', at) + 1;
    return at;
  };
  auto cell_start = [&](int line, int cell) {  // 0-based cell of a row
    std::size_t at = line_start(line);
    for (int k = 0; k < cell; ++k) at = kept.find(',', at) + 1;
    return at;
  };
  auto edited = [&](std::size_t at, std::size_t length, const std::string& with) {
    std::string t = kept;
    return t.replace(at, length, with);
  };
  const std::size_t order_at = cell_start(4, 3), in_kr_at = cell_start(3, 7);
  const std::string order = kept.substr(order_at, kept.find(',', order_at) - order_at);
  const struct {
    std::string text, expect;
  } damaged[] = {
      {edited(line_start(4), 0, "garbage\n"), "line 4: not a row of the study's columns"},
      {edited(line_start(4), 0, "\n"), "line 4: not a row"},
      {edited(order_at, order.size(), order == "1" ? "2" : "1"), "line 4: run"},
      {edited(in_kr_at, 1, kept[in_kr_at] == '1' ? "0" : "1"), "line 3: not as this study writes it"},
  };
  for (const auto& d : damaged) {
    { std::ofstream(cut + ".partial", std::ios::binary | std::ios::trunc) << d.text; }
    const CliRun r = run("qstudy --config " + slow_cfg + " --threads 2 --quiet --resume --out " + cut);
    EXPECT_EQ(r.status, 2) << d.expect;
    EXPECT_NE(r.err.find(d.expect), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("left as it is"), std::string::npos) << r.err;
    EXPECT_EQ(read_text(cut + ".partial"), d.text) << d.expect;
  }
  { std::ofstream(cut + ".partial", std::ios::binary | std::ios::trunc) << kept; }
  const CliRun resumed = run("qstudy --config " + slow_cfg + " --threads 2 --quiet --resume --out " + cut);
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  auto body = [](const std::string& text) { return text.substr(text.find("\nrun,")); };
  EXPECT_EQ(body(read_text(cut)), body(read_text(full)));
  EXPECT_FALSE(std::filesystem::exists(cut + ".partial"));
}

TEST(CliQStudy, BadStudyConfigsExitWithTwo) {
  const std::string bad =
      write("bad_study.toml", "[study]\nconfig = \"" + elbow_config() +
                                  "\"\nthresholds = [1.0, 0.5]\ngamma = 0.01\n[scenario]\n"
                                  "model = \"" +
                                  source_path("models/elbow.toml") + "\"\nestimate = \"PFL\"\ntrajectory = \"" +
                                  source_path("models/elbow_trajectory.toml") + "\"\n");
  CliRun r = run("qstudy --config " + bad);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("increasing"), std::string::npos) << r.err;
  const std::string unknown = write("unknown_study.toml", "[study]\nconfig = \"x\"\nspeed = 1\n");
  r = run("qstudy --config " + unknown);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown key 'study.speed'"), std::string::npos) << r.err;
}

}  // namespace

namespace {

std::string design_config(const std::string& name, const std::string& extra,
                          const std::string& test_payloads = "[1.0]") {
  return write(name, "[design]\nname = \"test\"\nconfig = \"" + source_path("configs/p560.toml") +
                         "\"\ngamma = 0.1137\norder = 0\nbudget = 8\nstarts = 2\n"
                         "train_payloads = [0.6, 1.4]\ntest_payloads = " +
                         test_payloads + "\n" + extra + "[scenario]\nmodel = \"" + source_path("models/p560.toml") +
                         "\"\nestimate = \"payload:min=0.5,max=1.5\"\ntrajectory = \"" +
                         source_path("models/p560_trajectory.toml") + "\"\nduration = 0.5\n");
}

// dyra design writes a Q file that dyra simulate reruns to the design's own held-out error.
TEST(CliDesign, TheDesignedQRerunsToItsHeldOutErrorAndTheThreadCountDoesNotMatter) {
  const std::string cfg = design_config("design.toml", "");
  const auto dir = scratch_dir();
  const std::string q1 = (dir / "design_q1.toml").string(), csv = (dir / "design.csv").string();
  for (const auto& p : {q1, csv}) std::filesystem::remove(p);
  const CliRun a = run("design --config " + cfg + " --threads 1 --quiet --json --out-q " + q1 + " --out " + csv);
  ASSERT_EQ(a.status, 0) << a.err;
  const CliRun b = run("design --config " + cfg + " --threads 2 --quiet --json");
  ASSERT_EQ(b.status, 0) << b.err;
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  const auto& d = ja["designs"][0];
  EXPECT_EQ(d["test_error_design"], jb["designs"][0]["test_error_design"]);
  EXPECT_EQ(d["evaluations"], 8);
  EXPECT_EQ(d["test_unstable"], 0);
  EXPECT_EQ(d["test_above_v_max"], 0);
  EXPECT_GT(d["test_max_speed"].get<double>(), 0.0);
  EXPECT_EQ(ja["gamma_source"], "given");
  EXPECT_NE(d["certificate"].get<std::string>().find("not a certified upper bound"), std::string::npos);
  EXPECT_LE(d["loop_norm"].get<double>(), 0.95 * (1 + 1e-9));
  // A given gamma certifies nothing: the JSON says so as the CSV does; the weaker claim has its own key.
  EXPECT_EQ(d["certified"], false);
  EXPECT_EQ(d["certified_for_gamma"], true);
  EXPECT_NE(read_text(csv).find("rho,q_norm_limit,q_norm,loop_norm,certified"), std::string::npos);
  const CliRun sim =
      run("simulate --config " + source_path("configs/p560.toml") + " --model " + source_path("models/p560.toml") +
          " --estimate payload:min=0.5,max=1.5 --trajectory " + source_path("models/p560_trajectory.toml") +
          " --duration 0.5 --payload 1.0 --q " + q1 + " --json");
  ASSERT_EQ(sim.status, 0) << sim.err;
  const double rerun = nlohmann::json::parse(sim.out)["error_l2"].get<double>();
  EXPECT_NEAR(rerun, d["test_error_design"].get<double>(), 1e-12 * rerun);
}

// A design killed mid-search (SIGKILL, with a row torn mid-write) resumes from OUT.partial by
// replaying its evaluations, to the CSV, Q file and designs of an uninterrupted run.
TEST(CliDesign, ResumeAfterSigkillEqualsAnUninterruptedRun) {
  const auto dir = scratch_dir();
  std::string slow = read_text(design_config("design_slow_base.toml", ""));
  const int budget = sanitizer_scaled(120, 3);
  slow.replace(slow.find("budget = 8"), 10, "budget = " + std::to_string(budget));
  slow.replace(slow.find("duration = 0.5"), 14, "duration = 1.5");
  const std::string cfg = write("design_slow.toml", slow);
  const std::string full = (dir / "design_full.csv").string(), cut = (dir / "design_cut.csv").string();
  const std::string full_q = (dir / "design_full_q.toml").string(), cut_q = (dir / "design_cut_q.toml").string();
  for (const auto& p : {full, cut, full_q, cut_q, cut + ".partial"}) std::filesystem::remove(p);
  const CliRun a = run("design --config " + cfg + " --threads 2 --quiet --json --out " + full + " --out-q " + full_q);
  ASSERT_EQ(a.status, 0) << a.err;
  const std::size_t before = kill_after_rows(
      {"design", "--config", cfg, "--out", cut, "--out-q", cut_q, "--quiet", "--threads", "1"}, cut + ".partial", 10);
  ASSERT_GE(before, 10u);
  ASSERT_LT(before, static_cast<std::size_t>(budget)) << "the design finished before the kill; make it slower";
  EXPECT_FALSE(std::filesystem::exists(cut));
  std::ofstream(cut + ".partial", std::ios::app) << "0,9999,0.5,0.1;0.";  // torn row, no newline
  const CliRun no_flag = run("design --config " + cfg + " --quiet --out " + cut + " --out-q " + cut_q);
  EXPECT_EQ(no_flag.status, 2);
  EXPECT_NE(no_flag.err.find("pass --resume"), std::string::npos) << no_flag.err;
  const CliRun other =
      run("design --config " + cfg + " --quiet --resume --budget " + std::to_string(budget - 1) + " --out " + cut);
  EXPECT_EQ(other.status, 2);
  EXPECT_NE(other.err.find("written for another design run"), std::string::npos) << other.err;
  const CliRun resumed =
      run("design --config " + cfg + " --threads 2 --quiet --json --resume --out " + cut + " --out-q " + cut_q);
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_FALSE(std::filesystem::exists(cut + ".partial"));
  auto body = [](const std::string& text) { return text.substr(text.find("\nrho,")); };
  EXPECT_EQ(body(read_text(cut)), body(read_text(full)));
  EXPECT_EQ(read_text(cut_q), read_text(full_q));
  auto designs = [](const std::string& out) {
    nlohmann::json d = nlohmann::json::parse(out)["designs"];
    for (auto& e : d) e.erase("seconds");
    return d;
  };
  EXPECT_EQ(designs(resumed.out), designs(a.out));
}

TEST(CliDesign, BadDesignsAreNamedAndWriteNothing) {
  const auto dir = scratch_dir();
  const std::string q = (dir / "bad_q.toml").string();
  std::filesystem::remove(q);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {design_config("d_rho.toml", "rho = 1.2\n"), "expected < 1 (a certified K(Q))"},
      {design_config("d_struct.toml", "structure = \"banded\"\n"), "design.structure"},
      {design_config("d_held.toml", "", "[0.6]"), "held-out cases must be new"},
      {design_config("d_range.toml", "poles = [10.0, 1.0]\n"), "design.poles"},
      {design_config("d_key.toml", "budjet = 3\n"), "budjet"},
  };
  for (const auto& [cfg, message] : cases) {
    const CliRun r = run("design --config " + cfg + " --quiet --out-q " + q);
    EXPECT_EQ(r.status, 2) << cfg << "\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << cfg << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(q)) << cfg;
  }
}

}  // namespace
