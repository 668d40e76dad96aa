#include "bindings.hpp"

#include <fmt/format.h>

#include <chrono>
#include <exception>
#include <thread>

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

}  // namespace dyra::python
