#pragma once
// The reports of dyra certify --json and dyra gamma --bracket --json (after the config's
// provenance), which the Python module's certify and bracket return too: one builder each.

#include "dyra/core/report.hpp"
#include "dyra/core/uncertainty.hpp"
#include "dyra/search/bracket.hpp"
#include "dyra/search/certify.hpp"

namespace dyra {

// The certificate's reported fields, its scalings named by block ({"d_M": .., "d_Psi": ..}, null
// when there are none) and relative_tolerance.
ReportValue certificate_report(const UncertaintyStructure& blocks, const CertifySummary& s);

// certificate_report and the version.
ReportValue certify_report(const UncertaintyStructure& blocks, const CertifySummary& s);

// p, delta, samples and seed of the sampling, the bracket's reported fields, its certificate
// (certificate_report), refine_seconds and the version.
ReportValue bracket_report(const UncertaintyStructure& blocks, const BracketSummary& b);

}  // namespace dyra
