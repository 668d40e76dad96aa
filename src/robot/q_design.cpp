#include "dyra/robot/q_design.hpp"

#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "dyra/core/sampling.hpp"
#include "search/local_search.hpp"

namespace dyra {

namespace {

constexpr std::uint32_t kStartStream = 0x61;

struct DesignCase {
  double payload;
  const SinusoidTrajectory* trajectory;  // null: the scenario's own
  int trajectory_index;
};

std::vector<DesignCase> cases_of(const std::vector<double>& payloads,
                                 const std::vector<SinusoidTrajectory>& trajectories) {
  std::vector<DesignCase> out;
  for (double p : payloads) {
    if (trajectories.empty()) out.push_back({p, nullptr, 0});
    for (std::size_t t = 0; t < trajectories.size(); ++t) out.push_back({p, &trajectories[t], static_cast<int>(t)});
  }
  return out;
}

bool same_trajectory(const SinusoidTrajectory& a, const SinusoidTrajectory& b) {
  return a.q0 == b.q0 && a.amplitude == b.amplitude && a.frequency == b.frequency && a.duration == b.duration;
}

// The objective and the best point so far; every evaluation goes through here, in order.
class DesignObjective {
 public:
  DesignObjective(const DualYoulaModel& model, const RobotScenario& scenario, const QDesignOptions& options,
                  const QParameterization& parameterization, tbb::task_arena& arena)
      : model_(model), scenario_(scenario), options_(options), parameterization_(parameterization), arena_(arena) {
    sim_ = options.simulation;
    sim_.record = false;
    if (options.family == DesignFamily::kNetwork) {
      sim_.continuous_controller = true;  // J and the network run in continuous time
      central_ = central_system(model);
    }
    train_ = cases_of(options.train_payloads, options.train_trajectories);
    std::vector<SimulationVerdict> verdicts;
    reference_ = simulate_all(implemented_controller(model, zero_parameter(model), sim_.continuous_controller, sim_.ts),
                              train_, &verdicts);
    for (std::size_t i = 0; i < reference_.size(); ++i)
      if (verdicts[i] != SimulationVerdict::kStable || !(reference_[i] > 0.0) || !std::isfinite(reference_[i]))
        throw std::invalid_argument(fmt::format(
            "design: K0 on training case {} (payload {} kg, trajectory {}) ends {} with error_l2 {} "
            "(expected a stable run with a nonzero error)",
            i + 1, train_[i].payload, train_[i].trajectory_index + 1, to_string(verdicts[i]), reference_[i]));
    best_theta_.assign(static_cast<std::size_t>(parameterization.dimension()), 0.0);
  }

  // The network family, once its row scales are known (network designs; before the first evaluation).
  void set_network(const NetworkFamily& family, double filter_norm) {
    family_ = &family;
    filter_norm_ = filter_norm;
    best_theta_.assign(static_cast<std::size_t>(family.dimension()), 0.0);
  }
  ProjectedNetwork network_of(const double* theta) const {
    return project_onto_certified_set(family_->build(theta), filter_norm_, options_.gamma, options_.rho);
  }

