// The file policy of every command: outputs never replace an existing file without --force, never
// one of the command's inputs (even with --force), and are checked before any work; inputs must be
// regular files (a directory, a FIFO or a device is refused at once, not read); a report that cannot
// be written to stdout is a failure.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_fixture.hpp"
#include "sanitizers.hpp"

namespace {

std::string elbow() { return source_path("configs/elbow_aid.toml"); }

// Runs `command_prefix OUT` twice on a fresh path: the first writes it; the second, without --force,
// fails with exit 2 and leaves it byte for byte; with --force it succeeds.
void expect_refuses_existing(const std::string& name, const std::string& command_prefix,
                             const std::string& command_suffix = "") {
  const std::string out = (scratch_dir() / name).string();
  std::filesystem::remove(out);
  const CliRun first = run(command_prefix + out + command_suffix);
  ASSERT_EQ(first.status, 0) << command_prefix << "\n" << first.err;
  ASSERT_TRUE(std::filesystem::exists(out)) << command_prefix;
  const std::string before = read_text(out);
  const CliRun second = run(command_prefix + out + command_suffix);
  EXPECT_EQ(second.status, 2) << command_prefix;
  EXPECT_NE(second.err.find("exists; pass --force"), std::string::npos) << second.err;
  EXPECT_EQ(read_text(out), before) << command_prefix;
  const CliRun forced = run(command_prefix + out + command_suffix + " --force");
  EXPECT_EQ(forced.status, 0) << command_prefix << "\n" << forced.err;
}

TEST(CliFiles, EveryOutputRefusesAnExistingFileWithoutForce) {
  expect_refuses_existing("worst.txt", "gamma --config " + elbow() + " --samples 200 --worst-delta ");
  expect_refuses_existing("table.csv", "table " + elbow() + " --samples 200 --out ");
  expect_refuses_existing("refine.txt",
                          "refine --config " + elbow() + " --samples 200 --starts 1 --random-starts 0 --out-delta ");
  expect_refuses_existing("bounds.toml", "bounds --model " + source_path("models/elbow.toml") +
                                             " --estimate PFL --points 64 --starts 1 --emit-config ");
  expect_refuses_existing("sim.csv", "simulate --config " + elbow() + " --model " + source_path("models/elbow.toml") +
                                         " --estimate PFL --trajectory " + source_path("models/elbow_trajectory.toml") +
                                         " --duration 0.1 --out ");
}

TEST(CliFiles, NoOutputGoesOntoAnInputEvenWithForce) {
  const std::string cfg = write("input_cfg.toml", read_text(elbow()));
  const std::string model = write("input_model.toml", read_text(source_path("models/elbow.toml")));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"gamma --config " + cfg + " --samples 100 --force --worst-delta " + cfg, cfg},
      {"table " + cfg + " --samples 100 --force --out " + cfg, cfg},
      {"bounds --model " + model + " --estimate PFL --points 64 --starts 1 --force --emit-config " + model, model},
      {"refine --config " + cfg + " --samples 100 --force --out-delta " + cfg, cfg},
  };
  for (const auto& [args, input] : cases) {
    const std::string before = read_text(input);
    const CliRun r = run(args);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_NE(r.err.find("input of this command"), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(read_text(input), before) << args;
  }
}

