#include "dyra/robot/proven_bounds.hpp"

#include <fmt/format.h>
#include <tbb/global_control.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

#include "dyra/core/sobol.hpp"
#include "robot/bounds/affine_majorant.hpp"
#include "robot/bounds/affine_matrix.hpp"
#include "robot/bounds/box_dynamics.hpp"
#include "robot/bounds/branch_and_bound.hpp"
#include "robot/bounds/chain_dynamics.hpp"
#include "robot/bounds/interval.hpp"
#include "robot/bounds/interval_matrix.hpp"
#include "robot/bounds/preconditioned_solve.hpp"
#include "robot/bounds/state_box_bound.hpp"

namespace dyra {

bool ProvenBoundsOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!(gap_tolerance > 0.0 && gap_tolerance < 1.0))
    return fail(fmt::format("gap tolerance {}: expected a relative gap in (0, 1), e.g. 0.01", gap_tolerance));
  if (max_boxes < 1) return fail(fmt::format("box budget {}: expected >= 1", max_boxes));
  if (!(max_seconds > 0.0)) return fail(fmt::format("time budget {} s: expected > 0", max_seconds));
  if (threads < 0 || threads > 4096) return fail(fmt::format("threads = {}: expected 0 (all cores) to 4096", threads));
  return true;
}

std::string proven_bounds_unsupported(const RobotDescription& truth, const Estimate& estimate,
                                      const BoundsOptions& options) {
  const int n = truth.dof();
  const int payload = estimate.payload ? 1 : 0;
  if (2 * n + payload > proven::kMaxAffineSymbols)
    return fmt::format(
        "the robot has {} joints: a proven state box holds q, the direction of q' and the speed{} ({} coordinates), "
        "and the affine forms carry at most {}; expected at most {} joints{} (the searched bounds take up to {})",
        n, payload ? " and the payload" : "", 2 * n + payload, proven::kMaxAffineSymbols,
        (proven::kMaxAffineSymbols - payload) / 2, payload ? " with a payload range" : "",
        (SobolSequence::kMaxDimensions - payload) / 2);
  if (options.trajectory) return "the proven bounds cover the whole workspace; a --trajectory search has none";
  if (options.structure != Structure::kRevolute)
    return "the proven majorant is in ||q'|| (revolute structure); 'general' puts q in ||x||";
  if (!options.psi_velocities.empty() && static_cast<int>(options.psi_velocities.size()) != n)
    return "the proven majorant is in ||q'|| over every joint; psi_velocities selects some";
  for (const LinkDescription& link : truth.links)
    if (!(link.upper - link.lower < 1e6))
      return fmt::format("joint '{}' has no finite range; the proven bounds need joint limits", link.joint);
  return {};
}

