// The network Q: its gain bound holds against random and optimized adversarial inputs (and the
// optimizer finds the bound of a linear network nearly exactly, so it can find a violation); a file
// whose weights exceed its recorded bound is refused; a linear Q through the network path is the
// continuous K(Q); under PFL (S = 0) a network of any gain keeps the loop stable; reruns are identical.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dyra/core/hinf.hpp"
#include "dyra/core/integrator.hpp"
#include "dyra/core/network_family.hpp"
#include "dyra/core/network_parameter.hpp"
#include "dyra/core/simulation.hpp"
#include "dyra/core/youla_controller.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/network_file.hpp"
#include "dyra/robot/inner_loop.hpp"
#include "dyra/robot/robot_plant.hpp"
#include "elbow_fixture.hpp"
#include "sanitizers.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

// A random network of the elbow's size (10 inputs, 2 outputs): a filter bank of `filters` stable
// modes and hidden tanh layers of width 8 with biases (N(0) != 0, so the offset is exercised).
NetworkParameter random_network(unsigned seed, int filters = 6) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  auto random = [&](Index r, Index c) {
    Matrix m(r, c);
    for (Index i = 0; i < r; ++i)
      for (Index j = 0; j < c; ++j) m(i, j) = g(rng);
    return m;
  };
  NetworkParameter q;
  Matrix a = random(filters, filters);
  // Shift the spectrum left of -1.
  EigenvalueSolver eig(filters);
  eig.compute(a);
  a -= (eig.eigenvalues().real().maxCoeff() + 1.0 + std::abs(g(rng))) * Matrix::Identity(filters, filters);
  q.filter = StateSpace(a, random(filters, 10), random(4, filters), Matrix::Zero(4, 10));
  Vector b1(8), b2(8);
  for (Index i = 0; i < 8; ++i) b1(i) = g(rng), b2(i) = g(rng);
  q.layers.push_back({random(8, 4), b1, Activation::kTanh});
  q.layers.push_back({random(8, 8) / 3.0, b2, Activation::kRelu});
  q.layers.push_back({random(2, 8), Vector::Zero(2), Activation::kIdentity});
  return q;
}

// sqrt(int ||s||^2 / int ||r||^2) over [0, T] for the input r(t) = sum_k v_k sin(w_k t + p_k) with
// the operator started at rest, integrated with tight tolerances.
struct Tone {
  Vector v;
  double w = 1.0, p = 0.0;
};
double measured_gain(NetworkOperator& q, const std::vector<Tone>& tones, double T) {
  const Index nf = q.states(), ni = q.inputs(), no = q.outputs();
  BogackiShampine stepper(nf + 2);
  Vector z = Vector::Zero(nf + 2), r(ni), s(no);
  IntegratorOptions o;
  o.relative_tolerance = 1e-7;  // the ratios are compared at the 1e-2 level
  o.absolute_tolerance = 1e-9;
  IntegratorStatistics stats;
  auto rhs = [&](double t, const Vector& y, Vector& dy) {
    r.setZero();
    for (const Tone& k : tones) r += k.v * std::sin(k.w * t + k.p);
    q.derivative(y.head(nf), r, dy.head(nf));
    q.output(y.head(nf), s);
    dy(nf) = r.squaredNorm();
    dy(nf + 1) = s.squaredNorm();
  };
  double h = 1e-3;
  EXPECT_EQ(stepper.integrate(rhs, 0.0, T, z, h, o, stats), IntegrationStatus::kOk);
  return std::sqrt(z(nf + 1) / z(nf));
}

Vector unit(std::mt19937_64& rng, Index n) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vector v(n);
  for (Index i = 0; i < n; ++i) v(i) = g(rng);
  return v / v.norm();
}

// The largest ratio a short search finds: a log-spaced frequency scan (three random directions and
// amplitudes each, short runs), then coordinate ascent from the best tone on its log frequency, log
// amplitude and each entry of its direction, with shrinking steps, over the full horizon T.
double adversarial_gain(NetworkOperator& q, unsigned seed, double T, int scan) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Tone best_tone;
  double best = 0.0;
  for (int k = 0; k < scan; ++k)
    for (int d = 0; d < 2; ++d) {
      Tone t{std::pow(10.0, 3.0 * u(rng) - 1.0) * unit(rng, q.inputs()), std::pow(10.0, -1.5 + 3.5 * k / (scan - 1.0)),
             0.0};
      const double v = measured_gain(q, {t}, std::min(T, 10.0));
      if (v > best) best = v, best_tone = t;
    }
  best = measured_gain(q, {best_tone}, T);
  double step = 0.1;
  for (int round = 0; round < 5; ++round, step *= 0.5)
    for (Index c = 0; c < 2 + q.inputs(); ++c)
      for (double sign : {-1.0, 1.0}) {
        Tone t = best_tone;
        if (c == 0) t.w *= std::pow(10.0, sign * step);
        if (c == 1) t.v *= std::pow(10.0, sign * 3.0 * step);
        if (c >= 2) {
          const double a = t.v.norm();
          t.v(c - 2) += sign * 3.0 * step * a;
          t.v *= a / t.v.norm();
        }
        const double v = measured_gain(q, {t}, T);
        if (v > best) best = v, best_tone = t;
      }
  return best;
}

