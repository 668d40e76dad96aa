#include "dyra/search/refine.hpp"

#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "dyra/search/certify.hpp"
#include "search/local_search.hpp"
#include "search/worst_case_search.hpp"

namespace dyra {

using detail::best_result;
using detail::clip_to_bounds;
using detail::resolved_threads;
using detail::sample_delta;
using detail::search_all;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// sin(s)/s, and (d/ds sinc(s)) / s, both analytic at 0.
double sinc(double s) { return std::abs(s) < 1e-4 ? 1.0 - s * s / 6.0 : std::sin(s) / s; }
double sinc_derivative_over_s(double s) {
  const double s2 = s * s;
  if (std::abs(s) < 1e-2) return -1.0 / 3.0 + s2 / 30.0 - s2 * s2 / 840.0;
  return (s * std::cos(s) - std::sin(s)) / (s2 * s);
}
// Keeps only the entries of the blocks: Delta has no others to move.
void keep_block_entries(const UncertaintyStructure& s, Matrix& gradient) {
  Index r = 0, c = 0;
  for (const UncertaintyBlock& b : s.blocks) {
    gradient.block(r, 0, b.rows, c).setZero();
    gradient.block(r, c + b.cols, b.rows, gradient.cols() - c - b.cols).setZero();
    r += b.rows;
    c += b.cols;
  }
}
}  // namespace

BallParameterization::BallParameterization(const UncertaintyStructure& structure, const UncertaintyBounds& bounds)
    : structure_(structure) {
  auto add = [&](Index row, Index col, Index rows, Index cols, double alpha) {
    if (rows == 0 || cols == 0 || !(alpha > 0.0)) return;
    blocks_.push_back({row, col, rows, cols, size_, alpha});
    size_ += rows * cols;
  };
  check_bounds(structure, bounds);
  for (std::size_t k = 0; k < structure.size(); ++k)
    add(structure.row_offset(k), structure.col_offset(k), structure.blocks[k].rows, structure.blocks[k].cols,
        bounds.radius[k]);
}

void BallParameterization::decompose(const Block& b, const double* y) {
  y_ = Eigen::Map<const Matrix>(y + b.offset, b.rows, b.cols);
  gram_.noalias() = y_.transpose() * y_;
  eigen_.compute(gram_);
  w_ = eigen_.eigenvectors();
  sigma_ = eigen_.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  h_.resize(b.cols);
  for (Index i = 0; i < b.cols; ++i) h_[i] = sinc(sigma_[i]);
  h_w_ = w_ * h_.asDiagonal() * w_.transpose();  // h(Y^T Y)
}

void BallParameterization::to_delta(const double* y, MatrixRef delta) {
  check_size("Delta", structure_.rows(), structure_.cols(), delta);
  delta.setZero();
  for (const Block& b : blocks_) {
    decompose(b, y);
    delta.block(b.row, b.col, b.rows, b.cols).noalias() = b.alpha * y_ * h_w_;
  }
}

void BallParameterization::from_delta(ConstMatrixRef delta, double* y) {
  check_size("Delta", structure_.rows(), structure_.cols(), delta);
  for (const Block& b : blocks_) {
    const Matrix unit = delta.block(b.row, b.col, b.rows, b.cols) / b.alpha;
    Eigen::JacobiSVD<Matrix> svd(unit, Eigen::ComputeThinU | Eigen::ComputeThinV);
    Vector angles = svd.singularValues();
    for (Index i = 0; i < angles.size(); ++i) angles[i] = std::asin(std::min(angles[i], 1.0));
    Eigen::Map<Matrix>(y + b.offset, b.rows, b.cols) = svd.matrixU() * angles.asDiagonal() * svd.matrixV().transpose();
  }
}