TEST(CliFiles, OutputPathsAreCheckedBeforeAnyWork) {
  const CliRun r = run("gamma --config " + source_path("configs/p560.toml") +
                       " --samples 100000000 --worst-delta /nonexistent_dir/worst.txt");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("directory '/nonexistent_dir' does not exist"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

// Every file a command reads is one of its inputs, however it is reached (the URDF an overlay
// names); two outputs on one file, a directory, or an unwritable directory are refused before any
// work (issue 37 items 1, 2 and 5).
TEST(CliFiles, OutputsOnFilesReadThroughOthersOnEachOtherOrUnwritableAreRefused) {
  const std::string urdf = write("through.urdf", read_text(source_path("models/ur5.urdf")));
  const std::string overlay = write("through.toml", "[urdf]\nfile = \"through.urdf\"\n");
  const std::string before = read_text(urdf);
  const CliRun through =
      run("bounds --model " + overlay + " --estimate PFL --points 64 --starts 1 --force --emit-config " + urdf);
  EXPECT_EQ(through.status, 2) << through.err;
  EXPECT_NE(through.err.find("read through another file"), std::string::npos) << through.err;
  EXPECT_EQ(read_text(urdf), before);

  const std::string twice = (scratch_dir() / "twice.csv").string();
  std::filesystem::remove(twice);
  const CliRun same = run("simulate --config " + elbow() + " --model " + source_path("models/elbow.toml") +
                          " --estimate PFL --trajectory " + source_path("models/elbow_trajectory.toml") +
                          " --duration 0.1 --out " + twice + " --plot " + twice);
  EXPECT_EQ(same.status, 2);
  EXPECT_NE(same.err.find("--plot " + twice + ": the same file as --out"), std::string::npos) << same.err;
  EXPECT_FALSE(std::filesystem::exists(twice));

  const CliRun directory = run("gamma --config " + elbow() + " --samples 100 --worst-delta " + scratch_dir().string());
  EXPECT_EQ(directory.status, 2);
  EXPECT_NE(directory.err.find("that is a directory; expected a file path"), std::string::npos) << directory.err;

  // /proc/self takes no new files, for root too; the check comes before the 10^8 samples.
  const CliRun unwritable = run("gamma --config " + source_path("configs/p560.toml") +
                                " --samples 100000000 --worst-delta /proc/self/worst.txt");
  EXPECT_EQ(unwritable.status, 2);
  EXPECT_NE(unwritable.err.find("directory '/proc/self' is not writable"), std::string::npos) << unwritable.err;
}

TEST(CliFiles, InputsThatAreNotRegularFilesAreRefusedAtOnce) {
  const std::string fifo = (scratch_dir() / "input.fifo").string();
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string dir = scratch_dir().string();
  // `timeout` turns a hang into status 124, a failure of this test rather than of the suite.
  for (const std::string& bad : {fifo, dir, std::string("/dev/zero")}) {
    for (const std::string& args :
         {"gamma --config " + bad + " --samples 10", "eval --config " + elbow() + " --delta " + bad,
          "bounds --model " + bad + ".toml --estimate PFL", "bounds --model " + bad + " --estimate PFL",
          "simulate --config " + elbow() + " --model " + source_path("models/elbow.toml") +
              " --estimate PFL --trajectory " + bad}) {
      const CliRun r = run("--version >/dev/null; timeout 20 " + std::string(DYRA_CLI) + " " + args);
      EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
      if (args.find(".toml --estimate") == std::string::npos)
        EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << args << "\n" << r.err;
    }
  }
}

// A /proc file is "regular" but may wait for data forever (/proc/kmsg) or report size 0 whatever
// it holds: the read is non-blocking and capped, so either way it is an error, never a hang.
TEST(CliFiles, ProcFilesThatNeverEndAreRefusedNotWaitedOn) {
  if (!std::filesystem::exists("/proc/kmsg")) GTEST_SKIP() << "no /proc/kmsg here";
  for (const std::string& args :
       {std::string("bounds --model /proc/kmsg --estimate PFL"), std::string("gamma --config /proc/kmsg"),
        "bounds --model " + write("kmsg_overlay.toml", "[urdf]\nfile = \"/proc/kmsg\"\n") + " --estimate PFL"}) {
    const CliRun r = run("--version >/dev/null; timeout 20 " + std::string(DYRA_CLI) + " " + args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("/proc/kmsg"), std::string::npos) << args << "\n" << r.err;
  }
}

TEST(CliFiles, AReportThatCannotBeWrittenIsAFailure) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::string command =
      std::string(DYRA_CLI) + " gamma --config " + elbow() + " --samples 200 --json > /dev/full 2>/dev/null";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
}

}  // namespace

namespace {

const char* kResumeSweep = R"([model]
name = "resume"
dof = 2
[uncertainty]
alpha_M = 0.2
alpha_Psi = 5.0
[controller]
type = "pd"
Kp = 1000.0
Kd = 63.3
[sampling]
samples = 100
seed = 1
[[sweep.axis]]
key = "uncertainty.alpha_M"
values = [0.1, 0.2, 0.3, 0.4]
)";

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