TEST(NetworkGainBound, HoldsOnRandomInputs) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const NetworkParameter net = random_network(seed);
    const NetworkGainBound bound = network_gain_bound(net);
    NetworkOperator q(net);
    std::mt19937_64 rng(seed + 100);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double worst = 0.0;
    for (int k = 0; k < sanitizer_scaled(20); ++k) {
      std::vector<Tone> tones;
      for (int j = 0; j < 3; ++j)
        tones.push_back(
            {std::pow(10.0, 2.0 * u(rng) - 1.0) * unit(rng, 10), std::pow(10.0, 3.0 * u(rng) - 1.5), 6.3 * u(rng)});
      worst = std::max(worst, measured_gain(q, tones, 10.0));
    }
    EXPECT_LE(worst, bound.gain) << seed;
    EXPECT_GT(worst, 0.0);
    RecordProperty(fmt::format("seed{}", seed), fmt::format("random {:.4g} <= bound {:.4g}", worst, bound.gain));
  }
}

TEST(NetworkGainBound, HoldsOnOptimizedAdversarialInputs) {
  for (unsigned seed : {4u}) {
    const NetworkParameter net = random_network(seed);
    const NetworkGainBound bound = network_gain_bound(net);
    NetworkOperator q(net);
    // Under the sanitizers (10-20x slower) a coarser scan; the ascent refines the frequency.
    const double found = adversarial_gain(q, seed, 10.0, sanitizer_scaled(40, 2));
    EXPECT_LE(found, bound.gain) << seed;
    RecordProperty(fmt::format("seed{}", seed), fmt::format("adversarial {:.4g} <= bound {:.4g}", found, bound.gain));
  }
}

// For a linear network with one output channel the bound is exact (||W F||_inf = ||W|| ||F||_inf when F
// has one output): the search must come within 3 % (the start from rest costs about 1 % over 30 s), which shows it
// would find a bound that is too low.
TEST(NetworkGainBound, TheAdversaryReachesTheBoundOfALinearNetwork) {
  NetworkParameter net;
  Matrix a(2, 2);
  a << 0.0, 1.0, -25.0, -3.0;  // a mode at 5 rad/s, damping 0.3
  Matrix b = Matrix::Zero(2, 10);
  b(1, 0) = 25.0;
  b(1, 3) = 10.0;
  net.filter = StateSpace(a, b, (Matrix(1, 2) << 1.0, 0.0).finished(), Matrix::Zero(1, 10));
  net.layers.push_back({(Matrix(2, 1) << 3.0, -4.0).finished(), Vector::Zero(2), Activation::kIdentity});
  const NetworkGainBound bound = network_gain_bound(net);
  NetworkOperator q(net);
  const double found = adversarial_gain(q, 7u, 30.0, 40);
  RecordProperty("linear", fmt::format("adversarial {:.6g} of the bound {:.6g}", found, bound.gain));
  EXPECT_LE(found, bound.gain);
  EXPECT_GE(found, 0.97 * bound.gain) << "the adversary found " << found << " of " << bound.gain;
  EXPECT_NEAR(bound.lipschitz, 5.0, 1e-9);
}

TEST(NetworkGainBound, SpectralNormBoundIsAboveTheNormAndTight) {
  std::mt19937_64 rng(11);
  for (int k = 0; k < 50; ++k) {
    const Matrix w = Matrix::Random(1 + k % 7, 1 + k % 5);
    const double sigma = Eigen::JacobiSVD<Matrix>(w).singularValues()(0);
    const double bound = spectral_norm_bound(w);
    EXPECT_GE(bound, sigma);
    EXPECT_LE(bound, sigma * (1.0 + 1e-12));
  }
  EXPECT_EQ(spectral_norm_bound(Matrix::Zero(3, 2)), std::nextafter(0.0, 1.0));
}

