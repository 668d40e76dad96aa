#pragma once
// A request's options as CLI11 flags: each flag from its RequestOption (help with the default, range
// and choices), its text set through the library's one parser, so the CLI retypes nothing.

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "dyra/io/input_error.hpp"
#include "dyra/io/request_options.hpp"

namespace dyra::cli {

inline void add_request_flags(CLI::App* sub, const std::vector<BoundOption>& options) {
  for (const BoundOption& option : options) {
    const std::string flag(option.info->flag);
    CLI::Option* added = nullptr;
    if (bool* const* flag_value = std::get_if<bool*>(&option.target)) {
      bool* const value = *flag_value;
      if (*value)  // a flag whose default is true turns it off (--no-joint-limits)
        added = sub->add_flag_function(
            flag, [value](std::int64_t) { *value = false; }, option_help(option));
      else
        added = sub->add_flag(flag, *value, option_help(option));
    } else {
      added = sub->add_option_function<std::string>(
          flag,
          [option](const std::string& text) {
            try {
              set_option_from_text(option, text, OptionSpelling::kFlag);
            } catch (const ConfigError& e) {
              throw CLI::ValidationError(e.what());
            }
          },
          option_help(option));
      added->type_name(option_type_name(option.target));
    }
    if (option.info->required) added->required();
  }
  for (const BoundOption& option : options)
    if (!option.info->excludes.empty())
      sub->get_option(std::string(option.info->flag))->excludes(std::string(option.info->excludes));
}

}  // namespace dyra::cli