// Resume continues only the same run, and only past a row torn at the very end.
TEST(CliHardening, SweepResumeRefusesOtherRunsAndDamagedRows) {
  const std::string cfg = write("resume_sweep.toml", kResumeSweep);
  const std::string out = (scratch_dir() / "resume_sweep.csv").string();
  std::filesystem::remove(out);
  ASSERT_EQ(run("sweep --config " + cfg + " --out " + out + " --quiet").status, 0);
  const std::string good = read_text(out);
  CliRun r = run("sweep --config " + cfg + " --out " + out + " --resume --quiet --seed 2");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("seed 1 and 100 samples"), std::string::npos) << r.err;
  r = run("sweep --config " + cfg + " --out " + out + " --resume --quiet --samples 101");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(read_text(out), good);
  // A damaged row in the middle, a duplicate and garbage are errors naming the line; the file stays.
  auto lines = lines_of(good);
  const std::size_t first_row = lines.size() - 4;
  const std::vector<std::pair<std::string, std::string>> damages = {
      {"1,0.2,100,abc,0,inf,nan,5,0.001", "is not a number"},
      {lines[first_row], "appears twice"},
      {"garbage", "fields, expected"},
  };
  for (const auto& [row, message] : damages) {
    auto damaged = lines;
    damaged[first_row + 1] = row;
    const std::string text = joined(damaged);
    std::ofstream(out, std::ios::trunc) << text;
    r = run("sweep --config " + cfg + " --out " + out + " --resume --quiet");
    EXPECT_EQ(r.status, 2) << row;
    EXPECT_NE(r.err.find("line " + std::to_string(first_row + 2)), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(read_text(out), text);
  }
  // Windows line endings: named as such (not a comparison quoting an invisible \r), for resume and plot.
  std::string crlf;
  for (const std::string& line : lines) crlf += line + "\r\n";
  std::ofstream(out, std::ios::trunc | std::ios::binary) << crlf;
  for (const std::string& command : {"sweep --config " + cfg + " --out " + out + " --resume --quiet",
                                     "plot " + out + " --out " + (scratch_dir() / "crlf.png").string()}) {
    r = run(command);
    EXPECT_EQ(r.status, 2) << command;
    EXPECT_NE(r.err.find("line 1 ends in CR LF (Windows line endings)"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
    EXPECT_EQ(read_text(out), crlf);
  }
  // A torn last row is dropped and recomputed.
  auto torn = lines;
  torn.pop_back();
  std::ofstream(out, std::ios::trunc) << joined(torn) << "3,0.4,10";
  r = run("sweep --config " + cfg + " --out " + out + " --resume --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(lines_of(read_text(out)).size(), lines.size());
}

// With refine and certify columns a resume keeps its rows (it once recomputed them all).
TEST(CliHardening, SweepResumeKeepsRowsWithRefineAndCertifyColumns) {
  std::string text = kResumeSweep;
  text.insert(text.find("[[sweep.axis]]"), "[sweep]\nrefine = true\ncertify = true\n");
  // Every point refines (a worst-case search) twice: two points under the sanitizers, three in release.
  const int points = DYRA_UNDER_ASAN ? 2 : 3;
  text.replace(text.find("values = [0.1, 0.2, 0.3, 0.4]"), 29,
               points == 2 ? "values = [0.1, 0.2]" : "values = [0.1, 0.2, 0.3]");
  const std::string cfg = write("resume_refine.toml", text);
  const std::string out = (scratch_dir() / "resume_refine.csv").string();
  std::filesystem::remove(out);
  ASSERT_EQ(run("sweep --config " + cfg + " --out " + out).status, 0);
  auto lines = lines_of(read_text(out));
  lines.pop_back();
  std::ofstream(out, std::ios::trunc) << joined(lines);
  const CliRun r = run("sweep --config " + cfg + " --out " + out + " --resume");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(points) + " points in " + out + " (1 new)"), std::string::npos) << r.out;
}

TEST(CliHardening, TableQuotesNamesWithCommasAndQuotes) {
  std::string text = read_text(elbow());
  text.replace(text.find("name = \"AID\""), 12, "name = 'AID, \"tuned\"'");
  const std::string cfg = write("quoted_name.toml", text);
  const std::string out = (scratch_dir() / "quoted.csv").string();
  std::filesystem::remove(out);
  ASSERT_EQ(run("table " + cfg + " --samples 100 --out " + out).status, 0);
  EXPECT_NE(read_text(out).find("\n\"AID, \"\"tuned\"\"\",0.2523,"), std::string::npos) << read_text(out);
}

TEST(CliHardening, StopAtFirstUnstableStopsWhateverTheSampleCount) {
  const CliRun r =
      run("--version > /dev/null; timeout 60 " + std::string(DYRA_CLI) + " gamma --config " +
          source_path("configs/elbow_sid.toml") + " --stop-at-first-unstable --samples 1000000000000 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"stopped_early\":true"), std::string::npos) << r.out;
}

