#pragma once
// The reports of dyra gamma, eval, refine, certify and gamma --bracket (--json, after the config's
// provenance), which the Python module's functions of those names return too: one builder each.

#include <string>

#include "dyra/core/delta_evaluation.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/report.hpp"
#include "dyra/core/uncertainty.hpp"
#include "dyra/search/bracket.hpp"
#include "dyra/search/certify.hpp"
#include "dyra/search/refine.hpp"

namespace dyra {

// The certificate's reported fields, its scalings named by block ({"d_M": .., "d_Psi": ..}, null
// when there are none) and relative_tolerance.
ReportValue certificate_report(const UncertaintyStructure& blocks, const CertifySummary& s);

// certificate_report and the version.
ReportValue certify_report(const UncertaintyStructure& blocks, const CertifySummary& s);

// p, delta, samples and seed of the sampling, the bracket's reported fields, its certificate
// (certificate_report), refine_seconds and the version.
ReportValue bracket_report(const UncertaintyStructure& blocks, const BracketSummary& b);

// Algorithm 1: p, delta, the summary's reported fields, the method, the ranks it ran on, the seed
// and the version.
ReportValue gamma_report(const MonteCarloSummary& s, int ranks);

// One Delta re-checked: the evaluation's fields, the Delta file (empty: none) and the version.
ReportValue eval_report(const DeltaEvaluation& e, const std::string& delta_file);

// The refinement: the sampling (seed, samples, unstable samples), the summary's fields, the witness
// file (null: none), the local searches and the version.
ReportValue refine_report(const RefineSummary& r, const RefineOptions& options, const std::string& delta_file);

}  // namespace dyra