namespace {

using proven::Box;
using proven::ChainData;
using proven::ChainScratch;
using proven::Interval;
using proven::IntervalMatrix;
using proven::SearchBudget;
using proven::SearchStats;
using namespace proven::box;

double gap_of(double proven, double searched) {
  if (proven == 0.0 && searched == 0.0) return 0.0;
  if (!(searched > 0.0)) return kInf;
  return std::max(0.0, (proven - searched) / searched);
}

SearchBudget budget_of(const ProvenBoundsOptions& o, const std::string& name, const double* gap_now) {
  SearchBudget b;
  b.max_boxes = o.max_boxes;
  b.max_seconds = o.max_seconds;
  b.cancel = o.cancel;
  if (o.progress) b.progress = [&o, name, gap_now](long boxes, double) { o.progress(name, boxes, *gap_now); };
  return b;
}

// A scalar maximum: `upper(box, work)` proven over the box (it may set the box's split),
// `value(work)` at its centre.
ProvenValue prove_maximum(const Problem& pb, const Layout& layout, const ProvenBoundsOptions& o,
                          const std::string& name, const BoundWitness& searched, double v_max,
                          const std::function<double(Box&, Workspace&)>& upper,
                          const std::function<double(const Box&, Workspace&)>& value) {
  ProvenValue r;
  r.searched = searched.value;
  r.witness = searched;
  double lower = searched.value, retired = 0.0, gap_now = kInf;
  const bool splittable = layout.dims() > 0;
  std::vector<double> scale;
  auto boxes = initial_boxes(pb, layout, &scale, v_max);
  const double tol = o.gap_tolerance;
  for (Box& box : boxes) box.upper = kInf;  // what a child inherits: nothing known yet
  // A child lies inside its parent, so the parent's bound holds on it too: the better one is kept,
  // which makes refinement monotone (the enclosures alone are not: a child's can be looser).
  std::function<void(Box&, Workspace&)> evaluate = [&](Box& box, Workspace& w) {
    const double inherited = box.upper;
    const double own = upper(box, w);
    box.upper = std::isnan(own) ? inherited : std::min(own, inherited);  // NaN: unknown, never dropped
    box.value = value(box, w);
  };
  // Called in box order (deterministic): a centre above the lower end raises it.
  std::function<double(const Box&)> key = [&](const Box& box) {
    if (box.value > lower) {
      lower = box.value;
      r.witness = centre_witness(pb, layout, box, box.value);
      r.search_missed = box.value > searched.value * (1.0 + 1e-9);
    }
    gap_now = gap_of(box.upper, lower);
    return splittable ? box.upper - (1.0 + tol) * lower : -1.0;
  };
  std::function<void(const Box&)> retire = [&](const Box& box) { retired = std::max(retired, box.upper); };
  SearchBudget budget = budget_of(o, name, &gap_now);
  const SearchStats st = proven::branch_and_bound<Workspace>(
      std::move(boxes), scale, [n = pb.n] { return Workspace(n); }, evaluate, key, retire, budget);
  r.proven = std::max(retired, lower);
  r.searched = lower;
  r.gap = gap_of(r.proven, r.searched);
  r.within_tolerance = r.gap <= tol;
  r.boxes = st.boxes;
  r.depth = st.depth;
  r.seconds = st.seconds;
  return r;
}

// ||M^-1 E|| over the box from X_c = M_c^-1 E_c at its centre, where the solve in the forms fails:
// M^-1 E = X_c + M^-1 (E - M X_c), so it is at most ||X_c|| + ||E - M X_c|| / lambda for any
// lambda <= lambda_min(M) over the box, whatever X_c is in floating point. The residual's forms
// vanish at the centre, so the bound is first order in the box's width, where ||E|| / lambda is not.
// `known` is a bound already held: +inf, without the costly parts, where this one cannot beat it
// (an entry's largest magnitude over the box is below the norm's, and lambda_min(M) below M's
// diagonal at the centre); `lambda_of` gives lambda only then.
// (A template on `lambda_of`: a std::function of its captures would allocate on every failing box.)
template <class LambdaOf>
double residual_norm_upper(const std::vector<proven::Taylor2>& M, const std::vector<proven::Taylor2>& E, int n,
                           double known, const LambdaOf& lambda_of, Workspace& w) {
  double ceiling = kInf;  // >= lambda_min(M) at the centre
  for (int k = 0; k < n * n; ++k) {
    w.point_M(k / n, k % n) = M[k].c;
    w.point_X(k / n, k % n) = E[k].c;
  }
  for (int i = 0; i < n; ++i) ceiling = std::min(ceiling, M[i * n + i].c + M[i * n + i].r);
  w.point_llt.compute(w.point_M);
  if (w.point_llt.info() != Eigen::Success) return kInf;
  w.point_llt.solveInPlace(w.point_X);
  if (!w.point_X.allFinite()) return kInf;
  double largest = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      proven::Taylor2 r = E[i * n + j];
      for (int k = 0; k < n; ++k) r = r - w.point_X(k, j) * M[i * n + k];
      largest = std::max(largest, proven::magnitude(r));
      w.columns[i * n + j] = std::move(r);
    }
  if (!(largest / ceiling < known)) return kInf;
  const double lambda = lambda_of();
  if (!(lambda > 0.0) || !(largest / lambda < known)) return kInf;
  for (int k = 0; k < n * n; ++k) w.affine_point[k] = proven::Affine(w.point_X(k / n, k % n));
  const double centre = proven::affine_spectral_norm_upper(w.affine_point, n, n);
  if (!(centre < known)) return kInf;
  // A residual norm above (known - centre) lambda cannot win: its vertices stop there.
  const double residual = proven::taylor_spectral_norm_upper(w.columns.data(), n, n, (known - centre) * lambda);
  return proven::add_up(centre, proven::div_up(residual, lambda));
}

