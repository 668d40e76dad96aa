#include "dyra/io/sweep_file.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <vector>

#include "core/packing.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/sweep_csv.hpp"
#include "dyra/mpi/distributed.hpp"

namespace dyra {

namespace {

constexpr int kExitConfigError = 2;

std::string to_bytes(const std::vector<std::uint64_t>& words) {
  std::string bytes(words.size() * sizeof(std::uint64_t), '\0');
  if (!words.empty()) std::memcpy(bytes.data(), words.data(), bytes.size());
  return bytes;
}

std::vector<std::uint64_t> from_bytes(const std::string& bytes) {
  if (bytes.size() % sizeof(std::uint64_t) != 0) throw std::runtime_error("sweep point: a torn message");
  std::vector<std::uint64_t> words(bytes.size() / sizeof(std::uint64_t));
  if (!words.empty()) std::memcpy(words.data(), bytes.data(), bytes.size());
  return words;
}

}  // namespace

std::vector<std::uint64_t> pack_sweep_point(const SweepPointResult& result) {
  std::vector<std::uint64_t> words;
  pack_fields(words, result);
  return words;
}

SweepPointResult unpack_sweep_point(const std::vector<std::uint64_t>& words) {
  SweepPointResult result;
  std::size_t k = 0;
  unpack_fields(words, k, result);
  if (k != words.size()) throw std::runtime_error("unpack_sweep_point: trailing words");
  return result;
}

SweepFileSummary run_sweep_file(const Config& config, const SweepFileOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (config.sweep.axes.empty())
    throw ConfigError(fmt::format("{}: no [[sweep.axis]] tables; expected at least one axis", config.path));
  if (options.out.empty()) throw ConfigError("sweep: no output file given");
  const std::string& out = options.out;
  // Every point's model is checked before anything is written (every rank: each builds its own).
  const std::size_t n = config.sweep.size();
  if (n > kMaxSweepPoints)  // a grid built in memory; the config reader refuses it first
    throw ConfigError(
        fmt::format("{}: the sweep grid has {} points; expected at most {}", config.path, n, kMaxSweepPoints));
  for (std::size_t i = 0; i < n; ++i) (void)config.at(config.sweep.coordinates(i)).make_model();

  SweepFileSummary summary;
  summary.points = n;
  summary.ranks = Cluster::size();
  // Rank 0 owns the file: resume state, header, rows. The others learn which points are left.
  const bool writer = Cluster::rank() == 0;
  SweepCsvState state;
  state.done.assign(n, false);
  std::optional<SweepCsvAppender> appender;
  if (writer) {
    try {
      // The lock comes first: a second dyra resuming a file this one writes must not read or cut it.
      const auto exists_error = [&] {
        return ConfigError(
            fmt::format("--out {}: the file exists; pass --resume to continue it, or choose another", out));
      };
      if (options.resume && std::filesystem::exists(out)) {
        appender.emplace(out);
        state = read_sweep_csv(out, config);
        appender->truncate(state.valid_bytes);  // drop a row cut short by a kill
      } else if (std::filesystem::exists(out)) {
        throw exists_error();
      } else {
        if (!write_new_file_atomically(out, sweep_csv_header(config) + sweep_csv_columns(config)))
          throw exists_error();  // another process created it since the check
        appender.emplace(out);
      }
    } catch (const std::exception& e) {
      if (!Cluster::distributed()) throw;
      Cluster::abort(fmt::format("dyra: error: {}", e.what()), kExitConfigError);
    }
  }
  std::string done_bits(n, '0');
  for (std::size_t i = 0; i < n; ++i) done_bits[i] = state.done[i] ? '1' : '0';
  Cluster::broadcast(done_bits);
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < n; ++i)
    if (done_bits[i] == '0') todo.push_back(i);
  summary.already_done = n - todo.size();

  SweepOptions sweep_options;
  sweep_options.monte_carlo = config.monte_carlo;
  sweep_options.warm_start = config.sweep_warm_start;
  sweep_options.refine = config.sweep_refine;
  sweep_options.certify = config.sweep_certify;
  sweep_options.refine_options.threads = config.monte_carlo.threads;
  sweep_options.cancel = options.cancel;
  const SweepPointBuilder build = [&](const std::vector<double>& coordinates) {
    const Config point = config.at(coordinates);
    return SweepPoint{point.make_model(), point.bounds};
  };
  // Each process computes one point at a time, so one warm-start index per process suffices.
  std::uint64_t warm = 0;
  bool have_warm = false;
  SweepProgress progress;
  progress.todo = todo.size();
  summary.complete = run_items_distributed(
      todo,
      [&](std::size_t index) {
        SweepPointResult r;
        if (!run_sweep_point(config.sweep, build, sweep_options, index, have_warm ? &warm : nullptr, r))
          return std::string();
        warm = r.summary.worst_index;
        have_warm = true;
        return to_bytes(pack_sweep_point(r));
      },
      [&](std::size_t, const std::string& bytes) {
        const SweepPointResult r = unpack_sweep_point(from_bytes(bytes));
        appender->append(sweep_csv_row(r));
        ++progress.finished;
        progress.samples += r.summary.samples_checked;
        progress.elapsed_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (options.on_point) options.on_point(r, progress);
      },
      options.cancel);
  summary.new_points = progress.finished;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace dyra
