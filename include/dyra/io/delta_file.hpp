#pragma once
// Plain-text Delta files, the witness format of `dyra eval --delta`: one matrix row per line,
// numbers separated by commas or blanks, '#' starts a comment. Rows are (w_M 1..n, w_Psi for the
// selected joints); columns are (u 1..n, z_f, [q 1..n for "general"], the selected q').

#include <string>

#include "dyra/core/fwd.hpp"
#include "dyra/core/plant.hpp"

namespace dyra {

// Throws ConfigError naming the file, line and what was expected (shape, numbers, off-block zeros).
Matrix read_delta_file(const std::string& path, const UncertaintyStructure& structure);
// The same from text already in memory; `origin` names it in messages.
Matrix parse_delta_text(const std::string& text, const std::string& origin, const UncertaintyStructure& structure);

// Writes `delta` with 17 significant digits (round-trips exactly), atomically.
void write_delta_file(const std::string& path, ConstMatrixRef delta, const std::string& comment);

}  // namespace dyra
