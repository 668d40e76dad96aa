// The text readers under every input file: numbers, NUL bytes, quoting of user text in messages,
// and Delta files parsed from memory.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "dyra/io/config.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/delta_file.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/q_study_csv.hpp"
#include "scratch_files.hpp"

namespace dyra {
namespace {

using namespace std::string_literals;

TEST(ParseNumber, ReadsBackEveryNumberFormatNumberWrites) {
  for (double v : {0.0, -0.0, 1.0, -2.5, 0.1, 1e-310, -4.9e-324, 2.2250738585072014e-308, 1.7976931348623157e308,
                   std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
    double back = 0.0;
    ASSERT_TRUE(parse_number(format_number(v), &back)) << format_number(v);
    EXPECT_EQ(back, v) << format_number(v);
  }
  double nan = 0.0;
  ASSERT_TRUE(parse_number("nan", &nan));
  EXPECT_TRUE(std::isnan(nan));
}

TEST(ParseNumber, RefusesAnythingButOneWholeNumber) {
  double v = 7.0;
  for (const std::string& text : {""s, " 1"s, "1 "s, "1x"s, "abc"s, "1e400"s, "-1e400"s,
                                  "1.5\0"
                                  "9"s,
                                  "1,5"s, "infinity"s, "nan(1)"s, "--1"s}) {
    EXPECT_FALSE(parse_number(text, &v)) << "'" << printable(text) << "'";
    EXPECT_EQ(v, 7.0);
  }
}

TEST(InputText, PrintableEscapesControlCharacters) {
  EXPECT_EQ(printable("a\nb\tc\x01"s + '\0'), "a\\nb\\tc\\x01\\x00");
  EXPECT_EQ(printable("plain"), "plain");
}

using testing::write_scratch;

TEST(InputText, ANulByteInATextFileIsAnErrorNamingItsLine) {
  const std::string content = "[model]\nname = \"a\"\nKp = 1"s + '\0' + "0\n";
  const std::string path = write_scratch("nul.toml", content);
  try {
    read_text_file(path, "config file");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":3: a NUL byte"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_config(path), ConfigError);
  EXPECT_EQ(read_input_file(path, "sweep CSV"), content);  // binary-safe for the readers that check it
}

TEST(OutputFiles, ANewFileIsNeverWrittenOverAnExistingOne) {
  const auto path = testing::scratch_dir() / "new.csv";
  std::filesystem::remove(path);
  ASSERT_TRUE(write_new_file_atomically(path.string(), "first\n"));
  EXPECT_FALSE(write_new_file_atomically(path.string(), "second\n"));
  std::ifstream in(path);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, "first\n");
  for (const auto& entry : std::filesystem::directory_iterator(path.parent_path()))
    EXPECT_EQ(entry.path().string().find(path.string() + ".tmp."), std::string::npos) << entry.path();
}

TEST(DeltaText, NumbersAreWholeTokensAndSubnormalsAreNumbers) {
  const UncertaintyStructure s = manipulator_uncertainty(1, 1, 2);
  EXPECT_EQ(parse_delta_text("0.5, 0, 0\n0, 1e-310, -0.25\n", "mem", s)(1, 1), 1e-310);
  for (const std::string& text : {"0.5, 0, 0\n0, 1.5"s + '\0' + "7, 0\n", "0.5, 0, 0\n0, 1e400, 0\n"s,
                                  "0.5, 0, 0\n0, nan, 0\n"s, "0.5 0\n0 1 0\n"s}) {
    EXPECT_THROW(parse_delta_text(text, "mem", s), ConfigError) << printable(text);
  }
  try {
    parse_delta_text("0.5, 0, 0\n0, 2x, 0\n", "mem", s);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("mem:2: '2x' is not a finite number"), std::string::npos) << e.what();
  }
}

TEST(QStudyRow, ReadsBackWhatItWritesAndRefusesCountsNoFieldHolds) {
  QStudyRun run;
  run.run = 41;
  run.group = 2;
  run.threshold = 0.5;
  run.order = 7;
  run.q_norm = 0.125;
  run.loop_norm = 0.25;
  const std::string line = q_study_row(run, 10.0);
  QStudyRun back;
  ASSERT_TRUE(parse_q_study_row(line, &back)) << line;
  EXPECT_EQ(back.run, 41u);
  EXPECT_EQ(back.group, 2);
  EXPECT_EQ(back.order, 7);
  EXPECT_EQ(q_study_row(back, 10.0), line);
  // The fields are run, group (1-based), threshold, order, ...: replace one at a time.
  auto with_field = [&](std::size_t index, const std::string& text) {
    std::vector<std::string> fields = split_text(line, ',');
    fields[index] = text;
    std::string out = fields[0];
    for (std::size_t k = 1; k < fields.size(); ++k) out.append(",").append(fields[k]);
    return out;
  };
  for (const auto& [index, text] : std::vector<std::pair<std::size_t, const char*>>{
           {1, "-9223372036854775808"}, {1, "0"}, {1, "2147483649"}, {3, "2147483648"}, {3, "-1"}, {0, "-1"}})
    EXPECT_FALSE(parse_q_study_row(with_field(index, text), &back)) << with_field(index, text);
}

}  // namespace
}  // namespace dyra
