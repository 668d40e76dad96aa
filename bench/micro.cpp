// Google Benchmark micro-benchmarks of dyra's kernels over state dimensions 4..48.
//   build/bench/dyra_micro [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <random>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/hinf.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/sampling.hpp"
#include "random_systems.hpp"

namespace {

using namespace dyra;

// A fixed random stable system with `n` states, 2 inputs, 4 outputs.
StateSpace system_of_size(Index n) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(n) * 7919);
  return oracle::random_stable_system(rng, n, 2, 4, false);
}

void states_4_to_48(benchmark::internal::Benchmark* b) {
  for (int n : {4, 8, 12, 16, 24, 32, 48}) b->Arg(n);
}

void BM_HinfNorm(benchmark::State& state) {
  const StateSpace sys = system_of_size(state.range(0));
  HinfSolver solver;
  for (auto _ : state) benchmark::DoNotOptimize(solver.norm(sys).value);
}
BENCHMARK(BM_HinfNorm)->Apply(states_4_to_48);

void BM_Exceeds(benchmark::State& state) {
  const StateSpace sys = system_of_size(state.range(0));
  HinfSolver solver;
  const double gamma = 1.01 * solver.norm(sys).value;
  for (auto _ : state) benchmark::DoNotOptimize(solver.exceeds(sys, gamma));
}
BENCHMARK(BM_Exceeds)->Apply(states_4_to_48);

// The Monte Carlo certificate: one square-reduced Hamiltonian eigenvalue test, certified case.
void BM_Certificate(benchmark::State& state) {
  const StateSpace sys = system_of_size(state.range(0));
  HinfSolver solver;
  // A level clear of the band near the axis the certificate refuses by design: at 1.01 ||G|| the
  // lightly damped peaks of the 12- and 48-state systems lie inside it.
  const double gamma = 1.2 * solver.norm(sys).value;
  bool ok = false;
  for (auto _ : state) benchmark::DoNotOptimize(ok = solver.certify_below(sys, gamma));
  if (!ok) state.SkipWithError("certificate unexpectedly failed");
}
BENCHMARK(BM_Certificate)->Apply(states_4_to_48);

// The general (unstructured) Hamiltonian eigenvalue test the certificate replaces.
void BM_GeneralHamiltonianEigenvalues(benchmark::State& state) {
  const StateSpace sys = system_of_size(state.range(0));
  const Index n = sys.states();
  Matrix h(2 * n, 2 * n);
  const double gamma = 1.01 * hinf_norm(sys).value;
  h << sys.A, sys.B * sys.B.transpose() / gamma, -sys.C.transpose() * sys.C / gamma, -sys.A.transpose();
  Eigen::EigenSolver<Matrix> solver(2 * n);
  for (auto _ : state) {
    solver.compute(h, false);
    benchmark::DoNotOptimize(solver.eigenvalues().data());
  }
}
BENCHMARK(BM_GeneralHamiltonianEigenvalues)->Apply(states_4_to_48);

void BM_Sampler(benchmark::State& state) {
  const UncertaintyStructure s{{{"X", state.range(0), state.range(1)}}};
  const DeltaSampler sampler(s, 1);
  SamplerWorkspace ws;
  Matrix delta(s.rows(), s.cols());
  std::uint64_t i = 0;
  for (auto _ : state) {
    sampler.sample_unit(i++, ws, delta);
    benchmark::DoNotOptimize(delta.data());
  }
}
BENCHMARK(BM_Sampler)->Args({2, 2})->Args({2, 3})->Args({3, 4})->Args({6, 6})->Args({12, 12});

// S(Delta) assembly for n joints (4n states): dof 1, 2, 3, 4, 6, 8, 12 give 4..48 states.
void BM_Assembly(benchmark::State& state) {
  const int dof = static_cast<int>(state.range(0));
  PlantOptions o;
  o.dof = dof;
  const PdGains g{Vector::Constant(dof, 1000.0), Vector::Constant(dof, 63.3), Vector::Zero(dof)};
  const DualYoulaModel model(make_manipulator_plant(o), make_pd(g));
  const DeltaSampler sampler(model.uncertainty(), 1);
  SamplerWorkspace sw;
  Matrix delta(model.uncertainty().rows(), model.uncertainty().cols());
  sampler.sample(0, {0.3, 10.0}, sw, delta);
  DualYoulaWorkspace ws(model);
  for (auto _ : state) {
    assemble_dual_youla(model, delta, ws);
    benchmark::DoNotOptimize(ws.system.A.data());
  }
  state.counters["states"] = static_cast<double>(model.states());
}
BENCHMARK(BM_Assembly)->Arg(1)->Arg(2)->Arg(3)->Arg(4)->Arg(6)->Arg(8)->Arg(12);

// One certified-engine sample of the elbow (AID) once the running maximum is known.
void BM_ElbowSample(benchmark::State& state) {
  PlantOptions o;
  const PdGains g{Vector::Constant(2, 1000.0), Vector::Constant(2, 63.3), Vector::Zero(2)};
  const DualYoulaModel model(make_manipulator_plant(o), make_pd(g));
  const DeltaSampler sampler(model.uncertainty(), 1);
  SampleWorkspace ws(model, {});
  const UncertaintyBounds bounds{0.2523, 9.092};
  const double gamma = 0.0055;
  std::uint64_t i = 0;
  for (auto _ : state) {
    sampler.sample(i++, bounds, ws.sampler, ws.delta);
    check_sample(model, ws.delta, ws);
    benchmark::DoNotOptimize(ws.hinf.certify_below(ws.dual_youla.system, gamma * (1 - 1e-6)));
  }
}
BENCHMARK(BM_ElbowSample);

}  // namespace

BENCHMARK_MAIN();