  double operator()(const double* theta) {
    if (options_.cancel && options_.cancel->load()) throw nlopt::forced_stop();
    if (evaluations_ >= options_.budget) throw nlopt::forced_stop();
    std::optional<ProjectedParameter> p;
    std::optional<ProjectedNetwork> net;
    if (family_) {
      net = network_of(theta);
      max_loop_norm_ = std::max(max_loop_norm_, net->loop_norm);
    } else {
      p = project_onto_certified_set(parameterization_.build(theta), options_.gamma, options_.rho);
      assert(p->loop_norm <= options_.rho * (1.0 + 1e-9));
      max_loop_norm_ = std::max(max_loop_norm_, p->loop_norm);
      if (options_.on_candidate) options_.on_candidate(p->q, p->loop_norm);
    }
    const std::size_t dims = best_theta_.size();
    const std::size_t k = static_cast<std::size_t>(evaluations_);
    double value = 0.0;
    const bool replayed = options_.replay && k < options_.replay->size();
    if (replayed) {
      const RecordedEvaluation& recorded = (*options_.replay)[k];
      if (recorded.theta.size() != dims || !std::equal(theta, theta + dims, recorded.theta.begin())) {
        replay_mismatch_ = static_cast<int>(k) + 1;
        throw nlopt::forced_stop();
      }
      value = recorded.value;
    } else {
      std::vector<SimulationVerdict> verdicts;
      const std::vector<double> errors =
          net ? simulate_network(net->q, train_, &verdicts)
              : simulate_all(implemented_controller(model_, p->q, sim_.continuous_controller, sim_.ts), train_,
                             &verdicts);
      for (std::size_t i = 0; i < errors.size(); ++i)
        value += verdicts[i] == SimulationVerdict::kStable ? errors[i] / reference_[i] : kUnstablePenalty;
      value /= static_cast<double>(errors.size());
    }
    ++evaluations_;
    if (options_.on_evaluation && !replayed)
      options_.on_evaluation(evaluations_, RecordedEvaluation{std::vector<double>(theta, theta + dims), value});
    if (value < best_) {
      best_ = value;
      best_theta_.assign(theta, theta + best_theta_.size());
    }
    if (options_.progress) options_.progress(evaluations_, options_.budget, best_);
    return value;
  }

  // error_l2 of each case under `controller`, simulated in parallel (each run is independent).
  std::vector<double> simulate_all(const StateSpace& controller, const std::vector<DesignCase>& cases,
                                   std::vector<SimulationVerdict>* verdicts, std::vector<double>* speeds = nullptr) {
    std::vector<double> errors(cases.size());
    if (speeds) speeds->assign(cases.size(), 0.0);
    std::vector<SimulationVerdict> v(cases.size());
    arena_.execute([&] {
      tbb::parallel_for(std::size_t{0}, cases.size(), [&](std::size_t i) {
        const RobotScenario run = case_scenario(cases[i]);
        const SimulationSummary s = simulate_robot(run, controller, sim_, workspaces_.local());
        errors[i] = s.error_l2;
        v[i] = s.verdict;
        if (speeds) (*speeds)[i] = s.max_speed;
      });
    });
    if (verdicts) *verdicts = std::move(v);
    return errors;
  }

  // The same for J closed with a network; `energies` (optional) per case.
  std::vector<double> simulate_network(const NetworkParameter& net, const std::vector<DesignCase>& cases,
                                       std::vector<SimulationVerdict>* verdicts, std::vector<double>* speeds = nullptr,
                                       std::vector<ParameterEnergies>* energies = nullptr) {
    std::vector<double> errors(cases.size());
    if (speeds) speeds->assign(cases.size(), 0.0);
    if (energies) energies->assign(cases.size(), ParameterEnergies{});
    std::vector<SimulationVerdict> v(cases.size());
    arena_.execute([&] {
      tbb::parallel_for(std::size_t{0}, cases.size(), [&](std::size_t i) {
        const RobotScenario run = case_scenario(cases[i]);
        NetworkOperator q(net);
        const SimulationSummary s = simulate_robot_continuous_q(run, central_, q, sim_, workspaces_.local(),
                                                                energies ? &(*energies)[i] : nullptr);
        errors[i] = s.error_l2;
        v[i] = s.verdict;
        if (speeds) (*speeds)[i] = s.max_speed;
      });
    });
    if (verdicts) *verdicts = std::move(v);
    return errors;
  }

  RobotScenario case_scenario(const DesignCase& c) const {
    RobotScenario run = scenario_;
    run.payload = c.payload;
    if (c.trajectory) {
      run.reference = *c.trajectory;
      run.x0.setZero();
      run.x0.head(run.reference.q0.size()) = run.reference.q0;
    }
    return run;
  }
  const std::vector<DesignCase>& training_cases() const { return train_; }

