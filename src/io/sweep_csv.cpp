#include "dyra/io/sweep_csv.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "dyra/core/version.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/input_file.hpp"

namespace dyra {

namespace {
const char* kResultColumns = "samples,gamma_hat,unstable,q_bound,peak_frequency,worst_index";

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) out.push_back(field);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

}  // namespace

std::string sweep_csv_header(const Config& c) {
  std::string axes;
  for (const SweepAxis& a : c.sweep.axes)
    axes += fmt::format("{}{}:{}", axes.empty() ? "" : " ", column_name(a.key), a.logarithmic ? "log" : "linear");
  std::string flat = c.canonical;
  for (char& ch : flat)
    if (ch == '\n') ch = ' ';
  return fmt::format(
      "# dyra {} sweep\n# name {}\n# config {} hash {} seed {} samples {} p {} delta {} date {}\n# axes {}\n# toml "
      "{}\n",
      version(), c.name.empty() ? "-" : c.name, c.path, c.hash, c.monte_carlo.seed, c.monte_carlo.sample_count(),
      c.monte_carlo.p, c.monte_carlo.delta, utc_timestamp(), axes, flat);
}

std::string sweep_csv_columns(const Config& config) {
  std::string line = "point";
  for (const SweepAxis& a : config.sweep.axes) line += fmt::format(",{}", column_name(a.key));
  line += std::string(",") + kResultColumns;
  if (config.sweep_refine) line += ",gamma_lower,destabilizing";
  if (config.sweep_certify) line += ",gamma_upper";
  return line + ",seconds\n";  // wall time last: the one column that differs between reruns
}

std::string sweep_csv_row(const SweepPointResult& r) {
  std::string line = fmt::format("{}", r.index);
  for (double v : r.coordinates) {
    line += ',';
    line += format_number(v);
  }
  const MonteCarloSummary& s = r.summary;
  line += fmt::format(",{},{},{},{},{},{}", s.samples, format_number(s.gamma_hat), s.unstable, format_number(s.q_bound),
                      format_number(s.peak_frequency), s.worst_index);
  if (r.refined)
    line += fmt::format(",{},{}", format_number(r.refinement.gamma_lower), r.refinement.destabilizing ? 1 : 0);
  if (r.certified) line += fmt::format(",{}", format_number(r.certification.gamma_upper));
  const double seconds = (r.refined ? r.refinement.seconds : s.seconds) + (r.certified ? r.certification.seconds : 0.0);
  return line + fmt::format(",{:.3f}\n", seconds);
}

SweepCsvState read_sweep_csv(const std::string& path, const Config& config) {
  return parse_sweep_csv(read_input_file(path, "sweep output to resume"), path, config);
}

