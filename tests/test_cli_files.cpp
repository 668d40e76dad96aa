// The file policy of every command: outputs never replace an existing file without --force, never
// one of the command's inputs (even with --force), and are checked before any work; inputs must be
// regular files (a directory, a FIFO or a device is refused at once, not read); a report that cannot
// be written to stdout is a failure.

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include "cli_fixture.hpp"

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

TEST(CliFiles, AReportThatCannotBeWrittenIsAFailure) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::string command =
      std::string(DYRA_CLI) + " gamma --config " + elbow() + " --samples 200 --json > /dev/full 2>/dev/null";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
}

}  // namespace