  int evaluations() const { return evaluations_; }
  int replay_mismatch() const { return replay_mismatch_; }  // the 1-based evaluation that left the replay; 0: none
  double best() const { return best_; }
  const std::vector<double>& best_theta() const { return best_theta_; }
  double max_loop_norm() const { return max_loop_norm_; }
  const SimulationOptions& simulation() const { return sim_; }

 private:
  const DualYoulaModel& model_;
  const RobotScenario& scenario_;
  const QDesignOptions& options_;
  const QParameterization& parameterization_;
  tbb::task_arena& arena_;
  SimulationOptions sim_;
  StateSpace central_;                     // J (network designs)
  const NetworkFamily* family_ = nullptr;  // set: a network design
  double filter_norm_ = 0.0;
  tbb::enumerable_thread_specific<SimulationWorkspace> workspaces_;
  std::vector<DesignCase> train_;
  std::vector<double> reference_;
  std::vector<double> best_theta_;
  double best_ = std::numeric_limits<double>::infinity();
  double max_loop_norm_ = 0.0;
  int evaluations_ = 0;
  int replay_mismatch_ = 0;
};

double call_objective(unsigned, const double* x, double*, void* data) {
  return (*static_cast<DesignObjective*>(data))(x);
}

// One derivative-free search from x on at most `evaluations` evaluations; false when cancelled.
bool run_search(nlopt::algorithm algorithm, DesignObjective& objective, std::vector<double> x, int evaluations,
                double initial_step) {
  if (evaluations <= 0) return true;
  const unsigned dims = static_cast<unsigned>(x.size());
  nlopt::opt opt(algorithm, dims);
  opt.set_lower_bounds(std::vector<double>(dims, -1.0));
  opt.set_upper_bounds(std::vector<double>(dims, 1.0));
  opt.set_maxeval(evaluations);
  opt.set_xtol_rel(1e-6);
  opt.set_ftol_rel(1e-9);
  if (initial_step > 0.0) opt.set_initial_step(std::vector<double>(dims, initial_step));
  double value = 0.0;
  return detail::run_local_search(opt, /*maximize=*/false, call_objective, &objective, x, value) !=
         detail::LocalSearchEnd::kStopped;
}

}  // namespace

bool QDesignOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!(std::isfinite(gamma) && gamma > 0.0))
    return fail(fmt::format("gamma = {}: expected a finite number > 0 (a robustly stable K0)", gamma));
  if (!(v_max > 0.0)) return fail(fmt::format("v_max = {}: expected > 0", v_max));
  if (threads < 0 || threads > kMaxThreads)
    return fail(fmt::format("threads: expected 0 (every hardware thread) to {}, got {}", kMaxThreads, threads));
  if (!(std::isfinite(rho) && rho > 0.0)) return fail(fmt::format("rho = {}: expected a number > 0", rho));
  if (rho >= 1.0 && !allow_uncertified)
    return fail(
        fmt::format("rho = {}: expected < 1 (a certified K(Q)); a larger loop norm only when asked for an "
                    "uncertified design",
                    rho));
  if (train_payloads.empty()) return fail("train_payloads: expected at least one payload");
  if (test_payloads.empty()) return fail("test_payloads: expected at least one held-out payload");
  for (const auto* list : {&train_payloads, &test_payloads})
    for (double p : *list)
      if (!(std::isfinite(p) && p >= 0.0)) return fail(fmt::format("payload {} kg: expected a number >= 0", p));
  if (train_trajectories.empty() != test_trajectories.empty())
    return fail("trajectories: give both training and test trajectories, or neither (the scenario's own)");
  for (const auto* list : {&train_trajectories, &test_trajectories})
    for (const SinusoidTrajectory& t : *list) {
      std::string why;
      if (!t.IsValid(static_cast<int>(t.q0.size()), &why)) return fail("trajectory: " + why);
    }
  for (const DesignCase& test : cases_of(test_payloads, test_trajectories))
    for (const DesignCase& train : cases_of(train_payloads, train_trajectories))
      if (test.payload == train.payload && (!test.trajectory || same_trajectory(*test.trajectory, *train.trajectory)))
        return fail(fmt::format(
            "test payload {} kg{} is also a training case: held-out cases must be new", test.payload,
            test.trajectory ? fmt::format(" on test trajectory {}", test.trajectory_index + 1) : std::string()));
  if (budget < 1 || budget > 10000000) return fail(fmt::format("budget = {}: expected 1 to 1e7 evaluations", budget));
  if (starts < 1 || starts > budget)
    return fail(fmt::format("starts = {}: expected 1 to the budget ({})", starts, budget));
  if (parameterization.order < 0 || parameterization.order > 20)
    return fail(fmt::format("order = {}: expected 0 to 20", parameterization.order));
  if (parameterization.gain != 0.0 && !(std::isfinite(parameterization.gain) && parameterization.gain > 0.0))
    return fail(fmt::format("gain = {}: expected > 0 (or 0: 2 rho / gamma)", parameterization.gain));
  return simulation.IsValid(error);
}