double min_norm_constraints(const std::vector<bounds_detail::Point>& constraints, double* alpha0, double* alpha1) {
  auto [a0, a1] = bounds_detail::min_norm_affine(constraints);
  (void)a0;
  // alpha0 = max_i (h_i - alpha1 x_i), rounded up: then alpha0 + alpha1 x_i >= h_i exactly.
  double b0 = 0.0;
  for (const bounds_detail::Point& c : constraints) b0 = std::max(b0, proven::add_up(c.h, proven::mul_up(-a1, c.x)));
  *alpha0 = b0;
  *alpha1 = a1;
  return proven::sqrt_up(proven::add_up(proven::mul_up(b0, b0), proven::mul_up(a1, a1)));
}

// The proven tightest-minv majorant: boxes over the joints and payload for every direction
// (joint_box_bound.hpp), fanned out where needed into boxes over (joints, a face of the direction
// cube and its coordinates, the payload), each bounding ||P M^-1 n_tilde|| for every speed at once by points the
// majorant must lie above (evaluate_state_box). The boxes are refined until each meets (1 + tol)
// times the lower majorant: the min-norm majorant of attained points (the search's, and the exact
// values at box centres above it); the proven majorant is the min-norm one above every box's points.
ProvenMajorant prove_majorant(const Problem& pb, const ProvenBoundsOptions& o, const BoundsSummary& searched,
                              double v_max) {
  const int n = pb.n;
  const Layout layout = majorant_layout(pb);
  ProvenMajorant r;
  const AffineBound& found = searched.tightest_minv;
  std::vector<bounds_detail::Point> attained;
  for (const BoundWitness& w : found.active) attained.push_back({w.qdot.norm(), w.value, 0, 0.0});
  for (const auto& [x, h] : found.envelope) attained.push_back({x, h, 0, 0.0});
  SpeedLine line;
  line.l0 = found.alpha0;
  line.l1 = found.alpha1;
  line.tol = o.gap_tolerance;
  line.v_max = v_max;
  r.alpha_Psi.witness = found.active.empty() ? BoundWitness{} : found.active.front();
  std::vector<bounds_detail::Point> constraints;
  double gap_now = kInf;
  std::vector<double> scale;
  auto boxes = initial_boxes(pb, layout, &scale, v_max);
  // One box over the joints for every direction first (tag -1): it fans out into the faces where
  // the Christoffel bound cannot meet the line.
  boxes.resize(1);
  boxes.front().tag = -1;
  // A child lies inside its parent, so the parent's points bound it too: where they miss the line
  // by less than the child's own (its enclosures are not nested in the parent's), they are kept.
  std::function<void(Box&, Workspace&)> evaluate = [&](Box& box, Workspace& w) {
    w.parent_x.assign(box.bound_x.begin(), box.bound_x.end());
    w.parent_u.assign(box.bound_u.begin(), box.bound_u.end());
    evaluate_state_box(pb, layout, line, scale, box, w);
    auto miss = [&](const std::vector<double>& x, const std::vector<double>& u) {
      double m = -kInf;
      for (std::size_t k = 0; k < x.size(); ++k) m = std::max(m, std::isnan(u[k]) ? kInf : u[k] - line.at(x[k]));
      return m;
    };
    if (!w.parent_x.empty() && miss(w.parent_x, w.parent_u) < miss(box.bound_x, box.bound_u)) {
      box.bound_x.swap(w.parent_x);
      box.bound_u.swap(w.parent_u);
    }
  };
  // In box order (deterministic): centre values above the lower majorant raise it; a box is done
  // when its points lie within (1 + tol) of it.
  std::function<double(const Box&)> key = [&](const Box& box) {
    bool raised = false;
    for (const auto& [x, h] : box.samples)
      if (h > (line.l0 + line.l1 * x) * (1.0 + 1e-12)) {
        attained.push_back({x, h, 0, 0.0});
        raised = true;
      }
    if (raised) {
      const auto [a0, a1] = bounds_detail::min_norm_affine(attained);
      if (std::hypot(a0, a1) > std::hypot(line.l0, line.l1)) {
        line.l0 = a0;
        line.l1 = a1;
        double best = -kInf, speed = 0.0, value = 0.0;
        for (const auto& [x, h] : box.samples)
          if (h - (a0 + a1 * x) > best) {
            best = h - (a0 + a1 * x);
            speed = x;
            value = h;
          }
        r.alpha_Psi.witness = centre_witness(pb, layout, box, value, speed);
        r.alpha_Psi.search_missed = true;
      }
    }
    double miss = -kInf, ratio = 0.0;
    for (std::size_t k = 0; k < box.bound_x.size(); ++k) {
      miss = std::max(miss, box.bound_u[k] - line.at(box.bound_x[k]));
      ratio = std::max(ratio, box.bound_u[k] / std::max(line.at(box.bound_x[k]), 1e-300));
    }
    gap_now = ratio * (1.0 + line.tol) - 1.0;
    if (!box.complete) return std::max(box.excess, std::max(miss, 1e-300));
    return layout.dims() > 0 ? miss : -1.0;
  };
  std::function<void(const Box&)> retire = [&](const Box& box) {
    for (std::size_t k = 0; k < box.bound_x.size(); ++k)
      constraints.push_back({box.bound_x[k], box.bound_u[k], 0, 0.0});
  };
  const SearchStats st = proven::branch_and_bound<Workspace>(
      std::move(boxes), scale, [n] { return Workspace(n); }, evaluate, key, retire,
      budget_of(o, "alpha_Psi", &gap_now));
  r.alpha_Psi.proven = min_norm_constraints(constraints, &r.alpha0, &r.alpha1);
  r.alpha_Psi.searched = std::hypot(line.l0, line.l1);
  r.searched_alpha0 = line.l0;
  r.searched_alpha1 = line.l1;
  r.alpha_Psi.gap = gap_of(r.alpha_Psi.proven, r.alpha_Psi.searched);
  r.alpha_Psi.within_tolerance = r.alpha_Psi.gap <= o.gap_tolerance;
  r.alpha_Psi.boxes = st.boxes;
  r.alpha_Psi.depth = st.depth;
  r.alpha_Psi.seconds = st.seconds;
  return r;
}

}  // namespace

