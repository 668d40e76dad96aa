#pragma once
// A report as JSON text, the one writer every JSON output of dyra goes through: numbers finite as
// numbers (shortest round-trip form), infinities as the string "inf" (or "-inf"), NaN as null,
// matrices as lists of rows, objects with their keys in sorted order.

#include <string>

#include "dyra/core/report.hpp"

namespace dyra {

// `indent` < 0: one line; otherwise pretty-printed with that many spaces.
std::string report_json(const ReportValue& report, int indent = -1);

}  // namespace dyra