std::vector<double> warm_start_for(const QDesignSummary& previous, const QDesignOptions& options) {
  if (options.family == DesignFamily::kNetwork) return previous.theta;  // the projection rescales W2 itself
  QParameterization p = options.parameterization;
  p.dof = static_cast<int>(previous.q.system.outputs());
  const double gain = p.gain == 0.0 ? 2.0 * options.rho / options.gamma : p.gain;
  std::vector<double> theta = previous.theta;
  p.scale_gains(theta, previous.scale * previous.gain / gain);
  for (double& t : theta) t = std::clamp(t, -1.0, 1.0);
  return theta;
}

QDesignSummary design_q(const DualYoulaModel& model, const RobotScenario& scenario, const QDesignOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("design: " + error);
  for (const auto* list : {&options.train_payloads, &options.test_payloads})
    for (double p : *list) {
      RobotScenario check = scenario;
      check.payload = p;
      if (!check.IsValid(&error)) throw std::invalid_argument("design: " + error);
    }
  for (const auto* list : {&options.train_trajectories, &options.test_trajectories})
    for (const SinusoidTrajectory& t : *list)
      if (!t.IsValid(scenario.unloaded.dof(), &error)) throw std::invalid_argument("design: trajectory: " + error);
  if (options.compare && !options.compare->IsValid(model, &error))
    throw std::invalid_argument("design: the comparison Q: " + error);
  const auto start = std::chrono::steady_clock::now();
  QParameterization parameterization = options.parameterization;
  parameterization.dof = static_cast<int>(model.inputs());
  if (parameterization.gain == 0.0) parameterization.gain = 2.0 * options.rho / options.gamma;
  if (!parameterization.IsValid(&error)) throw std::invalid_argument("design: " + error);
  const bool network = options.family == DesignFamily::kNetwork;
  const int threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  DesignObjective objective(model, scenario, options, parameterization, arena);
  NetworkFamily family = options.network;
  double filter_norm = 0.0;
  if (network) {
    // Each row's RMS under K0 (J closed with s = 0) over the training cases, then ||F||_inf once.
    family.dof = static_cast<int>(model.inputs());
    const Index ny = model.outputs();
    NetworkParameter zero_net;
    zero_net.filter =
        StateSpace(-Matrix::Identity(1, 1), Matrix::Zero(1, ny), Matrix::Identity(1, 1), Matrix::Zero(1, ny));
    zero_net.layers.push_back({Matrix::Zero(model.inputs(), 1), Vector::Zero(model.inputs()), Activation::kIdentity});
    std::vector<ParameterEnergies> energies;
    std::vector<SimulationVerdict> verdicts;
    objective.simulate_network(zero_net, objective.training_cases(), &verdicts, nullptr, &energies);
    family.row_scale = Vector::Zero(ny);
    for (const ParameterEnergies& e : energies)
      family.row_scale = family.row_scale.cwiseMax((e.input_rows / objective.simulation().duration).cwiseSqrt());
    // Rows far below the largest of their kind carry rounding, not signal.
    for (Index j = 0; j < ny; ++j)
      if (family.row_scale(j) < 1e-12 * family.row_scale.maxCoeff()) family.row_scale(j) = 0.0;
    family.output_gain = 1.0;
    if (!family.IsValid(&error)) throw std::invalid_argument("design: network family: " + error);
    NetworkParameter probe = family.build(std::vector<double>(family.dimension(), 0.0).data());
    filter_norm = network_gain_bound(probe).filter_norm;
    family.output_gain = options.rho / options.gamma / filter_norm;
    objective.set_network(family, filter_norm);
  }
  const int dims = network ? family.dimension() : parameterization.dimension();
  if (!options.warm_start.empty() && static_cast<int>(options.warm_start.size()) != dims)
    throw std::invalid_argument(
        fmt::format("design: warm_start has {} numbers; the parameterization has {}", options.warm_start.size(), dims));

  // Q = 0: gains 0, poles in the middle of their range; a network's hidden weights from the seed's
  // first stream (in [-0.5, 0.5]: with them zero, no single coordinate would move s) and its output
  // weights 0.
  std::vector<double> zero(static_cast<std::size_t>(dims), 0.0);
  if (network) {
    RandomStream stream(options.seed, 0, kStartStream);
    const Index hidden_weights = static_cast<Index>(family.hidden) * family.rows_used();
    for (Index k = 0; k < hidden_weights; ++k) zero[static_cast<std::size_t>(k)] = stream.uniform() - 0.5;
  }
  bool complete = true;
  if (options.method == DesignMethod::kMultistart) {
    for (int s = 0; s < options.starts && complete; ++s) {
      std::vector<double> x = zero;
      if (s == 1 && !options.warm_start.empty()) {
        x = options.warm_start;
      } else if (s > 0) {
        RandomStream stream(options.seed, static_cast<std::uint64_t>(s), kStartStream);
        for (double& v : x) v = 2.0 * stream.uniform() - 1.0;
      }
      const int share = options.budget / options.starts + (s < options.budget % options.starts ? 1 : 0);
      complete = run_search(nlopt::LN_BOBYQA, objective, x, share, 0.25);
    }
  } else {
    nlopt::srand(options.seed);
    complete = run_search(nlopt::GN_CRS2_LM, objective, zero, options.budget / 2, 0.0);
    if (complete)
      complete = run_search(nlopt::LN_BOBYQA, objective, objective.best_theta(),
                            options.budget - objective.evaluations(), 0.1);
  }
  if (objective.replay_mismatch() > 0)
    throw std::invalid_argument(
        fmt::format("design: the recorded evaluations do not replay: evaluation {} asks for another point than the one "
                    "recorded (a checkpoint of another design or build)",
                    objective.replay_mismatch()));
  if (options.cancel && options.cancel->load()) complete = false;

  QDesignSummary summary;
  summary.complete = complete;
  summary.theta = objective.best_theta();
  if (network) {
    const ProjectedNetwork best = objective.network_of(summary.theta.data());
    summary.q = zero_parameter(model);
    summary.network = best.q;
    summary.network_bound = best.bound;
    summary.gain = family.output_gain;
    summary.scale = best.scale;
    summary.q_norm = best.bound.gain;
    summary.loop_norm = best.loop_norm;
  } else {
    const ProjectedParameter best =
        project_onto_certified_set(parameterization.build(summary.theta.data()), options.gamma, options.rho);
    summary.q = best.q;
    summary.gain = parameterization.gain;
    summary.scale = best.scale;
    summary.q_norm = best.q_norm;
    summary.loop_norm = best.loop_norm;
  }
  summary.gamma = options.gamma;
  summary.rho = options.rho;
  summary.certified = summary.loop_norm < 1.0;
  summary.train_objective = objective.evaluations() > 0 ? objective.best() : 1.0;
  summary.max_candidate_loop_norm = objective.max_loop_norm();
  summary.evaluations = objective.evaluations();
  summary.dimension = dims;

  // The held-out cases: K0, the design, the comparison.
  const SimulationOptions& sim = objective.simulation();
  const bool continuous = sim.continuous_controller;
  const std::vector<DesignCase> test = cases_of(options.test_payloads, options.test_trajectories);
  std::vector<SimulationVerdict> v0, vd, vc;
  const std::vector<double> e0 =
      objective.simulate_all(implemented_controller(model, zero_parameter(model), continuous, sim.ts), test, &v0);
  std::vector<double> speeds;
  const std::vector<double> ed =
      network
          ? objective.simulate_network(*summary.network, test, &vd, &speeds)
          : objective.simulate_all(implemented_controller(model, summary.q, continuous, sim.ts), test, &vd, &speeds);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> ec(test.size(), nan);
  vc.assign(test.size(), SimulationVerdict::kStable);
  if (options.compare)
    ec = objective.simulate_all(implemented_controller(model, *options.compare, continuous, sim.ts), test, &vc);
  const double count = static_cast<double>(test.size());
  summary.test_error_compare = options.compare ? 0.0 : nan;
  for (std::size_t i = 0; i < test.size(); ++i) {
    summary.test.push_back(
        {test[i].payload, test[i].trajectory_index, e0[i], ed[i], ec[i], speeds[i], v0[i], vd[i], vc[i]});
    summary.test_max_speed = std::max(summary.test_max_speed, speeds[i]);
    if (speeds[i] > options.v_max) ++summary.test_above_v_max;
    summary.test_error_q0 += e0[i] / count;
    summary.test_error_design += ed[i] / count;
    if (vd[i] != SimulationVerdict::kStable) ++summary.test_unstable;
    if (options.compare) summary.test_error_compare += ec[i] / count;
  }
  summary.improvement = 1.0 - summary.test_error_design / summary.test_error_q0;
  summary.compare_improvement = options.compare ? 1.0 - summary.test_error_compare / summary.test_error_q0 : nan;
  summary.compare_loop_norm = options.compare ? options.gamma * parameter_norm(*options.compare) : nan;
  summary.threads = threads;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

bool QDesignSweepOptions::IsValid(std::string* error) const {
  if (rho.empty()) {
    if (error) *error = "rho: at least one loop norm is needed";
    return false;
  }
  QDesignOptions one = design;
  for (double r : rho) {
    one.rho = r;
    if (!one.IsValid(error)) return false;
  }
  return true;
}

QDesignSweepSummary design_q_sweep(const DualYoulaModel& model, const RobotScenario& scenario,
                                   const QDesignSweepOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("QDesignSweepOptions: " + error);
  QDesignSweepSummary sweep;
  QDesignOptions o = options.design;
  for (std::size_t k = 0; k < options.rho.size(); ++k) {
    o.rho = options.rho[k];
    if (options.progress)
      o.progress = [&options, k](int done, int budget, double best) { options.progress(k, done, budget, best); };
    o.warm_start = k > 0 && options.rho[k] >= options.rho[k - 1] ? warm_start_for(sweep.designs.back(), o)
                                                                 : options.design.warm_start;
    if (options.on_evaluation)
      o.on_evaluation = [&options, k](int evaluation, const RecordedEvaluation& e) {
        options.on_evaluation(k, evaluation, e);
      };
    if (options.replay) o.replay = k < options.replay->size() ? &(*options.replay)[k] : nullptr;
    sweep.designs.push_back(design_q(model, scenario, o));
    if (!sweep.designs.back().complete) {
      sweep.complete = false;
      break;
    }
  }
  for (std::size_t k = 0; k < sweep.designs.size(); ++k) {
    const QDesignSummary& d = sweep.designs[k];
    if (d.certified && (!sweep.chosen || d.train_objective < sweep.designs[*sweep.chosen].train_objective))
      sweep.chosen = k;
  }
  return sweep;
}

}  // namespace dyra