void BallParameterization::pull_back(const double* y, ConstMatrixRef gradient_delta, double* gradient_y) {
  check_size("dphi/dDelta", structure_.rows(), structure_.cols(), gradient_delta);
  for (const Block& b : blocks_) {
    decompose(b, y);
    const auto g = gradient_delta.block(b.row, b.col, b.rows, b.cols);
    // Divided differences of h over the eigenvalues x = sigma^2 (Daleckii-Krein), written in sigma
    // so that near-equal pairs use the derivative at their midpoint instead of cancelling.
    divided_.resize(b.cols, b.cols);
    for (Index i = 0; i < b.cols; ++i) {
      for (Index j = 0; j < b.cols; ++j) {
        const double si = sigma_[i], sj = sigma_[j];
        if (std::abs(si - sj) <= 1e-5 * (1.0 + si + sj)) {
          divided_(i, j) = 0.5 * sinc_derivative_over_s(0.5 * (si + sj));
        } else {
          divided_(i, j) = (h_[i] - h_[j]) / ((si - sj) * (si + sj));
        }
      }
    }
    e_.noalias() = y_.transpose() * g;
    const Matrix symmetric = e_ + e_.transpose();
    const Matrix inner = divided_.cwiseProduct(w_.transpose() * symmetric * w_);
    Eigen::Map<Matrix> out(gradient_y + b.offset, b.rows, b.cols);
    out.noalias() = b.alpha * (g * h_w_);
    out.noalias() += b.alpha * (y_ * (w_ * inner * w_.transpose()));
  }
}

WorstCaseWorkspace::WorstCaseWorkspace(const DualYoulaModel& model, const HinfOptions& options)
    : sample(model, options), channel_system(model.uncertainty_channel()) {
  channel.reset(channel_system);
}

