// A command's options listed once: the one text parser both the CLI's flags use, the range and
// choice checks both front ends apply (naming the option as the caller spells it), the help with its
// default, and dyra bounds' list (every member of its request is filled by exactly one option).

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "dyra/io/bounds_setup.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/request_options.hpp"

namespace dyra {
namespace {

struct Toy {
  std::string mode = "fast";
  int points = 16;
  long boxes = 7;
  double gap = 0.01;
  std::optional<double> v_max;
  std::vector<int> joints;
  std::vector<double> q0;
  JointValues freeze;
  bool force = false;
};

const RequestOptions<Toy>& toy_options() {
  static const RequestOptions<Toy> options = {
      {{.flag = "--mode", .keyword = "mode", .help = "how", .choices = {"fast", "slow"}}, &Toy::mode},
      {{.flag = "--points", .keyword = "points", .help = "how many", .min = 16, .max = 1024}, &Toy::points},
      {{.flag = "--boxes", .keyword = "boxes", .help = "boxes"}, &Toy::boxes},
      {{.flag = "--gap", .keyword = "gap", .help = "gap", .min = 0, .max = 1}, &Toy::gap},
      {{.flag = "--vmax", .keyword = "v_max", .help = "speed", .min = 0}, &Toy::v_max},
      {{.flag = "--joints", .keyword = "joints", .help = "joints", .min = 1, .max = 6}, &Toy::joints},
      {{.flag = "--q0", .keyword = "q0", .help = "start"}, &Toy::q0},
      {{.flag = "--freeze", .keyword = "freeze", .help = "frozen"}, &Toy::freeze},
      {{.flag = "--force", .keyword = "force", .help = "replace"}, &Toy::force},
  };
  return options;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(RequestOptions, TextSetsEveryKindOfMember) {
  Toy toy;
  const std::vector<BoundOption> bound = bind_options(toy, toy_options());
  const auto set = [&](std::size_t k, const std::string& text) {
    set_option_from_text(bound[k], text, OptionSpelling::kFlag);
  };
  set(0, "slow");
  set(1, "512");
  set(2, "4000000000");
  set(3, "1e-3");
  set(4, "5.5");
  set(5, "1,3");
  set(6, "0.5,-1e-2");
  set(7, "a=0.5,b=-1");
  set(8, "true");
  EXPECT_EQ(toy.mode, "slow");
  EXPECT_EQ(toy.points, 512);
  EXPECT_EQ(toy.boxes, 4000000000L);
  EXPECT_EQ(toy.gap, 1e-3);
  EXPECT_EQ(toy.v_max, 5.5);
  EXPECT_EQ(toy.joints, (std::vector<int>{1, 3}));
  EXPECT_EQ(toy.q0, (std::vector<double>{0.5, -1e-2}));
  EXPECT_EQ(toy.freeze, (JointValues{{"a", 0.5}, {"b", -1.0}}));
  EXPECT_TRUE(toy.force);
  EXPECT_NO_THROW(check_options(bound, OptionSpelling::kFlag));
}

TEST(RequestOptions, BadTextNamesTheOptionAndWhatWasExpected) {
  Toy toy;
  const std::vector<BoundOption> bound = bind_options(toy, toy_options());
  const auto error = [&](std::size_t k, const std::string& text) {
    return error_of([&] { set_option_from_text(bound[k], text, OptionSpelling::kFlag); });
  };
  EXPECT_EQ(error(1, "1e3"), "--points '1e3': expected a whole number");
  EXPECT_EQ(error(1, "12x"), "--points '12x': expected a whole number");
  EXPECT_EQ(error(3, "nan"), "--gap 'nan': expected a finite number");
  EXPECT_EQ(error(5, "1,x"), "--joints '1,x': 'x' is not a whole number");
  EXPECT_EQ(error(6, "0.5,,1"), "--q0 '0.5,,1': '' is not a finite number");
  EXPECT_NE(error(7, "a"), "");
  EXPECT_EQ(error(8, "yes"), "--force 'yes': expected true or false");
}

TEST(RequestOptions, RangesAndChoicesAreCheckedInTheCallersSpelling) {
  Toy toy;
  const std::vector<BoundOption> bound = bind_options(toy, toy_options());
  const auto error = [&](OptionSpelling spelling) { return error_of([&] { check_options(bound, spelling); }); };
  EXPECT_EQ(error(OptionSpelling::kFlag), "");
  toy.points = 8;
  EXPECT_EQ(error(OptionSpelling::kFlag), "--points 8: expected 16 to 1024");
  EXPECT_EQ(error(OptionSpelling::kKeyword), "points 8: expected 16 to 1024");
  toy.points = 1024;  // the ends are inside
  toy.v_max = -1.0;
  EXPECT_EQ(error(OptionSpelling::kKeyword), "v_max -1: expected at least 0");
  toy.v_max.reset();  // absent: not checked
  toy.gap = std::nan("");
  EXPECT_EQ(error(OptionSpelling::kFlag), "--gap nan: expected 0 to 1");
  toy.gap = 1.0;
  toy.joints = {1, 7};
  EXPECT_EQ(error(OptionSpelling::kFlag), "--joints 1,7: 7 is outside; expected 1 to 6");
  toy.joints.clear();
  toy.mode = "medium";
  EXPECT_EQ(error(OptionSpelling::kKeyword), "mode 'medium': expected one of fast, slow");
}

TEST(RequestOptions, HelpShowsTheRequestsDefaultRangeAndChoices) {
  Toy toy;
  const std::vector<BoundOption> bound = bind_options(toy, toy_options());
  EXPECT_EQ(option_help(bound[0]), "how (default fast; one of fast, slow)");
  EXPECT_EQ(option_help(bound[1]), "how many (default 16; 16 to 1024)");
  EXPECT_EQ(option_help(bound[4]), "speed (at least 0)");  // absent optional: no default
  EXPECT_EQ(option_help(bound[8]), "replace");             // a flag: no default
  toy.points = 64;                                         // the default is the bound object's value
  EXPECT_EQ(option_help(bound[1]), "how many (default 64; 16 to 1024)");
  EXPECT_STREQ(option_type_name(bound[5].target), "INT,...");
  EXPECT_EQ(option_name(toy_options(), &Toy::v_max, OptionSpelling::kFlag), "--vmax");
  EXPECT_EQ(option_name(toy_options(), &Toy::v_max, OptionSpelling::kKeyword), "v_max");
}

// dyra bounds: flags and keywords unique, each member of the request (and of its chain) bound once.
TEST(RequestOptions, BoundsRequestBindsEveryMemberOnce) {
  BoundsRequest request;
  const std::vector<BoundOption> bound = bind_bounds_request(request);
  std::set<std::string> flags, keywords;
  std::set<const void*> targets;
  for (const BoundOption& o : bound) {
    EXPECT_TRUE(flags.insert(std::string(o.info->flag)).second) << o.info->flag;
    EXPECT_TRUE(keywords.insert(std::string(o.info->keyword)).second) << o.info->keyword;
    EXPECT_TRUE(targets.insert(std::visit([](auto* p) -> const void* { return p; }, o.target)).second) << o.info->flag;
    EXPECT_EQ(o.info->flag.substr(0, 2), "--");
  }
  EXPECT_GE(bound.size(), 24u);  // at least the 21 value members of BoundsRequest today and its chain's 3
  EXPECT_NO_THROW(check_options(bound, OptionSpelling::kFlag));  // the defaults are valid
}

}  // namespace
}  // namespace dyra