// A thread pool that cannot be created (address space limited) is a message and exit 1, not SIGABRT.
TEST(CliHardening, AnExceptionOutsideTheCommandsIsAMessageAndExitOne) {
#if DYRA_UNDER_ASAN
  GTEST_SKIP() << "ASan needs more address space than the limit leaves";
#else
  const CliRun r = run("--version > /dev/null; ulimit -v 300000; " + std::string(DYRA_CLI) + " gamma --config " +
                       source_path("configs/p560.toml") + " --threads 200 --samples 2000");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("dyra: "), std::string::npos) << r.err;
#endif
}

TEST(CliHardening, HugeSpeedBoundsAreRefused) {
  const CliRun r = run("bounds --model " + source_path("models/elbow.toml") + " --estimate SID --vmax 1e300");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("at most 1e6 rad/s"), std::string::npos) << r.err;
}

// --ts 1e20 gave an all-zero discrete input map (issue 37 item 8): sampling times are in (0, 1] s.
TEST(CliHardening, SamplingTimesPastOneSecondAreRefused) {
  const std::string sim = "simulate --config " + elbow() + " --model " + source_path("models/elbow.toml") +
                          " --estimate PFL --trajectory " + source_path("models/elbow_trajectory.toml") +
                          " --duration 0.1 --ts ";
  const std::string controller =
      "controller --config " + elbow() + " --q " + source_path("results/design_elbow_q.toml") + " --ts 1e20";
  for (const std::string& args : {controller, sim + "1e300", sim + "2"}) {
    const CliRun r = run(args);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_NE(r.err.find("expected a sampling time in (0, 1] s"), std::string::npos) << args << "\n" << r.err;
  }
  const CliRun ok = run(sim + "0.01");
  EXPECT_EQ(ok.status, 0) << ok.err;
}

TEST(CliHardening, InputsThatWouldBeSilentlyWrongAreErrors) {
  const CliRun unknown = run("gama --config " + elbow());
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.err.find("unknown command 'gama'; expected one of gamma, eval"), std::string::npos) << unknown.err;
  const CliRun to_nan = run("margin --config " + elbow() + " --axis uncertainty.alpha_M --to nan");
  EXPECT_EQ(to_nan.status, 2);
  EXPECT_NE(to_nan.err.find("--to 'nan': expected a finite number"), std::string::npos) << to_nan.err;
  // --samples and --set sampling.samples both set the count: neither silently wins.
  const CliRun count = run("gamma --config " + elbow() + " --set sampling.samples=100 --samples 200");
  EXPECT_EQ(count.status, 2);
  EXPECT_NE(count.err.find("--samples and --set sampling.samples: give one"), std::string::npos) << count.err;
  const CliRun twice =
      run("bounds --model " + source_path("models/elbow.toml") + " --estimate SID --psi-joints 1,1 --points 16");
  EXPECT_EQ(twice.status, 2);
  EXPECT_NE(twice.err.find("joint 1 listed twice"), std::string::npos) << twice.err;
  const CliRun newline =
      run("gamma --config " + elbow() + " --samples 10 --set \"$(printf 'uncertainty.alpha_M=0.1\\nx=1')\"");
  EXPECT_EQ(newline.status, 2);
  EXPECT_NE(newline.err.find("control character"), std::string::npos) << newline.err;
  // A path or name with a newline would forge a line in the headers of every output.
  const CliRun path = run("gamma --config " + elbow() + " --samples 10 --worst-delta \"$(printf 'w\\nx.txt')\"");
  EXPECT_EQ(path.status, 2);
  EXPECT_NE(path.err.find("has a control character (code 10)"), std::string::npos) << path.err;
  const std::string named =
      write("newline_name.toml", "[robot]\nname = \"arm\\n# forged\"\n" +
                                     read_text(source_path("models/elbow.toml"))
                                         .substr(read_text(source_path("models/elbow.toml")).find("[[link]]")));
  const CliRun robot = run("bounds --model " + named + " --estimate SID --points 16");
  EXPECT_EQ(robot.status, 2);
  EXPECT_NE(robot.err.find("robot name 'arm\\n# forged' has a control character"), std::string::npos) << robot.err;
}

