#include "bindings.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <thread>
#include <type_traits>
#include <vector>

namespace dyra::python {

void run_interruptibly(std::atomic<bool>& cancel, const std::function<void()>& work) {
  std::exception_ptr failure;
  std::atomic<bool> done{false};
  std::thread worker([&] {
    try {
      work();
    } catch (...) {
      failure = std::current_exception();
    }
    done.store(true);
  });
  std::optional<py::error_already_set> interrupt;
  while (!done.load()) {
    {
      py::gil_scoped_release release;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (!interrupt && PyErr_CheckSignals() != 0) {
      interrupt.emplace();  // takes the pending KeyboardInterrupt
      cancel.store(true);
    }
  }
  worker.join();
  if (interrupt) throw *interrupt;
  if (failure) std::rethrow_exception(failure);
}

py::object to_python(const ReportValue& v) {
  using K = ReportValue::Kind;
  switch (v.kind) {
    case K::kNull:
      return py::none();
    case K::kBool:
      return py::bool_(v.boolean);
    case K::kInteger:
      return py::int_(v.integer);
    case K::kUnsigned:
      return py::int_(v.unsigned_integer);
    case K::kNumber:
      return py::float_(v.number);
    case K::kString:
      return py::str(v.text);
    case K::kList: {
      py::list list;
      for (const ReportValue& each : v.items) list.append(to_python(each));
      return list;
    }
    case K::kObject: {
      py::dict d;
      for (std::size_t k = 0; k < v.keys.size(); ++k) d[py::str(v.keys[k])] = to_python(v.items[k]);
      return d;
    }
    case K::kMatrix:
      return py::cast(v.matrix);
  }
  return py::none();
}

py::dict provenance(const Config& c) { return to_python(c.provenance()); }

void merge(py::dict& into, const py::dict& from) {
  for (auto item : from) into[item.first] = item.second;
}

void check_samples_keyword(std::optional<std::uint64_t> samples) {
  if (samples && (*samples < 1 || *samples > kMaxSamples))
    throw std::invalid_argument(fmt::format(
        "samples={}: expected 1 to 2^40 = {}, or None for the count from p and delta", *samples, kMaxSamples));
}

Config with_sampling(Config c, std::optional<std::uint64_t> samples, std::optional<std::uint64_t> seed, int threads,
                     bool reference) {
  check_samples_keyword(samples);
  if (samples) c.monte_carlo.samples = *samples;
  if (seed) c.monte_carlo.seed = *seed;
  c.monte_carlo.threads = threads;
  if (reference) c.monte_carlo.method = MonteCarloMethod::kReference;
  return c;
}

MonteCarloOptions sampling_options(std::optional<std::uint64_t> samples, double p, double delta, std::uint64_t seed,
                                   int threads, bool reference) {
  check_samples_keyword(samples);
  MonteCarloOptions o;
  if (samples) o.samples = *samples;
  o.p = p;
  o.delta = delta;
  o.seed = seed;
  o.threads = threads;
  if (reference) o.method = MonteCarloMethod::kReference;
  return o;
}

namespace {

// One Python value into one request member, with pybind11's own conversions (a float where an int is
// expected is a TypeError, a dict of floats a JointValues).
void set_from_python(const BoundOption& option, const py::handle& value) {
  std::visit(
      [&](auto* target) {
        using T = std::remove_pointer_t<decltype(target)>;
        *target = value.cast<T>();  // stl.h: None for an absent optional
      },
      option.target);
}

const char* python_type_name(const OptionTarget& target) {
  return std::visit(
      [](auto* t) -> const char* {
        using T = std::remove_pointer_t<decltype(t)>;
        if constexpr (std::is_same_v<T, std::string>)
          return "a str";
        else if constexpr (std::is_same_v<T, bool>)
          return "a bool";
        else if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::optional<double>>)
          return "a float";
        else if constexpr (std::is_same_v<T, std::vector<int>>)
          return "a list of int";
        else if constexpr (std::is_same_v<T, std::vector<double>> || std::is_same_v<T, std::optional<Vector>>)
          return "a list of float";
        else if constexpr (std::is_same_v<T, JointValues>)
          return "a dict of joint name to float";
        else
          return "an int";
      },
      target);
}

void set_checked(const BoundOption& option, const py::handle& value, const char* function) {
  try {
    set_from_python(option, value);
  } catch (const py::cast_error&) {
    throw py::type_error(fmt::format("{}() argument '{}': {} is not {}", function, std::string(option.info->keyword),
                                     py::cast<std::string>(py::repr(value)), python_type_name(option.target)));
  }
}

std::string python_value_text(const BoundOption& option) {
  const std::string text = option_value_text(option.target);
  return std::visit(
      [&](auto* target) -> std::string {
        using T = std::remove_pointer_t<decltype(target)>;
        if constexpr (std::is_same_v<T, bool>)
          return *target ? "True" : "False";
        else if constexpr (std::is_same_v<T, std::string>)
          return fmt::format("'{}'", text);
        else if constexpr (std::is_same_v<T, std::vector<int>> || std::is_same_v<T, std::vector<double>>)
          return fmt::format("[{}]", text);
        else if constexpr (std::is_same_v<T, std::optional<Vector>>)
          return text.empty() ? "None" : fmt::format("[{}]", text);
        else if constexpr (std::is_same_v<T, JointValues>)
          return "{}";
        else
          return text.empty() ? "None" : text;
      },
      option.target);
}

}  // namespace

void set_from_arguments(const std::vector<BoundOption>& options, const py::args& args, const py::kwargs& kwargs,
                        const char* function) {
  std::vector<const BoundOption*> positional;
  for (const BoundOption& o : options)
    if (o.info->required) positional.push_back(&o);
  if (args.size() > positional.size())
    throw py::type_error(
        fmt::format("{}() takes {} positional arguments but {} were given", function, positional.size(), args.size()));
  std::vector<bool> given(options.size(), false);
  for (std::size_t k = 0; k < args.size(); ++k) {
    set_checked(*positional[k], args[k], function);
    given[static_cast<std::size_t>(positional[k] - options.data())] = true;
  }
  for (auto item : kwargs) {
    const std::string key = py::cast<std::string>(item.first);
    const auto it =
        std::find_if(options.begin(), options.end(), [&](const BoundOption& o) { return o.info->keyword == key; });
    if (it == options.end()) {
      std::vector<std::string> known;
      for (const BoundOption& o : options) known.emplace_back(o.info->keyword);
      throw py::type_error(fmt::format("{}() got an unexpected keyword argument '{}'; expected one of {}", function,
                                       key, fmt::join(known, ", ")));
    }
    const std::size_t k = static_cast<std::size_t>(it - options.begin());
    if (given[k]) throw py::type_error(fmt::format("{}() got multiple values for argument '{}'", function, key));
    set_checked(*it, item.second, function);
    given[k] = true;
  }
  for (std::size_t k = 0; k < options.size(); ++k)
    if (options[k].info->required && !given[k])
      throw py::type_error(
          fmt::format("{}() missing required argument '{}'", function, std::string(options[k].info->keyword)));
  check_options(options, OptionSpelling::kKeyword);
}

std::string request_doc(const std::vector<BoundOption>& options, const char* function,
                        const std::vector<std::string>& leading, const char* summary) {
  std::vector<std::string> parameters = leading;
  for (const BoundOption& o : options)
    if (o.info->required) parameters.emplace_back(o.info->keyword);
  parameters.emplace_back("*");
  for (const BoundOption& o : options)
    if (!o.info->required) parameters.push_back(fmt::format("{}={}", o.info->keyword, python_value_text(o)));
  std::string doc = fmt::format("{}({})\n\n{}\n\n", function, fmt::join(parameters, ", "), summary);
  for (const BoundOption& o : options) doc += fmt::format("{}: {}\n", o.info->keyword, option_help(o));
  return doc;
}

}  // namespace dyra::python