ObjectiveValue hinf_objective(const DualYoulaModel& model, ConstMatrixRef delta, WorstCaseWorkspace& ws,
                              Matrix* gradient) {
  ObjectiveValue result;
  const SampleEvaluation e = evaluate_sample(model, delta, ws.sample);
  result.stable = e.stable;
  result.value = e.stable ? e.hinf.value : kInf;
  result.peak_frequency = e.hinf.peak_frequency;
  if (!gradient || !e.stable) return result;
  gradient->setZero(delta.rows(), delta.cols());
  if (!(e.hinf.value > 0.0)) return result;  // Delta = 0: S = 0, no direction is preferred

  const Index nz = model.plant().uncertainty_outputs(), nw = model.plant().uncertainty_inputs();
  const Index nu = model.inputs(), ny = model.outputs();
  if (std::isinf(result.peak_frequency)) {
    ws.t = ws.channel_system.D.cast<Complex>();
  } else if (!ws.channel.evaluate(result.peak_frequency, ws.t)) {
    return result;  // T_Delta is stable, so this does not happen; no gradient rather than a wrong one
  }
  const auto t11 = ws.t.topLeftCorner(nz, nw);
  const auto t12 = ws.t.topRightCorner(nz, nu);
  const auto t21 = ws.t.bottomLeftCorner(ny, nw);
  const ComplexMatrix d = delta.cast<Complex>();
  // a = (I - T11 Delta)^-1 T12, S = T21 Delta a.
  ws.inner = ComplexMatrix::Identity(nz, nz) - t11 * d;
  Eigen::PartialPivLU<ComplexMatrix> lu(ws.inner);
  ws.gain_rhs = lu.solve(t12);
  ws.s = t21 * d * ws.gain_rhs;
  ws.svd.compute(ws.s, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const ComplexVector u = ws.svd.matrixU().col(0), v = ws.svd.matrixV().col(0);
  const ComplexVector a = ws.gain_rhs * v;  // (I - T11 Delta)^-1 T12 v
  // b^T with b = u^H T21 (I - Delta T11)^-1, i.e. (I - Delta T11)^T b^T = (u^H T21)^T.
  const ComplexMatrix outer = ComplexMatrix::Identity(nw, nw) - d * t11;
  const ComplexVector bt = outer.transpose().partialPivLu().solve((u.adjoint() * t21).transpose());
  *gradient = (bt * a.transpose()).real();
  keep_block_entries(model.uncertainty(), *gradient);
  return result;
}

ObjectiveValue abscissa_objective(const DualYoulaModel& model, ConstMatrixRef delta, WorstCaseWorkspace& ws,
                                  Matrix* gradient) {
  ObjectiveValue result;
  const SampleEvaluation e = check_sample(model, delta, ws.sample);
  result.stable = e.stable;
  if (e.assembly != AssemblyStatus::kOk) {
    result.value = kInf;
    return result;
  }
  if (delta.isZero(0.0)) {
    // check_sample settles Delta = 0 without A_bar; A_bar is then the nominal loop.
    result.value = spectral_abscissa(model.nominal_loop());
  } else {
    result.value = e.hinf.spectral_abscissa;
  }
  if (!gradient) return result;
  gradient->setZero(delta.rows(), delta.cols());
  Matrix loop = model.nominal_loop();
  if (!delta.isZero(0.0)) loop = ws.sample.dual_youla.loop_block;
  ws.eigen.compute(loop, true);
  if (ws.eigen.info() != Eigen::Success) return result;
  const ComplexVector& lambda = ws.eigen.eigenvalues();
  Index k = 0;
  for (Index i = 1; i < lambda.size(); ++i)
    if (lambda[i].real() > lambda[k].real() || (lambda[i].real() == lambda[k].real() && lambda[i].imag() > 0)) k = i;
  const ComplexMatrix vectors = ws.eigen.eigenvectors();
  ws.vectors_lu.compute(vectors);
  // The left eigenvector row: e_k^T V^-1, so that (row) V_k = 1.
  const ComplexVector left = ws.vectors_lu.inverse().row(k).transpose();
  const ComplexVector right = vectors.col(k);
  // dA_bar = B_w dL C_zeta with dL = (I - Delta M)^-1 dDelta (I + M L).
  const Index nw = model.plant().uncertainty_inputs();
  ComplexVector p = (left.transpose() * model.loop_input().cast<Complex>()).transpose();  // (row B_w)^T
  ComplexVector q = model.loop_output().cast<Complex>() * right;                          // C_zeta x
  if (model.has_feedthrough()) {
    const Matrix well_posed = Matrix::Identity(nw, nw) - delta * model.feedthrough();
    ws.well_posed_lu.compute(well_posed);
    p = ws.well_posed_lu.inverse().transpose().cast<Complex>() * p;
    const Matrix l = ws.well_posed_lu.solve(Matrix(delta));
    q = (Matrix::Identity(model.feedthrough().rows(), model.feedthrough().rows()) + model.feedthrough() * l)
            .cast<Complex>() *
        q;
  }
  *gradient = (p * q.transpose()).real();
  keep_block_entries(model.uncertainty(), *gradient);
  return result;
}

bool LocalSearchOptions::IsValid(std::string* error) const {
  if (max_evaluations < 1) {
    if (error) *error = fmt::format("max_evaluations: expected >= 1, got {}", max_evaluations);
    return false;
  }
  if (!(relative_tolerance > 0.0 && relative_tolerance < 1.0)) {
    if (error) *error = fmt::format("relative_tolerance: expected in (0, 1), got {}", relative_tolerance);
    return false;
  }
  return true;
}

namespace {
struct SearchState {
  const DualYoulaModel* model;
  BallParameterization* parameters;
  RefineObjective objective;
  WorstCaseWorkspace* workspace;
  const LocalSearchOptions* options;
  Matrix delta, gradient_delta;
  LocalSearchResult* result;
};

double search_objective(unsigned n, const double* y, double* gradient, void* data) {
  SearchState& st = *static_cast<SearchState*>(data);
  st.parameters->to_delta(y, st.delta);
  Matrix* g = gradient ? &st.gradient_delta : nullptr;
  const ObjectiveValue v = st.objective == RefineObjective::kHinfNorm
                               ? hinf_objective(*st.model, st.delta, *st.workspace, g)
                               : abscissa_objective(*st.model, st.delta, *st.workspace, g);
  LocalSearchResult& r = *st.result;
  ++r.evaluations;
  if (!v.stable) {
    // A destabilizing Delta is the strongest witness either objective can find; keep the first,
    // or for (b) the most destabilizing one.
    const bool better = !r.destabilizing || (st.objective == RefineObjective::kSpectralAbscissa && v.value > r.value);
    if (better) {
      r.destabilizing = true;
      r.value = v.value;
      r.delta = st.delta;
    }
    if (st.objective == RefineObjective::kHinfNorm || st.options->stop_when_destabilized || std::isinf(v.value))
      throw nlopt::forced_stop();
  } else if (!r.destabilizing && v.value > r.value) {
    r.value = v.value;
    r.peak_frequency = v.peak_frequency;
    r.delta = st.delta;
  }
  if (gradient) st.parameters->pull_back(y, st.gradient_delta, gradient);
  (void)n;
  return v.value;
}
}  // namespace

LocalSearchResult maximize_locally(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                   RefineObjective objective, ConstMatrixRef start, WorstCaseWorkspace& workspace,
                                   const LocalSearchOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("LocalSearchOptions: " + error);
  BallParameterization parameters(model.uncertainty(), bounds);
  LocalSearchResult result;
  SearchState state{&model, &parameters, objective, &workspace, &options, Matrix(start), Matrix(), &result};
  std::vector<double> y(static_cast<std::size_t>(parameters.size()));
  parameters.from_delta(start, y.data());
  if (parameters.size() == 0) {
    search_objective(0, y.data(), nullptr, &state);
    return result;
  }
  nlopt::opt opt(nlopt::LD_LBFGS, static_cast<unsigned>(parameters.size()));
  opt.set_maxeval(options.max_evaluations);
  opt.set_ftol_rel(options.relative_tolerance);
  opt.set_xtol_rel(options.relative_tolerance);
  double value = 0.0;
  // Every ending keeps the best point the objective recorded (a stop means a destabilizing Delta).
  (void)detail::run_local_search(opt, /*maximize=*/true, search_objective, &state, y, value);
  if (result.delta.size() == 0) result.delta = start;
  clip_to_bounds(model.uncertainty(), bounds, result.delta);
  return result;
}

namespace detail {
void clip_to_bounds(const UncertaintyStructure& s, const UncertaintyBounds& bounds, MatrixRef delta) {
  auto clip = [](auto block, double alpha) {
    if (block.size() == 0) return;
    const double norm = max_singular_value(Matrix(block));
    if (norm > alpha) block *= alpha > 0.0 ? alpha / norm : 0.0;
  };
  for (std::size_t k = 0; k < s.size(); ++k)
    clip(delta.block(s.row_offset(k), s.col_offset(k), s.blocks[k].rows, s.blocks[k].cols), bounds.radius[k]);
}

}  // namespace detail

bool RefineOptions::IsValid(std::string* error) const {
  if (starts < 0 || random_starts < 0 || starts + random_starts < 1 || starts > 1000 || random_starts > 1000) {
    if (error)
      *error = fmt::format("starts, random_starts: expected 0..1000 each and at least one start, got {} and {}", starts,
                           random_starts);
    return false;
  }
  if (threads < 0 || threads > kMaxThreads) {
    if (error) *error = fmt::format("threads: expected 0 (every hardware thread) to {}, got {}", kMaxThreads, threads);
    return false;
  }
  return local.IsValid(error);
}

namespace detail {
int resolved_threads(int threads) { return threads > 0 ? threads : tbb::info::default_concurrency(); }

std::vector<LocalSearchResult> search_all(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                          RefineObjective objective, const std::vector<Matrix>& starts,
                                          const HinfOptions& hinf, const LocalSearchOptions& local, int threads) {
  std::vector<LocalSearchResult> results(starts.size());
  tbb::enumerable_thread_specific<WorstCaseWorkspace> workspaces([&] { return WorstCaseWorkspace(model, hinf); });
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism,
                                  std::max<std::size_t>(threads, tbb::info::default_concurrency()));
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, starts.size(), [&](std::size_t k) {
      results[k] = maximize_locally(model, bounds, objective, starts[k], workspaces.local(), local);
    });
  });
  return results;
}

