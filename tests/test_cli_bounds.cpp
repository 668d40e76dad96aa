// dyra bounds end to end: the emitted config, the plot and its data, bad input.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_fixture.hpp"
#include "dyra/io/robot_file.hpp"
#include "urdf_fixture.hpp"

namespace {

std::string model(const char* name) { return std::string(DYRA_SOURCE_DIR) + "/models/" + name; }

TEST(CliBounds, EmittedConfigRunsAndCarriesTheBounds) {
  const std::string emitted = (scratch_dir() / "elbow_aid_bounds.toml").string();
  std::filesystem::remove(emitted);
  const CliRun b = run("bounds --model " + model("elbow.toml") + " --estimate AID:" + model("elbow_aid_estimate.toml") +
                       " --points 4096 --json --emit-config " + emitted);
  ASSERT_EQ(b.status, 0) << b.err;
  const auto j = nlohmann::json::parse(b.out);
  const double alpha_M = j["alpha_M"]["value"], alpha_Psi = j["alpha_Psi"];
  EXPECT_NEAR(alpha_M, 0.2523, 0.005 * 0.2523);
  EXPECT_EQ(j["alpha_M"]["q"].size(), 2u);
  EXPECT_EQ(j["psi_method"], "tightest-minv");  // the default: never looser than tightest
  EXPECT_EQ(j["v_max_source"], "default (the model has no velocity limit for every joint)");
  EXPECT_EQ(j["certifiable"], true);
  EXPECT_LE(alpha_Psi, j["tightest"]["alpha_Psi"].get<double>());
  EXPECT_GT(alpha_Psi, 0.0);
  EXPECT_LT(alpha_Psi, j["A1"]["alpha_Psi"].get<double>() * (1 + 1e-12));
  const CliRun g = run("gamma --config " + emitted + " --samples 300 --json");
  ASSERT_EQ(g.status, 0) << g.err;
  const auto gj = nlohmann::json::parse(g.out);
  EXPECT_EQ(gj["alpha_M"].get<double>(), alpha_M);  // written with round-trip precision
  EXPECT_EQ(gj["alpha_Psi"].get<double>(), alpha_Psi);
  std::ifstream in(emitted);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("# Rerun: dyra bounds"), std::string::npos);
  EXPECT_NE(text.str().find("--points 4096 --starts 8"), std::string::npos) << text.str();
  EXPECT_EQ(j["command"].get<std::string>().find("dyra bounds --model"), 0u);
  EXPECT_NE(text.str().find("Kd = 63.2455532"), std::string::npos) << text.str();  // 2 sqrt(1000)
}

TEST(CliBounds, PlotWritesAPngAndItsDataWithProvenance) {
  const std::string png = write("sid_bound.png", "");
  std::filesystem::remove(png);
  const CliRun r = run("bounds --model " + model("elbow.toml") +
                       " --estimate SID --psi-method tightest --points 1024 --plot " + png);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  std::ifstream in(std::filesystem::path(png).replace_extension(".csv"));
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("# dyra bounds "), std::string::npos);
  EXPECT_NE(text.str().find("estimate 'SID'"), std::string::npos);
  EXPECT_NE(text.str().find("quantity,x_norm,largest_value\nn_tilde,0,0\n"), std::string::npos) << text.str();
}