TEST(CliHardening, AnOverflowingDeltaIsAFailureNotAVerdict) {
  // The witness of a short run, scaled until A_bar overflows: undecided, so exit 1 and no "unstable".
  const std::string witness = (scratch_dir() / "witness.txt").string();
  std::filesystem::remove(witness);
  ASSERT_EQ(run("gamma --config " + elbow() + " --samples 50 --worst-delta " + witness).status, 0);
  std::ifstream in(witness);
  std::string line, scaled;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream fields(line);
    for (std::string field; std::getline(fields, field, ',');)
      scaled += fmt::format("{:.17g} ", std::stod(field) * 1e307);
    scaled += "\n";
  }
  const std::string huge = write("huge_delta.txt", scaled);
  const CliRun r = run("eval --config " + elbow() + " --delta " + huge + " --json");
  EXPECT_EQ(r.status, 1) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "failed");
  EXPECT_TRUE(j["block_norms"][0].is_number()) << r.out;  // finite norms although their squares overflow
  EXPECT_NE(r.err.find("could not be evaluated"), std::string::npos) << r.err;
}

TEST(CliHardening, AHeatmapOfOneFiniteValueIsDrawn) {
  const std::string cfg = write("one_cell.toml", R"([model]
name = "AID"
dof = 2
[uncertainty]
alpha_M = 0.2523
alpha_Psi = 9.092
[controller]
Kp = 1000.0
Kd = 63.3
[sampling]
samples = 200
[[sweep.axis]]
key = "uncertainty.alpha_M"
values = [0.1]
[[sweep.axis]]
key = "uncertainty.alpha_Psi"
values = [5.0]
)");
  const std::string csv = (scratch_dir() / "one_cell.csv").string(), png = csv + ".png";
  std::filesystem::remove(csv);
  std::filesystem::remove(png);
  ASSERT_EQ(run("sweep --config " + cfg + " --out " + csv + " --quiet").status, 0);
  const CliRun r = run("plot " + csv + " --out " + png);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(png));

  // The same point twice with another gamma_hat (two runs' rows in one file) is refused naming both
  // lines; an identical repeat is drawn once; gamma_hat = NaN is drawn as its own class (issue 37 item 10).
  const std::string text = read_text(csv);
  const std::size_t row_start = text.rfind('\n', text.size() - 2) + 1;
  std::string row = text.substr(row_start);
  std::vector<std::string> fields;
  for (std::size_t at = 0, next; at <= row.size(); at = next + 1) {
    next = row.find_first_of(",\n", at);
    if (next == std::string::npos) next = row.size();
    fields.push_back(row.substr(at, next - at));
    if (row[next] == '\n') break;
  }
  const auto header_start = text.rfind('\n', row_start - 2) + 1;
  const std::string header = text.substr(header_start, row_start - header_start);
  const int gamma_at = [&] {
    int k = 0;
    for (std::size_t at = 0; at < header.size(); ++k) {
      const std::size_t next = std::min(header.find_first_of(",\n", at), header.size());
      if (header.substr(at, next - at) == "gamma_hat") return k;
      at = next + 1;
    }
    return -1;
  }();
  ASSERT_GE(gamma_at, 0);
  auto with_gamma = [&](const std::string& value) {
    std::vector<std::string> f = fields;
    f[gamma_at] = value;
    std::string out;
    for (std::size_t k = 0; k < f.size(); ++k) out += (k ? "," : "") + f[k];
    return out + "\n";
  };
  const std::string twice = write("twice.csv", text + with_gamma("123.5"));
  const CliRun dup = run("plot " + twice + " --out " + twice + ".png");
  EXPECT_EQ(dup.status, 2);
  EXPECT_NE(dup.err.find("is on line"), std::string::npos) << dup.err;
  EXPECT_NE(dup.err.find("with gamma_hat"), std::string::npos) << dup.err;
  const std::string same = write("same.csv", text + row);
  EXPECT_EQ(run("plot " + same + " --out " + same + ".png").status, 0);
  const std::string nan = write("nan.csv", text.substr(0, row_start) + with_gamma("nan"));
  const CliRun drawn = run("plot " + nan + " --out " + nan + ".png");
  EXPECT_EQ(drawn.status, 0) << drawn.err;
  EXPECT_TRUE(std::filesystem::exists(nan + ".png"));
}

}  // namespace