TEST(NetworkParameter, RefusesAnUnstableOrProperFilterAndSizesThatDoNotChain) {
  std::string error;
  NetworkParameter net = random_network(9);
  EXPECT_TRUE(net.IsValid(&error)) << error;
  NetworkParameter unstable = net;
  unstable.filter.A(0, 0) += 100.0;
  EXPECT_FALSE(unstable.IsValid(&error));
  EXPECT_NE(error.find("not stable"), std::string::npos) << error;
  NetworkParameter proper = net;
  proper.filter.D(0, 0) = 1.0;
  EXPECT_FALSE(proper.IsValid(&error));
  EXPECT_NE(error.find("strictly proper"), std::string::npos) << error;
  NetworkParameter sizes = net;
  sizes.layers[1].W = Matrix::Zero(8, 7);
  EXPECT_FALSE(sizes.IsValid(&error));
  EXPECT_NE(error.find("layer 2"), std::string::npos) << error;
  EXPECT_THROW(network_gain_bound(sizes), std::invalid_argument);
}

// The file round-trips bit for bit; weights edited past the recorded bound are refused.
TEST(NetworkFile, RoundTripsAndRefusesWeightsPastTheRecordedBound) {
  const DualYoulaModel model = testing::elbow_model();
  const NetworkParameter net = random_network(12);
  const NetworkGainBound bound = network_gain_bound(net);
  const std::string text = network_file_text(net, bound.gain, 2, "a test network");
  const NetworkFile f = parse_network_file(text, "net.toml", model);
  EXPECT_EQ(f.recorded_bound, bound.gain);
  EXPECT_EQ(f.bound.gain, bound.gain);
  ASSERT_EQ(f.q.layers.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_TRUE(testing::MatrixNear(f.q.layers[k].W, net.layers[k].W, 0.0));
    EXPECT_EQ(f.q.layers[k].activation, net.layers[k].activation);
  }
  EXPECT_TRUE(testing::MatrixNear(f.q.filter.A, net.filter.A, 0.0));

  NetworkParameter edited = net;
  edited.layers[2].W *= 1.01;
  try {
    parse_network_file(network_file_text(edited, bound.gain, 2, ""), "edited.toml", model);
    ADD_FAILURE() << "edited weights were accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("exceed the recorded bound"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("edited.toml"), std::string::npos) << e.what();
  }
  // A larger recorded bound is a true bound still.
  EXPECT_NO_THROW(parse_network_file(network_file_text(net, 2.0 * bound.gain, 2, ""), "loose.toml", model));
  for (const auto& [bad, what] : std::vector<std::pair<std::string, std::string>>{
           {"[network]\ngain_bound = 1\n", "network.filter.A"},
           {text.substr(0, text.find("gain_bound")) + text.substr(text.find('\n', text.find("gain_bound")) + 1),
            "network.gain_bound"},
           {text + "\n[network.layer5]\nW = [[1.0, 2.0]]\n", "network.layer5.W"},
           {text.substr(0, text.find("activation = \"tanh\"")) + "activation = \"sigmoid\"" +
                text.substr(text.find("activation = \"tanh\"") + 19),
            "tanh"}}) {
    try {
      parse_network_file(bad, "bad.toml", model);
      ADD_FAILURE() << "accepted:\n" << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
}

// The design family: rows without signal are left out, each used row is scaled by 1 / sigma_j, and
// the projection lands every point on gamma_Q gamma <= rho (at rho when it scales).
TEST(NetworkFamily, BuildsScaledFiltersAndProjectsOntoTheCertifiedSet) {
  NetworkFamily f;
  f.dof = 2;
  f.hidden = 3;
  f.row_scale = (Vector(10) << 0.01, 0.02, 0.1, 0.2, 1.0, 0.5, 0.0, 0.0, 4.0, 0.0).finished();
  f.output_gain = 7.0;
  std::string error;
  ASSERT_TRUE(f.IsValid(&error)) << error;
  EXPECT_EQ(f.rows_used(), 7);
  EXPECT_EQ(f.dimension(), 3 * 7 + 3 + 2 * 3);
  const StateSpace F = f.filter();
  EXPECT_EQ(F.B(0, 0), f.filter_pole / 0.01);
  EXPECT_EQ(F.B(6, 8), f.filter_pole / 4.0);
  EXPECT_EQ(F.B.col(6).norm(), 0.0);
  f.feedback_only = true;
  EXPECT_EQ(f.rows_used(), 4);
  f.feedback_only = false;
  const double filter_norm = network_gain_bound(f.build(std::vector<double>(f.dimension(), 0.5).data())).filter_norm;
  EXPECT_NEAR(filter_norm, 100.0, 1e-6);  // the DC gain of the row with the smallest sigma
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    std::vector<double> theta(static_cast<std::size_t>(f.dimension()));
    for (double& t : theta) t = u(rng);
    const ProjectedNetwork p = project_onto_certified_set(f.build(theta.data()), filter_norm, 0.01, 0.9);
    EXPECT_LE(p.loop_norm, 0.9);
    EXPECT_LE(network_gain_bound(p.q).gain * 0.01, 0.9 * (1 + 1e-9));
    if (p.scale < 1.0) EXPECT_NEAR(p.loop_norm, 0.9, 1e-9);
  }
  f.row_scale.setZero();
  EXPECT_FALSE(f.IsValid(&error));
}

using testing::ElbowLoop;

// Tight integrator tolerances: the two paths assemble the same right-hand side in a different order,
// so their adaptive steps differ by rounding, and the runs agree to the integration error.
TEST(NetworkQ, ALinearQThroughTheNetworkPathIsTheContinuousKOfQ) {
  ElbowLoop loop;
  loop.options.duration = 1.0;
  loop.options.integrator.relative_tolerance = 1e-13;
  loop.options.integrator.absolute_tolerance = 1e-15;
  YoulaParameter q;
  q.system.A = (Matrix(2, 2) << -20.0, 0.0, 3.0, -35.0).finished();
  q.system.B = Matrix::Zero(2, 10);
  q.system.B.leftCols(4) = (Matrix(2, 4) << 60.0, -10.0, 2.0, 0.5, 15.0, 40.0, -1.0, 3.0).finished();
  q.system.C = (Matrix(2, 2) << 1.0, 0.5, -0.3, 1.0).finished();
  q.system.D = Matrix::Zero(2, 10);
  const NetworkParameter net = network_from_linear(q.system);
  NetworkOperator op(net);
  const SimulationSummary a = loop.continuous_q(op);
  SimulationOptions o = loop.options;
  o.continuous_controller = true;
  const SimulationSummary b = simulate_robot(loop.scenario, augmented_controller(loop.model, q), o, loop.ws);
  ASSERT_TRUE(a.stable() && b.stable()) << a.reason << b.reason;
  ASSERT_EQ(a.series.rows(), b.series.rows());
  EXPECT_TRUE(testing::RelativeNear(a.error_l2, b.error_l2, 1e-12)) << a.error_l2 << " vs " << b.error_l2;
  const double scale = b.series.cwiseAbs().maxCoeff();
  EXPECT_LE((a.series - b.series).cwiseAbs().maxCoeff(), 1e-12 * scale);
  EXPECT_NEAR(network_gain_bound(net).gain / parameter_norm(q), 1.0, 3.0);  // ||C|| ||(A, B, I)|| >= ||Q||
}

// PFL: the inner loop is exact, S = 0, r does not depend on s, so any stable Q keeps the loop stable
// (Theorem 2): a network whose bound is 20 times the AID loop's certified limit (175).
TEST(NetworkQ, UnderPflANetworkOfAnyGainKeepsTheLoopStable) {
  ElbowLoop loop;
  loop.scenario.estimate = Estimate{};
  loop.scenario.estimate.loop = InnerLoop::kPFL;
  NetworkParameter net = random_network(21);
  const double gain = network_gain_bound(net).gain;
  net.layers.back().W *= 3500.0 / gain;
  NetworkOperator op(net);
  ParameterEnergies e;
  const SimulationSummary s = loop.continuous_q(op, &e);
  EXPECT_TRUE(s.stable()) << s.reason;
  EXPECT_GT(e.output, 0.0);
  RecordProperty("pfl", fmt::format("gamma_Q {:.4g}: error_l2 {:.4g}, int |s|^2 {:.4g}", network_gain_bound(net).gain,
                                    s.error_l2, e.output));
}

TEST(NetworkQ, RerunsAreIdenticalAndTheMeasuredGainIsBelowTheBound) {
  ElbowLoop loop;
  NetworkParameter net = random_network(22);
  net.layers.back().W *= 10.0 / network_gain_bound(net).gain;
  const double bound = network_gain_bound(net).gain;
  NetworkOperator op(net);
  ParameterEnergies e1, e2;
  const SimulationSummary a = loop.continuous_q(op, &e1);
  const SimulationSummary b = loop.continuous_q(op, &e2);
  ASSERT_TRUE(a.stable()) << a.reason;
  EXPECT_TRUE(testing::MatrixNear(a.series, b.series, 0.0));
  EXPECT_EQ(e1.output, e2.output);
  EXPECT_LE(std::sqrt(e1.output / e1.input), bound);
  EXPECT_GT(e1.input, 0.0);
}

}  // namespace
}  // namespace dyra