// Where the payload sits is printed: the estimate's range, or the model's own [payload].
TEST(CliBounds, TheReportSaysWhereThePayloadSits) {
  CliRun r = run("bounds --model " + model("p560.toml") +
                 " --estimate payload:min=0.5,max=1.5,offset=0.2 --points 64 "
                 "--starts 1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("payload 0.5 .. 1.5 kg (the controller's 1 kg), a point mass at [0, 0, 0.2] m in the frame of "
                       "joint 'link6' (link 'link6')"),
            std::string::npos)
      << r.out;
  r = run("bounds --model " + model("p560.toml") + " --estimate PFL --points 64 --starts 1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("payload 1 kg (the model's [payload]), a point mass at [0, 0, 0.1] m"), std::string::npos)
      << r.out;
  r = run("bounds --model " + model("elbow.toml") + " --estimate PFL --points 64 --starts 1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.find("a point mass"), std::string::npos) << r.out;
}

// A URDF with a gripper: the chain is picked with --tip, the fingers frozen; its velocity limits give
// v_max; an overlay adds armature; a loop with alpha_M >= 1 says why nothing can be certified.
TEST(CliBounds, UrdfChainsOverlaysAndUncertifiableBounds) {
  dyra::RobotDescription elbow = dyra::load_robot_file(model("elbow.toml")).robot;
  const std::string urdf =
      write("gripper_elbow.urdf", dyra::testing::urdf_of(elbow, dyra::testing::parallel_gripper("forearm"), 3.0));
  const CliRun tree = run("bounds --model " + urdf + " --estimate SID --points 256");
  EXPECT_EQ(tree.status, 2);
  EXPECT_NE(tree.err.find("ending at 'leftfinger', 'rightfinger'"), std::string::npos) << tree.err;
  const CliRun arm = run("bounds --model " + urdf +
                         " --tip hand --freeze finger_joint1=0.02 --estimate SID --points 256 --starts 2 --json");
  ASSERT_EQ(arm.status, 0) << arm.err;
  const auto j = nlohmann::json::parse(arm.out);
  EXPECT_EQ(j["dof"], 2);
  EXPECT_EQ(j["v_max"].get<double>(), std::sqrt(18.0));
  EXPECT_EQ(j["v_max_source"], "the model's joint velocity limits (||(v_1, ..., v_n)||)");
  EXPECT_NE(j["command"].get<std::string>().find("--tip hand --freeze finger_joint1=0.02"), std::string::npos);
  EXPECT_EQ(run("bounds --model " + urdf + " --tip hand --freeze finger_joint1=0.5 --estimate SID").status, 2);
  EXPECT_EQ(run("bounds --model " + model("elbow.toml") + " --tip hand --estimate SID").status, 2);

  // NID (M_hat = I) on the elbow: alpha_M = 2.76, and both bounds and the bracket say what that means.
  const std::string emitted = (scratch_dir() / "elbow_nid_bounds.toml").string();
  std::filesystem::remove(emitted);
  const CliRun nid = run("bounds --model " + model("elbow.toml") + " --estimate NID --points 256 --starts 2 " +
                         "--emit-config " + emitted);
  ASSERT_EQ(nid.status, 0) << nid.err;
  EXPECT_NE(nid.out.find(">= 1: no controller can be certified"), std::string::npos) << nid.out;
  EXPECT_NE(nid.out.find("missing armature"), std::string::npos) << nid.out;
  const CliRun bracket = run("gamma --bracket --config " + emitted + " --samples 200");
  ASSERT_EQ(bracket.status, 0) << bracket.err;
  EXPECT_NE(bracket.out.find(">= 1: no controller can be certified"), std::string::npos) << bracket.out;

  // Overlays: a good one loads everywhere a model does; bad ones are exit 2 with the reason.
  const std::string overlay = write("gripper_elbow_overlay.toml", R"([urdf]
file = "gripper_elbow.urdf"
tip = "hand"
[[joint]]
name = "shoulder"
armature = 0.01
)");
  EXPECT_EQ(run("bounds --model " + overlay + " --estimate SID --points 256 --starts 2").status, 0);
  const struct {
    std::string text, expected;
  } bad[] = {
      {"[urdf]\nfile = \"gripper_elbow.urdf\"\ntip = \"hand\"\n[[joint]]\nname = \"wrist\"\narmature = 0.1\n",
       "got 'wrist'"},
      {"[urdf]\nfile = \"gripper_elbow.urdf\"\ntip = \"hand\"\n[[joint]]\nname = \"shoulder\"\narmature = -1\n",
       "key 'armature': expected a value >= 0"},
      {"[urdf]\nfile = \"no_such.urdf\"\n", "no_such.urdf' does not exist"},
  };
  int k = 0;
  for (const auto& b : bad) {
    const CliRun r =
        run("bounds --model " + write("bad_overlay_" + std::to_string(k++) + ".toml", b.text) + " --estimate SID");
    EXPECT_EQ(r.status, 2) << b.expected;
    EXPECT_NE(r.err.find(b.expected), std::string::npos) << r.err;
  }
}

// Ctrl-C during a proof stops it between batches: the values so far are still proven upper
// bounds, the JSON says the run was cancelled, and the exit status is 130.
TEST(CliBounds, SigintStopsAProofAndReportsWhatItProved) {
  static const auto dir = scratch_dir();
  const std::string args = "bounds --model " + model("p560.toml") +
                           " --estimate payload:min=0.5,max=1.5 --points 1024 --starts 2 --threads 1 --json";
  // The search runs first, without the handler: the signal must come after it.
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(run(args).status, 0);
  const double search = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::string out = (dir / "sigint_bounds.json").string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string command = std::string(DYRA_CLI) + " " + args + " --proven on --proven-seconds 120 > " + out;
    ::execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::usleep(static_cast<useconds_t>((3.0 * search + 2.0) * 1e6));  // past the search, with room for load
  ::kill(pid, SIGINT);
  int status = 0;
  const auto sent = std::chrono::steady_clock::now();
  ::waitpid(pid, &status, 0);
  const double stop = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal: it came before the proof started";
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_LT(stop, 30.0);  // not the 3 x 120 s of the budget
  const nlohmann::json j = nlohmann::json::parse(read_text(out));
  EXPECT_TRUE(j["proven"]["cancelled"].get<bool>());
  EXPECT_FALSE(j["proven"]["complete"].get<bool>());
  const nlohmann::json& m = j["proven"]["M_u"];
  if (m["proven"].is_number()) EXPECT_GE(m["proven"].get<double>(), m["searched"].get<double>());
}

TEST(CliBounds, BadInputExitsWithTwoAndSaysWhat) {
  struct Case {
    std::string args, expected;
  };
  const std::string elbow = "--model " + model("elbow.toml");
  const std::string broken = write("broken_robot.urdf", "<robot name='x'><link name='a'>");
  const std::string helical = write("helical.urdf", R"(<robot name="h"><link name="base"/>
    <joint name="screw" type="helical"><parent link="base"/><child link="nut"/></joint>
    <link name="nut"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial></link></robot>)");
  const std::string not_psd = write("not_psd.toml", R"([robot]
name = "bad"
[[link]]
name = "arm"
type = "revolute"
a = 0.5
mass = 1.0
com = [0.0, 0.0, 0.0]
inertia = [0.1, 0.1, -0.1, 0.0, 0.0, 0.0]
)");
  const Case cases[] = {
      {elbow + " --estimate AID", "AID is an explicit estimate"},
      {elbow + " --estimate XYZ", "expected PFL, SID, DS, GC, NID"},
      {elbow + " --estimate SID:diag=1,x", "'x': expected a number"},
      {elbow + " --estimate payload:min=2,max=1", "payload range"},
      {elbow + " --estimate payload:mass=2", "unknown key 'mass'"},
      {elbow + " --estimate SID --psi-joints 3", "joint 3 outside 1..2"},
      {elbow + " --estimate SID --vmax -1", "v_max = -1"},
      {elbow + " --estimate SID --psi-method best", "--psi-method 'best'"},
      {elbow + " --estimate SID --radii 0", "--radii 0: expected 1 to 1024"},
      {elbow + " --estimate SID --points 12x", "--points '12x': expected a whole number"},
      {elbow + " --estimate AID:" + model("p560.toml"), "the estimate model has 6 joints, the robot 2"},
      {"--model " + broken + " --estimate SID", "does not parse"},
      {"--model /nonexistent.toml --estimate SID", "cannot open"},
      {"--model " + helical + " --estimate SID", "joint 'screw' (link 'nut') has unknown type \"helical\""},
      {"--model " + not_psd + " --estimate SID",
       "link 'arm': the rotational inertia about the centre of mass is not positive semi-definite"},
      {elbow + " --estimate SID --emit-config /nonexistent/dir/x.toml", "does not exist"},
      {elbow + " --estimate SID --vmax 5 --trajectory " + model("p560_trajectory.toml"), "give one"},
      {elbow + " --estimate SID --trajectory " + model("p560_trajectory.toml"), "expected an array of 2 numbers"},
  };
  for (const Case& c : cases) {
    const CliRun r = run("bounds " + c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.args << "\n" << r.err;
  }
}

// An MJCF arm through the CLI: the gallery's iiwa through its overlay, and bad MJCF exits 2 naming
// the file and the element, with nothing written.
TEST(CliBounds, MjcfModelsAndTheirErrors) {
  const CliRun ok = run("bounds --model " + model("iiwa14_overlay.toml") +
                        " --estimate payload:min=0,max=2,offset=0.145 --points 256 --starts 2 --json");
  ASSERT_EQ(ok.status, 0) << ok.err;
  EXPECT_NE(ok.out.find("\"iiwa14\""), std::string::npos) << ok.out;
  const std::string free_joint =
      write("free_joint.xml",
            "<mujoco><worldbody><body name=\"box\"><freejoint name=\"float\"/><inertial "
            "pos=\"0 0 0\" mass=\"1\" diaginertia=\"0.1 0.1 0.1\"/></body></worldbody></mujoco>");
  const std::string rejected = write("rejected.xml", "<mujoco><option integrator=\"implicitfast\"/></mujoco>");
  const std::string out = (std::filesystem::path(free_joint).parent_path() / "never_written.toml").string();
  const std::pair<std::string, std::string> cases[] = {
      {free_joint, "joint 'float' (body 'box') is a free joint"},
      {rejected, "MuJoCo 2.2.2 rejected the file: \"XML Error: invalid keyword: 'implicitfast' Element 'option'"},
      {model("iiwa14.xml") + " --tip link9", "tip body 'link9' does not exist"},
  };
  for (const auto& [args, expected] : cases) {
    const CliRun r = run("bounds --model " + args + " --estimate SID --emit-config " + out);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(args.substr(0, args.find(' '))), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

}  // namespace
