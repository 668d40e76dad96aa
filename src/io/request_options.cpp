#include "dyra/io/request_options.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <charconv>
#include <cmath>
#include <type_traits>

#include "dyra/io/csv.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/urdf_file.hpp"

namespace dyra {

namespace {

std::string number_text(double v) { return format_number(v); }
std::string number_text(long v) { return std::to_string(v); }
std::string number_text(int v) { return std::to_string(v); }
std::string number_text(std::uint64_t v) { return std::to_string(v); }

template <class T>
std::string list_text(const std::vector<T>& values) {
  std::string text;
  for (const T& v : values) text += (text.empty() ? "" : ",") + number_text(v);
  return text;
}

// The range as the help and the messages give it: "16 to 16777216", "at least 0", "at most 1".
std::string range_text(const OptionInfo& info) {
  const bool low = std::isfinite(info.min), high = std::isfinite(info.max);
  if (low && high) return fmt::format("{} to {}", format_number(info.min), format_number(info.max));
  if (low) return fmt::format("at least {}", format_number(info.min));
  if (high) return fmt::format("at most {}", format_number(info.max));
  return {};
}

std::string choices_text(const OptionInfo& info) { return fmt::format("{}", fmt::join(info.choices, ", ")); }

bool in_range(const OptionInfo& info, double v) { return std::isnan(v) ? false : v >= info.min && v <= info.max; }

template <class T>
bool parse_integer(const std::string& text, T* value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  return ec == std::errc() && ptr == end && !text.empty();
}

}  // namespace

void set_option_from_text(const BoundOption& option, const std::string& text, OptionSpelling spelling) {
  const std::string name = option.info->name(spelling);
  const auto fail = [&](const std::string& part, const char* expected) {
    return ConfigError(part == text ? fmt::format("{} '{}': expected {}", name, text, expected)
                                    : fmt::format("{} '{}': '{}' is not {}", name, text, part, expected));
  };
  const auto real = [&](const std::string& part) {
    double v = 0.0;
    if (!parse_number(part, &v) || !std::isfinite(v)) throw fail(part, "a finite number");
    return v;
  };
  std::visit(
      [&](auto* p) {
        using T = std::remove_cvref_t<decltype(*p)>;
        if constexpr (std::is_same_v<T, std::string>) {
          *p = text;
        } else if constexpr (std::is_same_v<T, bool>) {
          if (text != "true" && text != "false") throw fail(text, "true or false");
          *p = text == "true";
        } else if constexpr (std::is_same_v<T, double>) {
          *p = real(text);
        } else if constexpr (std::is_same_v<T, std::optional<double>>) {
          *p = real(text);
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          p->clear();
          for (const std::string& part : split_text(text, ',')) p->push_back(real(part));
        } else if constexpr (std::is_same_v<T, std::vector<int>>) {
          p->clear();
          for (const std::string& part : split_text(text, ',')) {
            int v = 0;
            if (!parse_integer(part, &v)) throw fail(part, "a whole number");
            p->push_back(v);
          }
        } else if constexpr (std::is_same_v<T, std::optional<Vector>>) {
          std::vector<double> values;
          for (const std::string& part : split_text(text, ',')) values.push_back(real(part));
          *p = Eigen::Map<const Vector>(values.data(), static_cast<Index>(values.size()));
        } else if constexpr (std::is_same_v<T, JointValues>) {
          *p = parse_freeze_list(text, name);
        } else if constexpr (std::is_same_v<T, std::optional<int>> || std::is_same_v<T, std::optional<std::uint64_t>>) {
          typename T::value_type v{};
          if (!parse_integer(text, &v)) throw fail(text, "a whole number");
          *p = v;
        } else {
          if (!parse_integer(text, p)) throw fail(text, "a whole number");
        }
      },
      option.target);
}

const char* option_type_name(const OptionTarget& target) {
  return std::visit(
      [](auto* p) -> const char* {
        using T = std::remove_cvref_t<decltype(*p)>;
        if constexpr (std::is_same_v<T, std::string>)
          return "TEXT";
        else if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::optional<double>>)
          return "FLOAT";
        else if constexpr (std::is_same_v<T, std::vector<int>>)
          return "INT,...";
        else if constexpr (std::is_same_v<T, std::vector<double>> || std::is_same_v<T, std::optional<Vector>>)
          return "FLOAT,...";
        else if constexpr (std::is_same_v<T, JointValues>)
          return "JOINT=VALUE,...";
        else
          return "INT";
      },
      target);
}