ProvenBoundsSummary prove_bounds(const RobotDescription& truth, const Estimate& estimate, const BoundsOptions& options,
                                 const BoundsSummary& searched, const ProvenBoundsOptions& proven_options) {
  std::string error;
  if (!proven_options.IsValid(&error)) throw std::invalid_argument("proven bounds: " + error);
  if (const std::string why = proven_bounds_unsupported(truth, estimate, options); !why.empty())
    throw std::invalid_argument("proven bounds: " + why);
  if (!searched.run) throw std::invalid_argument("prove_bounds: the searched summary has not been computed");
  const auto start = std::chrono::steady_clock::now();
  std::optional<tbb::global_control> threads;
  if (proven_options.threads > 0)
    threads.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(proven_options.threads));
  const Problem pb = make_problem(truth, estimate, options, searched.diagonal);
  const int n = pb.n;
  const double v_max = searched.options.v_max;
  ProvenBoundsSummary s;
  s.options = proven_options;

  Layout config;
  config.joints = pb.mass_joints;
  config.payload = pb.payload.has_value();
  config.n = n;

  std::vector<double> mass_scale;  // the widths splits are relative to, as prove_maximum's
  initial_boxes(pb, config, &mass_scale, v_max);
  auto widest_mass_joint = [&](const Box& box) {  // -1 (the driver's widest) without joints
    int best = config.joints.empty() ? -1 : 0;
    for (int k = 1; k < static_cast<int>(config.joints.size()); ++k)
      if ((box.hi[k] - box.lo[k]) / mass_scale[k] > (box.hi[best] - box.lo[best]) / mass_scale[best]) best = k;
    return best;
  };

  // M_u = 1 / inf lambda_min(M).
  s.M_u = prove_maximum(
      pb, config, proven_options, "M_u", searched.M_u, v_max,
      [&](Box& box, Workspace& w) {
        const Interval p = decode<Interval>(pb, config, box, w.box, nullptr, nullptr);
        masses(pb, p, w.box, {.error = false, .third_order = false});
        const proven::Taylor2 pt = decode_variables<proven::Taylor2>(pb, config, box, w.taylor, nullptr);
        masses(pb, pt, w.taylor, {.error = false, .third_order = false});
        for (int k = 0; k < n * n; ++k) w.affine.M[k] = proven::to_affine(w.taylor.M[k]);
        box.split = most_sensitive(w.affine.M);
        const double lambda = std::max({proven::min_eigenvalue_lower(as_matrix(w.box.M, n, n)),
                                        proven::affine_min_eigenvalue_lower(w.affine.M, n), pb.lambda_floor});
        return lambda > 0.0 ? proven::div_up(1.0, lambda) : kInf;
      },
      [&](const Box& box, Workspace& w) {
        const double p = decode<double>(pb, config, box, w.centre, nullptr, nullptr);
        masses(pb, p, w.centre, {.error = false, .third_order = false});
        const double lambda =
            Eigen::SelfAdjointEigenSolver<Matrix>(as_matrix(w.centre.M, n), Eigen::EigenvaluesOnly).eigenvalues()(0);
        return 1.0 / lambda;
      });

  // alpha_M = sup ||M^-1 (M_hat - M)||.
  if (pb.loop == InnerLoop::kPFL && !pb.payload) {
    s.alpha_M.proven = s.alpha_M.searched = s.alpha_M.gap = 0.0;
    s.alpha_M.within_tolerance = true;
    s.alpha_M.witness = searched.alpha_M;
  } else {
    s.alpha_M = prove_maximum(
        pb, config, proven_options, "alpha_M", searched.alpha_M, v_max,
        [&](Box& box, Workspace& w) {
          const Interval p = decode<Interval>(pb, config, box, w.box, nullptr, nullptr);
          masses(pb, p, w.box);
          double bound = proven::solve_norm_upper(as_matrix(w.box.M, n, n), as_matrix(w.box.E, n, n), pb.lambda_floor);
          // X = M^-1 E column by column in second-order Taylor models, enclosed by affine forms
          // for its norm at the cube's vertices.
          const proven::Taylor2 pt = decode_variables<proven::Taylor2>(pb, config, box, w.taylor, nullptr);
          masses(pb, pt, w.taylor);
          for (int k = 0; k < n * n; ++k) w.affine.M[k] = proven::to_affine(w.taylor.M[k]);
          box.split = most_sensitive(w.affine.M);
          // Every column in one solve: the elimination is done once.
          if (!proven::preconditioned_solve(n, w.taylor.M.data(), w.taylor.E.data(), w.taylor_solve, w.columns.data(),
                                            n)) {
            const int k = relative_variation_split(w.taylor.M, n, static_cast<int>(box.lo.size()));
            box.split = k >= 0 ? k : widest_mass_joint(box);
            const auto lambda = [&] {
              return std::max({proven::affine_min_eigenvalue_lower(w.affine.M, n),
                               proven::min_eigenvalue_lower(as_matrix(w.box.M, n, n)), pb.lambda_floor});
            };
            return std::min(bound, residual_norm_upper(w.taylor.M, w.taylor.E, n, bound, lambda, w));
          }
          for (int k = 0; k < n * n; ++k) w.affine_X[k] = proven::to_affine(w.columns[k]);
          // Split where M^-1 E itself moves most, once its forms' coefficients outweigh their
          // remainders: M's heaviest entries need not be where its inverse varies.
          if (const int k = most_sensitive(w.affine_X); k >= 0) box.split = k;
          return std::min(bound, proven::taylor_spectral_norm_upper(w.columns.data(), n, n));
        },
        [&](const Box& box, Workspace& w) {
          const double p = decode<double>(pb, config, box, w.centre, nullptr, nullptr);
          masses(pb, p, w.centre);
          const Matrix X = as_matrix(w.centre.M, n).llt().solve(Matrix(as_matrix(w.centre.E, n)));
          return max_singular_value(X);
        });
  }
  if (proven_options.majorant && pb.loop == InnerLoop::kPFL && !pb.payload) {
    // n_hat = n: n_tilde is zero by construction (friction included), nothing to prove.
    ProvenValue& a = s.tightest_minv.alpha_Psi;
    a.proven = a.searched = a.gap = 0.0;
    a.within_tolerance = true;
    a.witness = searched.tightest_minv.active.empty() ? BoundWitness{} : searched.tightest_minv.active.front();
    s.alpha_Psi = 0.0;
  } else if (proven_options.majorant) {
    s.tightest_minv = prove_majorant(pb, proven_options, searched, v_max);
    s.alpha_Psi = s.tightest_minv.alpha_Psi.proven;
  }
  s.complete = s.M_u.within_tolerance && s.alpha_M.within_tolerance &&
               (!proven_options.majorant || s.tightest_minv.alpha_Psi.within_tolerance);
  s.cancelled = proven_options.cancel && proven_options.cancel->load();
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  s.run = true;
  return s;
}

}  // namespace dyra
