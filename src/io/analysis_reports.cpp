#include "dyra/io/analysis_reports.hpp"

#include <string>
#include <vector>

#include "dyra/core/version.hpp"

namespace dyra {

namespace {

ReportValue scalings(const UncertaintyStructure& blocks, const std::vector<double>& d) {
  if (d.size() != blocks.size()) return ReportValue{};
  ReportValue r = ReportValue::object();
  for (std::size_t k = 0; k < d.size(); ++k) r.set("d_" + blocks.blocks[k].name, report_value(d[k]));
  return r;
}

}  // namespace

ReportValue certificate_report(const UncertaintyStructure& blocks, const CertifySummary& s) {
  ReportValue r = report_of(s);
  r.set("scalings", scalings(blocks, s.scalings));
  r.set("robust_stability_scalings", scalings(blocks, s.robust_stability_scalings));
  r.set("relative_tolerance", report_value(s.options.relative_tolerance));
  return r;
}

ReportValue certify_report(const UncertaintyStructure& blocks, const CertifySummary& s) {
  ReportValue r = certificate_report(blocks, s);
  r.set("version", report_value(version()));
  return r;
}

ReportValue bracket_report(const UncertaintyStructure& blocks, const BracketSummary& b) {
  const MonteCarloSummary& mc = b.refine.monte_carlo;
  ReportValue r = ReportValue::object();
  r.set("p", report_value(mc.options.p));
  r.set("delta", report_value(mc.options.delta));
  r.set("samples", report_value(mc.samples));
  r.set("seed", report_value(mc.options.seed));
  r.merge(report_of(b));
  r.set("certify", certificate_report(blocks, b.certify));
  r.set("refine_seconds", report_value(b.refine.seconds));
  r.set("version", report_value(version()));
  return r;
}

ReportValue gamma_report(const MonteCarloSummary& s, int ranks) {
  ReportValue r = ReportValue::object();
  r.set("p", report_value(s.options.p));
  r.set("delta", report_value(s.options.delta));
  r.merge(report_of(s));  // threads: per rank
  r.set("method", report_value(s.options.method));
  r.set("ranks", report_value(ranks));
  r.set("seed", report_value(s.options.seed));
  r.set("version", report_value(version()));
  return r;
}

ReportValue eval_report(const DeltaEvaluation& e, const std::string& delta_file) {
  ReportValue r = ReportValue::object();
  r.set("delta_file", report_value(delta_file));
  r.merge(report_of(e));
  r.set("version", report_value(version()));
  return r;
}

ReportValue refine_report(const RefineSummary& r, const RefineOptions& options, const std::string& delta_file) {
  const MonteCarloSummary& mc = r.monte_carlo;
  ReportValue j = ReportValue::object();
  j.set("seed", report_value(mc.options.seed));
  j.set("samples", report_value(mc.samples));
  j.set("unstable_samples", report_value(mc.unstable));
  j.merge(report_of(r));
  j.set("delta_file", delta_file.empty() ? ReportValue{} : report_value(delta_file));
  j.set("starts", report_value(options.starts));
  j.set("random_starts", report_value(options.random_starts));
  j.set("version", report_value(version()));
  return j;
}

}  // namespace dyra