std::string option_value_text(const OptionTarget& target) {
  return std::visit(
      [](auto* p) -> std::string {
        using T = std::remove_cvref_t<decltype(*p)>;
        if constexpr (std::is_same_v<T, std::string>)
          return *p;
        else if constexpr (std::is_same_v<T, bool>)
          return *p ? "true" : "";
        else if constexpr (std::is_same_v<T, std::vector<int>> || std::is_same_v<T, std::vector<double>>)
          return list_text(*p);
        else if constexpr (std::is_same_v<T, std::optional<Vector>>) {
          if (!*p) return std::string();
          return list_text(std::vector<double>((*p)->data(), (*p)->data() + (*p)->size()));
        } else if constexpr (std::is_same_v<T, JointValues>) {
          std::string text;
          for (const auto& [joint, value] : *p)
            text += fmt::format("{}{}={}", text.empty() ? "" : ",", joint, format_number(value));
          return text;
        } else if constexpr (std::is_same_v<T, std::optional<double>> || std::is_same_v<T, std::optional<int>> ||
                             std::is_same_v<T, std::optional<std::uint64_t>>)
          return *p ? number_text(**p) : std::string();
        else
          return number_text(*p);
      },
      target);
}

std::string option_help(const BoundOption& option) {
  const OptionInfo& info = *option.info;
  std::string extra;
  if (const std::string value = option_value_text(option.target);
      !value.empty() && !std::holds_alternative<bool*>(option.target))
    extra = "default " + value;
  if (!info.choices.empty()) extra += (extra.empty() ? "" : "; ") + ("one of " + choices_text(info));
  if (const std::string range = range_text(info); !range.empty()) extra += (extra.empty() ? "" : "; ") + range;
  return extra.empty() ? std::string(info.help) : fmt::format("{} ({})", info.help, extra);
}

void check_options(const std::vector<BoundOption>& options, OptionSpelling spelling) {
  for (const BoundOption& option : options) {
    const OptionInfo& info = *option.info;
    const std::string name = info.name(spelling);
    const auto bad = [&](const std::string& value) {
      return ConfigError(fmt::format("{} {}: expected {}", name, value, range_text(info)));
    };
    std::visit(
        [&](auto* p) {
          using T = std::remove_cvref_t<decltype(*p)>;
          if constexpr (std::is_same_v<T, std::string>) {
            if (info.choices.empty() || (p->empty() && !info.required)) return;
            for (std::string_view c : info.choices)
              if (*p == c) return;
            throw ConfigError(fmt::format("{} '{}': expected one of {}", name, *p, choices_text(info)));
          } else if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, JointValues>) {
            return;
          } else if constexpr (std::is_same_v<T, std::vector<int>> || std::is_same_v<T, std::vector<double>>) {
            for (const auto v : *p)
              if (!in_range(info, static_cast<double>(v)))
                throw ConfigError(fmt::format("{} {}: {} is outside; expected {}", name, list_text(*p), number_text(v),
                                              range_text(info)));
          } else if constexpr (std::is_same_v<T, std::optional<Vector>>) {
            if (!*p) return;
            const std::vector<double> values((*p)->data(), (*p)->data() + (*p)->size());
            for (const double v : values)
              if (!in_range(info, v))
                throw ConfigError(fmt::format("{} {}: {} is outside; expected {}", name, list_text(values),
                                              number_text(v), range_text(info)));
          } else if constexpr (std::is_same_v<T, std::optional<double>> || std::is_same_v<T, std::optional<int>> ||
                               std::is_same_v<T, std::optional<std::uint64_t>>) {
            if (*p && !in_range(info, static_cast<double>(**p))) throw bad(number_text(**p));
          } else {
            if (!in_range(info, static_cast<double>(*p))) throw bad(number_text(*p));
          }
        },
        option.target);
  }
}

}  // namespace dyra