SweepCsvState parse_sweep_csv(const std::string& text, const std::string& path, const Config& config) {
  check_lf_line_endings(text, path);
  SweepCsvState state;
  state.done.assign(config.sweep.size(), false);
  const std::string columns = sweep_csv_columns(config);
  const std::size_t expected = split(columns.substr(0, columns.size() - 1), ',').size();
  bool hash_ok = false, columns_ok = false;
  std::size_t pos = 0;
  int line_number = 0;
  auto damaged = [&](const std::string& what) {
    return ConfigError(fmt::format(
        "{}: line {}: {}; only a row cut short at the end of the file (a killed run) is dropped on resume, so "
        "this file was changed by hand or by another program: repair it or write to a new file",
        path, line_number, what));
  };
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) break;  // a torn last row (no newline): dropped, reported by valid_bytes
    const std::string line = text.substr(pos, end - pos);
    ++line_number;
    const std::size_t next = end + 1;
    if (line.find('\0') != std::string::npos) throw damaged("a NUL byte");
    if (line.rfind("# config ", 0) == 0) {
      // "# config PATH hash H seed S samples N p P delta D date T": every run parameter must match.
      const auto fields = split(line, ' ');
      auto value_of = [&](const std::string& key) -> std::string {
        for (std::size_t i = 0; i + 1 < fields.size(); ++i)
          if (fields[i] == key) return fields[i + 1];
        return std::string();
      };
      const std::string hash = value_of("hash");
      if (hash != config.hash)
        throw ConfigError(
            fmt::format("{}: written for config hash {}, but this config (with its --set overrides) has hash {}; "
                        "expected the same config to resume (or write to a new file)",
                        path, hash.empty() ? "(none)" : hash, config.hash));
      const std::string seed = std::to_string(config.monte_carlo.seed);
      const std::string samples = std::to_string(config.monte_carlo.sample_count());
      if (value_of("seed") != seed || value_of("samples") != samples)
        throw ConfigError(fmt::format(
            "{}: written with seed {} and {} samples per point, but this run has seed {} and {} samples (--seed, "
            "--samples); expected the same to resume (or write to a new file)",
            path, value_of("seed"), value_of("samples"), seed, samples));
      hash_ok = true;
    } else if (line.rfind('#', 0) == 0) {
      if (columns_ok) throw damaged("a header line after the rows");
    } else if (!columns_ok) {
      if (line + "\n" != columns)
        throw ConfigError(fmt::format("{}: columns '{}' differ from this sweep's '{}'", path, printable(line),
                                      columns.substr(0, columns.size() - 1)));
      columns_ok = true;
    } else {
      const auto fields = split(line, ',');
      if (fields.size() != expected)
        throw damaged(
            fmt::format("{} fields, expected {} ('{}')", fields.size(), expected, printable(line.substr(0, 80))));
      std::vector<double> values(fields.size());
      for (std::size_t k = 0; k < fields.size(); ++k)
        if (!parse_number(fields[k], &values[k]))
          throw damaged(fmt::format("field {} = '{}' is not a number", k + 1, fields[k]));
      const double index = values[0];
      if (!(index >= 0 && index < static_cast<double>(state.done.size()) && index == std::floor(index)))
        throw damaged(fmt::format("point {} is not a point of this grid (0..{})", fields[0], state.done.size() - 1));
      const std::size_t point = static_cast<std::size_t>(index);
      if (state.done[point]) throw damaged(fmt::format("point {} appears twice", point));
      const auto coords = config.sweep.coordinates(point);
      for (std::size_t k = 0; k < coords.size(); ++k)
        if (values[1 + k] != coords[k])
          throw ConfigError(fmt::format("{}: row for point {} has other coordinates than this grid", path, point));
      if (values[1 + coords.size()] != static_cast<double>(config.monte_carlo.sample_count()))
        throw damaged(fmt::format("point {} has {} samples, expected {}", point, fields[1 + coords.size()],
                                  config.monte_carlo.sample_count()));
      state.done[point] = true;
      ++state.rows;
    }
    state.valid_bytes = next;
    pos = next;
  }
  if (!hash_ok || !columns_ok)
    throw ConfigError(fmt::format("{}: not a dyra sweep file (no '# config ... hash' line or column line)", path));
  return state;
}

SweepCsvAppender::SweepCsvAppender(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) throw std::runtime_error(fmt::format("{}: cannot append ({})", path, std::strerror(errno)));
  // One writer per file for the whole run: a second dyra on the same output would interleave rows.
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw ConfigError(
        fmt::format("{}: another process is writing this file (it holds its lock); wait for it or "
                    "choose another output",
                    path));
  }
}

SweepCsvAppender::~SweepCsvAppender() {
  if (fd_ >= 0) ::close(fd_);
}

void SweepCsvAppender::truncate(std::size_t bytes) {
  if (::ftruncate(fd_, static_cast<off_t>(bytes)) != 0 || ::fsync(fd_) != 0)
    throw std::runtime_error(fmt::format("{}: truncating the torn last row failed ({})", path_, std::strerror(errno)));
}

void SweepCsvAppender::append(const std::string& line) {
  std::size_t written = 0;
  while (written < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + written, line.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(fmt::format("{}: write failed ({})", path_, std::strerror(errno)));
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd_) != 0) throw std::runtime_error(fmt::format("{}: fsync failed ({})", path_, std::strerror(errno)));
}

SweepTable read_sweep_table(const std::string& path) {
  return parse_sweep_table(read_input_file(path, "sweep CSV"), path);
}