std::size_t best_result(const std::vector<LocalSearchResult>& results) {
  std::size_t best = 0;
  for (std::size_t k = 1; k < results.size(); ++k) {
    const LocalSearchResult &r = results[k], &b = results[best];
    if (r.destabilizing != b.destabilizing) {
      if (r.destabilizing) best = k;
    } else if (r.value > b.value) {
      best = k;
    }
  }
  return best;
}

Matrix sample_delta(const DeltaSampler& sampler, std::uint64_t index, const UncertaintyBounds& bounds) {
  const UncertaintyStructure& s = sampler.structure();
  Matrix delta(s.rows(), s.cols());
  SamplerWorkspace scratch;
  sampler.sample(index, bounds, scratch, delta);
  return delta;
}

}  // namespace detail

namespace {
// The tolerance used while searching: tighter than the reporting one, so the objective the
// optimizer sees is smooth to far below its step sizes.
HinfOptions search_hinf_options(HinfOptions options) {
  options.tolerance = std::min(options.tolerance, 1e-12);
  return options;
}
}  // namespace

RefineSummary refine_worst_case(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                const MonteCarloOptions& monte_carlo, const RefineOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("RefineOptions: " + error);
  const auto start_time = std::chrono::steady_clock::now();
  RefineSummary summary;
  summary.options = options;
  MonteCarloOptions mc = monte_carlo;
  mc.keep_best = std::max(1, options.starts);
  mc.threads = options.threads;
  summary.monte_carlo = run_monte_carlo(model, bounds, mc);
  const MonteCarloSummary& s = summary.monte_carlo;
  summary.gamma_mc = s.gamma_hat;
  if (s.cancelled) return summary;  // status stays "not run"
  const int threads = resolved_threads(options.threads);
  const DeltaSampler sampler(model.uncertainty(), mc.seed);
  const std::uint64_t first_random = s.samples;

  auto starts_from = [&](const std::vector<RankedSample>& ranked) {
    std::vector<Matrix> starts;
    for (std::size_t k = 0; k < ranked.size() && static_cast<int>(k) < options.starts; ++k)
      starts.push_back(sample_delta(sampler, ranked[k].index, bounds));
    for (int k = 0; k < options.random_starts; ++k)
      starts.push_back(sample_delta(sampler, first_random + static_cast<std::uint64_t>(k), bounds));
    return starts;
  };
  const HinfOptions hinf = search_hinf_options(mc.hinf);

  // (b) The spectral abscissa, always: it gives max_real_part, and may destabilize a loop that
  // sampling found stable.
  const std::vector<Matrix> abscissa_starts = starts_from(s.best_abscissae);
  const std::vector<LocalSearchResult> abscissa =
      search_all(model, bounds, RefineObjective::kSpectralAbscissa, abscissa_starts, hinf, options.local, threads);
  summary.local_searches += static_cast<int>(abscissa.size());
  for (const LocalSearchResult& r : abscissa) summary.evaluations += r.evaluations;
  const LocalSearchResult& best_abscissa = abscissa[best_result(abscissa)];
  const double sampled_abscissa = s.best_abscissae.empty() ? -kInf : s.best_abscissae.front().value;
  summary.max_real_part = std::max(best_abscissa.value, sampled_abscissa);

  SampleWorkspace reporter(model, mc.hinf);
  if (s.status == MonteCarloStatus::kUnstable) {
    summary.destabilizing = true;
    summary.delta = s.worst_delta;
  } else if (best_abscissa.destabilizing) {
    summary.destabilizing = true;
    summary.improved = true;
    summary.delta = best_abscissa.delta;
  } else {
    // (a) The norm, from the best samples.
    const std::vector<LocalSearchResult> norm =
        search_all(model, bounds, RefineObjective::kHinfNorm, starts_from(s.best_norms), hinf, options.local, threads);
    summary.local_searches += static_cast<int>(norm.size());
    for (const LocalSearchResult& r : norm) summary.evaluations += r.evaluations;
    const LocalSearchResult& best = norm[best_result(norm)];
    summary.delta = s.worst_delta;
    summary.gamma_lower = s.gamma_hat;
    summary.peak_frequency = s.peak_frequency;
    if (best.destabilizing) {
      summary.destabilizing = true;
      summary.improved = true;
      summary.delta = best.delta;
    } else {
      // Reported as dyra eval computes it, with the configured tolerance; kept only if it beats
      // the sample, so gamma_lower >= gamma_mc always.
      const SampleEvaluation e = evaluate_sample(model, best.delta, reporter);
      if (!e.stable) {
        summary.destabilizing = true;
        summary.improved = true;
        summary.delta = best.delta;
      } else if (e.hinf.value > s.gamma_hat) {
        summary.improved = true;
        summary.delta = best.delta;
        summary.gamma_lower = e.hinf.value;
        summary.peak_frequency = e.hinf.peak_frequency;
      }
    }
  }
  if (summary.destabilizing) {
    summary.status = RefineStatus::kDestabilizing;
    summary.gamma_lower = kInf;
    summary.peak_frequency = std::numeric_limits<double>::quiet_NaN();
    const SampleEvaluation e = check_sample(model, summary.delta, reporter);
    if (e.stable) throw std::logic_error("refine: a destabilizing witness was judged stable on re-evaluation");
  } else {
    summary.status = RefineStatus::kFinite;
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return summary;
}

}  // namespace dyra
