#include "dyra/io/q_study_csv.hpp"

#include <fmt/format.h>

#include <functional>
#include <limits>
#include <sstream>

#include "dyra/io/checkpoint_file.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/input_file.hpp"

namespace dyra {

namespace {

struct CsvColumn {
  const char* name;
  std::function<std::string(const QStudyRun&, double v_max)> write;
  std::function<bool(const std::string&, QStudyRun&)> read;  // empty: derived, not read back
};

template <typename T>
CsvColumn integer_field(const char* name, T QStudyRun::*member, long offset = 0) {
  return {name, [=](const QStudyRun& r, double) { return std::to_string(static_cast<long>(r.*member) + offset); },
          [=](const std::string& text, QStudyRun& r) {
            try {
              std::size_t used = 0;
              const long v = std::stol(text, &used);
              // Compared before subtracting: v - offset overflows for v near LONG_MIN.
              if (used != text.size() || v < offset ||
                  static_cast<unsigned long>(v - offset) > static_cast<unsigned long>(std::numeric_limits<T>::max()))
                return false;
              r.*member = static_cast<T>(v - offset);
              return true;
            } catch (const std::exception&) {
              return false;
            }
          }};
}

CsvColumn real_field(const char* name, double QStudyRun::*member) {
  return {name, [=](const QStudyRun& r, double) { return format_number(r.*member); },
          [=](const std::string& text, QStudyRun& r) { return parse_number(text, &(r.*member)); }};
}

CsvColumn verdict_field(const char* name, SimulationVerdict QStudyRun::*member) {
  return {name, [=](const QStudyRun& r, double) { return std::string(to_string(r.*member)); },
          [=](const std::string& text, QStudyRun& r) { return from_string(text, &(r.*member)); }};
}

const std::vector<CsvColumn>& fields() {
  static const std::vector<CsvColumn> list = {
      integer_field("run", &QStudyRun::run),
      integer_field("group", &QStudyRun::group, 1),  // 1-based in the file
      real_field("threshold", &QStudyRun::threshold),
      integer_field("order", &QStudyRun::order),
      real_field("payload", &QStudyRun::payload),
      real_field("q_norm", &QStudyRun::q_norm),
      real_field("loop_norm", &QStudyRun::loop_norm),
      {"in_KR", [](const QStudyRun& r, double) { return std::string(r.inside() ? "1" : "0"); }, {}},
      verdict_field("verdict", &QStudyRun::verdict),
      real_field("error_l2", &QStudyRun::error_l2),
      real_field("error_peak", &QStudyRun::error_peak),
      real_field("end_time", &QStudyRun::end_time),
      real_field("max_speed", &QStudyRun::max_speed),
      {"above_v_max",
       [](const QStudyRun& r, double v_max) { return std::string(r.max_speed > v_max ? "1" : "0"); },
       {}},
      verdict_field("verdict_q0", &QStudyRun::verdict_q0),
      real_field("error_l2_q0", &QStudyRun::error_l2_q0),
      {"improvement",
       [](const QStudyRun& r, double) { return r.stable() ? format_number(r.improvement()) : std::string("nan"); },
       {}},
  };
  return list;
}

}  // namespace

std::string q_study_columns() {
  std::string out;
  for (const CsvColumn& f : fields()) {
    if (!out.empty()) out += ',';
    out += f.name;
  }
  out += '\n';
  return out;
}

std::string q_study_row(const QStudyRun& run, double v_max) {
  std::string out;
  for (const CsvColumn& f : fields()) {
    if (!out.empty()) out += ',';
    out += f.write(run, v_max);
  }
  out += '\n';
  return out;
}

bool parse_q_study_row(const std::string& line, QStudyRun* run) {
  std::vector<std::string> parts;
  std::stringstream in(line);
  for (std::string part; std::getline(in, part, ',');) parts.push_back(part);
  if (!line.empty() && line.back() == ',') parts.emplace_back();
  if (parts.size() != fields().size()) return false;
  QStudyRun r;
  for (std::size_t i = 0; i < parts.size(); ++i)
    if (fields()[i].read && !fields()[i].read(parts[i], r)) return false;
  *run = r;
  return true;
}

QStudyPartial read_q_study_partial(const std::string& path, const std::string& signature, double v_max) {
  return parse_q_study_partial(read_input_file(path, "partial qstudy file"), path, signature, v_max);
}

QStudyPartial parse_q_study_partial(const std::string& text, const std::string& origin, const std::string& signature,
                                    double v_max) {
  const CheckpointRows c = parse_checkpoint_rows(text, origin, "qstudy", "study", signature, q_study_columns());
  QStudyPartial p;
  p.valid_bytes = c.header_bytes;
  for (std::size_t i = 0; i < c.rows.size(); ++i) {
    QStudyRun r;
    const bool read = parse_q_study_row(c.rows[i], &r);
    if (!read || q_study_row(r, v_max) != c.rows[i] + "\n")
      throw ConfigError(
          fmt::format("{}: line {}: {}; the file is left as it is: restore the line, or delete the file to start over",
                      origin, checkpoint_line(c, i),
                      read ? "not as this study writes it (an edited value?)" : "not a row of the study's columns"));
    p.runs.push_back(r);
    p.lines.push_back(checkpoint_line(c, i));
    p.valid_bytes = c.ends[i];
  }
  return p;
}

}  // namespace dyra
