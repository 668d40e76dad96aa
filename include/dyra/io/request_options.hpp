#pragma once
// A command's options, listed once: each option's flag, its Python keyword, its help, its range or
// choices, and the request member it fills, whose initializer is its default. The CLI binds its flags
// from this list and the Python module its keywords, so neither front end retypes an option, a
// default or a range; check_options applies the ranges and choices for both, naming the option as
// the caller spells it.

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "dyra/core/fwd.hpp"

namespace dyra {

// How a front end names an option in its messages: "--vmax" or "v_max".
enum class OptionSpelling { kFlag, kKeyword };

struct OptionInfo {
  std::string_view flag;                                  // "--vmax"
  std::string_view keyword;                               // "v_max"
  std::string_view help;                                  // without the default, which comes from the request
  double min = -std::numeric_limits<double>::infinity();  // numbers (every element of a list)
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string_view> choices = {};  // strings: the values allowed (empty: any)
  bool required = false;
  std::string_view excludes = {};  // the flag of an option this one cannot be given with
  std::string name(OptionSpelling spelling) const {
    return std::string(spelling == OptionSpelling::kFlag ? flag : keyword);
  }
};

using JointValues = std::map<std::string, double>;  // "joint=value,..." on the command line (parse_freeze_list)

// Where an option's value lives: a member of one request object.
using OptionTarget = std::variant<std::string*, bool*, int*, long*, double*, std::uint64_t*, std::optional<double>*,
                                  std::optional<int>*, std::optional<std::uint64_t>*, std::vector<int>*,
                                  std::vector<double>*, JointValues*, std::optional<Vector>*>;

template <class Request>
struct RequestOption {
  using Member =
      std::variant<std::string Request::*, bool Request::*, int Request::*, long Request::*, double Request::*,
                   std::uint64_t Request::*, std::optional<double> Request::*, std::optional<int> Request::*,
                   std::optional<std::uint64_t> Request::*, std::vector<int> Request::*, std::vector<double> Request::*,
                   JointValues Request::*, std::optional<Vector> Request::*>;
  OptionInfo info;
  Member member;
};

template <class Request>
using RequestOptions = std::vector<RequestOption<Request>>;

// One option bound to one request object, as a front end fills it.
struct BoundOption {
  const OptionInfo* info;
  OptionTarget target;
};

template <class Request>
std::vector<BoundOption> bind_options(Request& request, const RequestOptions<Request>& options) {
  std::vector<BoundOption> bound;
  bound.reserve(options.size());
  for (const RequestOption<Request>& o : options)
    bound.push_back({&o.info, std::visit([&](auto member) -> OptionTarget { return &(request.*member); }, o.member)});
  return bound;
}

// The option that fills `member`, as `spelling` names it. Throws std::logic_error when no option does.
template <class Request, class T>
std::string option_name(const RequestOptions<Request>& options, T Request::*member, OptionSpelling spelling) {
  for (const RequestOption<Request>& o : options)
    if (const auto* m = std::get_if<T Request::*>(&o.member); m && *m == member) return o.info.name(spelling);
  throw std::logic_error("option_name: no option fills this member");
}

// The option bound to the member at `member` (an address inside the bound request), as `spelling`
// names it. Throws std::logic_error when none is.
template <class T>
std::string option_name(const std::vector<BoundOption>& bound, const T* member, OptionSpelling spelling) {
  for (const BoundOption& o : bound)
    if (const auto* p = std::get_if<T*>(&o.target); p && *p == member) return o.info->name(spelling);
  throw std::logic_error("option_name: no option is bound to this member");
}

// Each option's value against its range and choices: a ConfigError naming the option, its value and
// what was expected ("--points 8: expected 16 to 16777216").
void check_options(const std::vector<BoundOption>& options, OptionSpelling spelling);

// Sets the option from its command-line text: numbers as decimal text (integers whole), lists comma
// separated ("1,2,3"), joint values as "joint=value,...", flags "true" or "false". A ConfigError names
// the option, the text and what was expected.
void set_option_from_text(const BoundOption& option, const std::string& text, OptionSpelling spelling);

// What the value looks like, for the help: "TEXT", "INT", "FLOAT", "INT,...", "JOINT=VALUE,...".
const char* option_type_name(const OptionTarget& target);

// The value as text, as a default in the help ("16384", "tightest-minv"); empty for an absent optional,
// an empty string or list, and false.
std::string option_value_text(const OptionTarget& target);

// "--points INT  Sobol points per search (default 16384; 16 to 16777216)": the help with its default
// and its range or choices, as both front ends print it.
std::string option_help(const BoundOption& option);

}  // namespace dyra