SweepTable parse_sweep_table(const std::string& text, const std::string& path) {
  check_lf_line_endings(text, path);
  std::istringstream in(text);
  SweepTable table;
  std::string line, name = "-", config_path;
  std::vector<std::string> header;
  int gamma_column = -1, lower_column = -1, destabilizing_column = -1, upper_column = -1;
  int line_number = 0;
  std::map<std::vector<double>, std::pair<int, std::size_t>> first_line;  // a point's line and row
  while (std::getline(in, line)) {
    ++line_number;
    if (!header.empty() && !line.empty() && line[0] == '#')
      throw ConfigError(fmt::format("{}:{}: a header line after the rows; expected rows only", path, line_number));
    if (line.rfind("# name ", 0) == 0) name = line.substr(7);
    if (line.rfind("# config ", 0) == 0) {
      const auto words = split(line, ' ');
      config_path = words.size() > 2 ? words[2] : std::string("?");
    }
    if (line.rfind("# axes ", 0) == 0) {
      for (const auto& a : split(line.substr(7), ' ')) {
        const auto colon = a.find(':');
        table.axis_names.push_back(a.substr(0, colon));
        table.axis_log.push_back(colon != std::string::npos && a.substr(colon + 1) == "log");
      }
    }
    if (line.empty() || line[0] == '#') continue;
    if (header.empty()) {
      header = split(line, ',');
      for (std::size_t k = 0; k < header.size(); ++k) {
        if (header[k] == "gamma_hat") gamma_column = static_cast<int>(k);
        if (header[k] == "gamma_lower") lower_column = static_cast<int>(k);
        if (header[k] == "destabilizing") destabilizing_column = static_cast<int>(k);
        if (header[k] == "gamma_upper") upper_column = static_cast<int>(k);
      }
      if (gamma_column < 0 || table.axis_names.empty() || header.size() < table.axis_names.size() + 2)
        throw ConfigError(
            fmt::format("{}:{}: not a dyra sweep CSV (expected '# axes' and a gamma_hat column)", path, line_number));
      continue;
    }
    const auto fields = split(line, ',');
    if (fields.size() != header.size()) {
      // Only the last row of a run killed mid-write may be cut short (no newline after it).
      if (in.eof() && !text.ends_with('\n')) break;
      throw ConfigError(fmt::format("{}:{}: {} fields, expected {}; the file was changed by hand or by another program",
                                    path, line_number, fields.size(), header.size()));
    }
    std::vector<double> coords(table.axis_names.size());
    bool ok = true;
    for (std::size_t k = 0; k < coords.size(); ++k)
      ok = ok && parse_number(fields[1 + k], &coords[k]) && std::isfinite(coords[k]);  // a grid point
    double gamma = 0;
    ok = ok && parse_number(fields[gamma_column], &gamma);
    if (!ok) throw ConfigError(fmt::format("{}:{}: a row with a field that is not a number", path, line_number));
    double lower = 0, destabilizing = 0;
    if (lower_column >= 0 && destabilizing_column >= 0) {
      ok = ok && parse_number(fields[lower_column], &lower) &&
           parse_number(fields[destabilizing_column], &destabilizing);
      if (!ok) throw ConfigError(fmt::format("{}:{}: a row with a field that is not a number", path, line_number));
      table.gamma_lower.push_back(lower);
      table.destabilizing.push_back(destabilizing != 0);
    }
    if (upper_column >= 0) {
      double upper = 0;
      if (!parse_number(fields[upper_column], &upper))
        throw ConfigError(fmt::format("{}:{}: a row with a field that is not a number", path, line_number));
      table.gamma_upper.push_back(upper);
    }
    // One row per grid point: the same point twice with another gamma_hat (two runs' rows
    // concatenated) has no single value to draw. An identical repeat is kept once.
    const auto [seen, fresh] = first_line.try_emplace(coords, std::make_pair(line_number, table.gamma_hat.size()));
    if (!fresh) {
      const double before = table.gamma_hat[seen->second.second];
      const bool same = before == gamma || (std::isnan(before) && std::isnan(gamma));
      if (!same)
        throw ConfigError(fmt::format(
            "{}:{}: the point ({}) is on line {} too, with gamma_hat {} against {} here; expected one row per grid "
            "point (rows of two runs in one file?)",
            path, line_number, fmt::join(coords, ", "), seen->second.first, before, gamma));
      if (table.gamma_lower.size() > table.gamma_hat.size())
        table.gamma_lower.pop_back(), table.destabilizing.pop_back();
      if (!table.gamma_upper.empty() && table.gamma_upper.size() > table.gamma_hat.size()) table.gamma_upper.pop_back();
      continue;
    }
    table.coordinates.push_back(coords);
    table.gamma_hat.push_back(gamma);
  }
  if (header.empty()) throw ConfigError(fmt::format("{}: no column line; not a dyra sweep CSV", path));
  table.title = name == "-" ? config_path : fmt::format("{} ({})", name, config_path);
  return table;
}

}  // namespace dyra
