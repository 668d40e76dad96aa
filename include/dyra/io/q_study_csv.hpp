#pragma once
// The qstudy CSV: one row per run, from one field list that drives the column line, the row text and
// its parser (so a resumed study re-reads exactly what it wrote), and the durable partial file that
// lets an interrupted study resume.

#include <string>
#include <vector>

#include "dyra/robot/q_study.hpp"

namespace dyra {

// run, group, threshold, order, payload, q_norm, loop_norm, in_KR, verdict, error_l2, error_peak,
// end_time, max_speed, above_v_max, verdict_q0, error_l2_q0, improvement (in_KR, above_v_max and
// improvement are derived: written, not read back).
std::string q_study_columns();
std::string q_study_row(const QStudyRun& run, double v_max);
// False for a line that is not a complete row of these columns.
bool parse_q_study_row(const std::string& line, QStudyRun* run);

// The partial file of a study in progress: a signature line (what the rows were computed for), the
// column line, then rows appended in completion order, each one write() and fsync.
struct QStudyPartial {
  std::vector<QStudyRun> runs;
  std::vector<std::size_t> lines;  // each run's line in the file (1-based)
  std::size_t valid_bytes = 0;     // up to the last complete row (a torn row after it is dropped)
};
// Throws ConfigError when the file's signature is not `signature` (another study, config, gamma,
// seed or version of the generator), it is not a dyra qstudy partial file, or a complete line is
// not a row as this study writes it (damage or an edit anywhere, a derived column included; with
// `v_max` the bounds' speed limit its above_v_max column is written for). Only a row cut short at the
// end (no newline) is dropped: the file is never cut before a row it could not read.
QStudyPartial read_q_study_partial(const std::string& path, const std::string& signature, double v_max);
QStudyPartial parse_q_study_partial(const std::string& text, const std::string& origin, const std::string& signature,
                                    double v_max);

}  // namespace dyra
