// dyra bounds' report: its JSON (and Python dict) and its text for a reader.

#include <fmt/format.h>

#include <iterator>

#include "dyra/core/version.hpp"
#include "dyra/io/bounds_setup.hpp"
#include "dyra/io/csv.hpp"

namespace dyra {

ReportValue bounds_report(const BoundsRequest& r, const BoundsRun& run) {
  const PreparedBounds& prepared = run.prepared;
  const RobotFile& robot = prepared.robot;
  const BoundsSummary& s = run.searched;
  const ProvenBoundsSummary& proven = run.proven;
  const BoundsOptions& options = prepared.options;
  ReportValue j = ReportValue::object();
  j.set("version", report_value(version()));
  j.set("model", report_value(robot.path));
  j.set("model_hash", report_value(robot.hash));
  ReportValue warnings = ReportValue::list();
  for (const ModelWarning& w : robot.warnings) warnings.items.push_back(report_value(w.message));
  j.set("model_warnings", warnings);
  j.set("robot", report_value(robot.robot.name));
  j.set("dof", report_value(prepared.truth.dof()));
  j.set("estimate", report_value(prepared.estimate.spec));
  j.set("inner_loop", report_value(prepared.estimate.loop));
  j.set("v_max", report_value(s.options.v_max));
  j.set("v_max_source", report_value(prepared.v_max_source));
  j.set("trajectory", report_value(r.trajectory));
  const double alpha_M = proven.run ? proven.alpha_M.proven : s.alpha_M.value;
  j.set("certifiable", report_value(alpha_M < 1.0));
  if (s.alpha_M.value >= 1.0) j.set("why_not_certifiable", report_value(mass_bound_note(s.alpha_M.value)));
  j.set("structure", report_value(options.structure));
  j.set("psi_joints", report_value(options.psi_joints));
  j.set("psi_velocities", report_value(options.psi_velocities));
  j.set("psi_method", report_value(options.psi_method));
  add_reported_fields(j, s);
  j.set("proven_run", report_value(proven.run));
  if (proven.run) {
    ReportValue p = report_of(proven);
    p.set("gap_tolerance", report_value(proven.options.gap_tolerance));
    p.set("max_boxes", report_value(proven.options.max_boxes));
    p.set("max_seconds", report_value(proven.options.max_seconds));
    j.set("proven", p);
  }
  j.set("radii_source", report_value(proven.run ? "proven" : "searched"));
  j.set("Kp", report_value(r.kp));
  j.set("Kd", report_value(run.kd));
  j.set("emitted_config", report_value(r.emit_config));
  j.set("command", report_value(run.command));
  return j;
}

std::string bounds_text(const BoundsRequest& r, const BoundsRun& run) {
  std::string text;
  const auto out = std::back_inserter(text);
  const PreparedBounds& prepared = run.prepared;
  const RobotFile& robot = prepared.robot;
  const Estimate& estimate = prepared.estimate;
  const RobotDescription& truth = prepared.truth;
  const BoundsOptions& options = prepared.options;
  const std::string& v_max_source = prepared.v_max_source;
  const BoundsSummary& s = run.searched;
  const ProvenBoundsSummary& proven = run.proven;
  const bool payload = estimate.payload.has_value();
  fmt::format_to(out, "dyra bounds: {} ({} joints), estimate {} ({}), v_max = {} rad/s (from {})\n", robot.robot.name,
                 truth.dof(), estimate.spec, to_string(estimate.loop), format_number(s.options.v_max),
                 r.trajectory.empty() ? v_max_source : r.trajectory);
  for (const ModelWarning& w : robot.warnings) fmt::format_to(out, "  warning: {}\n", w.message);
  if (const std::string p = payload_text(prepared); !p.empty()) fmt::format_to(out, "  {}\n", p);
  auto line = [&](const char* what, const BoundWitness& w, bool with_qdot) {
    fmt::format_to(out, "  {:<10} {:<14.8g} at q = {}{}{}\n", what, w.value, vector_text(w.q),
                   with_qdot ? fmt::format(", q' = {}", vector_text(w.qdot)) : std::string(),
                   payload ? fmt::format(", payload {:.4g} kg", w.payload) : std::string());
  };
  line("alpha_M", s.alpha_M, false);
  line("M_u", s.M_u, false);
  line("M_l", s.M_l, false);
  line("C_u", s.C_u, true);
  fmt::format_to(out, "  {:<10} {:.8g}   (viscous; Coulomb part ||f_c|| <= {:.6g})\n", "F_u", s.F_u, s.coulomb_u);
  line("g_u", s.g_u, false);
  fmt::format_to(out, "  errors of the estimate on {}:\n",
                 options.psi_joints.empty() ? std::string("every row") : "rows " + joints_text(options.psi_joints));
  line("g_err", s.g_err, false);
  line("C_err", s.C_err, true);
  fmt::format_to(out, "  {:<10} {:.8g}   (Coulomb {:.6g})\n", "F_err", s.F_err, s.coulomb_err);
  fmt::format_to(out, "  (10) ||n_tilde|| <= alpha0 + alpha1 ||x||:\n");
  fmt::format_to(out, "    tightest  alpha0 {:<12.8g} alpha1 {:<12.8g} -> alpha_Psi {:.8g}\n", s.tightest.alpha0,
                 s.tightest.alpha1, s.alpha_psi(PsiMethod::kTightest));
  for (const BoundWitness& w : s.tightest.active)
    fmt::format_to(out, "              touches ||n_tilde|| = {:.8g} at q = {}, q' = {}\n", w.value, vector_text(w.q),
                   vector_text(w.qdot));
  fmt::format_to(out, "    tightest-minv (||M^-1 n_tilde|| directly) alpha0 {:.8g} alpha1 {:.8g} -> alpha_Psi {:.8g}\n",
                 s.tightest_minv.alpha0, s.tightest_minv.alpha1, s.alpha_psi(PsiMethod::kTightestMinv));
  fmt::format_to(out, "    A1        alpha0 {:<12.8g} alpha1 {:<12.8g} -> alpha_Psi {:.8g}\n", s.a1.alpha0, s.a1.alpha1,
                 s.alpha_psi(PsiMethod::kA1));
  fmt::format_to(out, "    table-c1  alpha0 {:<12.8g} alpha1 {:<12.8g} -> alpha_Psi {:.8g}\n", s.table_c1.alpha0,
                 s.table_c1.alpha1, s.alpha_psi(PsiMethod::kTableC1));
  for (const AffineBound* bound : {&s.tightest, &s.tightest_minv})
    if (!bound->converged)
      fmt::format_to(
          out, "  warning: a tightest search stopped after {} rounds with a violation of {:.3g}; try more --points\n",
          bound->rounds, bound->max_violation);
  if (s.n_tilde_outside > 0.0)
    fmt::format_to(
        out, "  note: ||n_tilde|| reaches {:.6g} on rows outside --psi-joints; those are not covered by alpha_Psi\n",
        s.n_tilde_outside);
  if (proven.run) {
    fmt::format_to(out, "  proven by interval branch-and-bound (gap tolerance {}):\n",
                   format_number(proven.options.gap_tolerance));
    fmt::format_to(out, "    {:<10} {:>14} {:>14} {:>10} {:>10} {:>6} {:>9}\n", "bound", "searched", "proven", "gap",
                   "boxes", "depth", "seconds");
    auto row = [&](const char* name, const ProvenValue& v) {
      fmt::format_to(out, "    {:<10} {:>14.8g} {:>14.8g} {:>10.3g} {:>10} {:>6} {:>9.2f}{}\n", name, v.searched,
                     v.proven, v.gap, v.boxes, v.depth, v.seconds,
                     v.search_missed ? "  (a box centre beat the search: it missed this peak)" : "");
    };
    row("alpha_M", proven.alpha_M);
    row("M_u", proven.M_u);
    row("alpha_Psi", proven.tightest_minv.alpha_Psi);
    fmt::format_to(out, "    tightest-minv proven: alpha0 {:.8g}, alpha1 {:.8g}\n", proven.tightest_minv.alpha0,
                   proven.tightest_minv.alpha1);
    if (!proven.complete)
      fmt::format_to(
          out, "  note: a proven bound stopped above the gap tolerance (budget spent); it is still an upper bound\n");
  }
  const double alpha_M_out = proven.run ? proven.alpha_M.proven : s.alpha_M.value;
  const double alpha_Psi_out = proven.run ? proven.alpha_Psi : s.alpha_Psi;
  fmt::format_to(out, "  => alpha_M = {:.8g}, alpha_Psi = {:.8g} ({}, {} bound){}\n", alpha_M_out, alpha_Psi_out,
                 proven.run ? "proven" : "searched: lower estimates, not proven", to_string(options.psi_method),
                 r.emit_config.empty() ? std::string() : fmt::format("; config written to {}", r.emit_config));
  if (s.alpha_M.value >= 1.0) fmt::format_to(out, "  => {}\n", mass_bound_note(s.alpha_M.value));
  fmt::format_to(out, "  {} evaluations, {:.2f} s\n", s.evaluations, s.seconds);
  return text;
}

}  // namespace dyra
