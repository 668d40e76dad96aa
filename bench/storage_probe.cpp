// Probe for a batched certificate: can one quadratic storage function X prove ||S(Delta)||_inf < gamma
// for many samples, each by a Cholesky factorization of the bounded-real LMI
//
//   M(X) = [A'X + XA + C'C, XB + C'D; B'X + D'C, D'D - gamma^2 I] < 0
//
// instead of a Hamiltonian eigenvalue problem? (For stable A, x = (jwI - A)^-1 B u in [x; u]' M [x; u]
// gives |G(jw) u|^2 < gamma^2 |u|^2, so the test is exact in the sense the engine needs: a failure
// only means "inconclusive".) Two candidate storages, measured on the first N samples of a config:
//   robust:  gamma_f^2 X_T, X_T the Riccati storage of the scaled small-gain channel at
//            gamma_f = 1.01 gamma_upper, which certifies every Delta at gamma_f by the S-procedure;
//   own:     sample k's own Riccati storage at gamma_hat (with C'C + 1e-3 ||C'C|| I, so that M is
//            strictly negative for sample k), tried on the next `--reuse` samples.
// Prints, for each, the share of samples certified at multiples of gamma_hat (the samples' largest
// norm): a storage worth a batched engine must certify most samples at gamma_hat.
//   build/bench/storage_probe --config configs/elbow_aid.toml [--samples N] [--reuse R]

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "dyra/core/sample.hpp"
#include "dyra/core/sampling.hpp"
#include "dyra/io/config.hpp"
#include "dyra/search/certify.hpp"

namespace {
using dyra::Index;
using dyra::Matrix;
using dyra::StateSpace;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// The stabilizing solution of A'X + XA + C'C + eps I + (XB + C'D) R^-1 (B'X + D'C) = 0,
// R = gamma^2 I - D'D, from the stable eigenvectors of its Hamiltonian (a probe, not a hot path).
bool riccati_storage(const StateSpace& s, double gamma, double regularization, Matrix& x) {
  const Index n = s.states(), m = s.inputs(), p = s.outputs();
  const Matrix r_inv = (gamma * gamma * Matrix::Identity(m, m) - s.D.transpose() * s.D).inverse();
  const Matrix f = s.A + s.B * r_inv * s.D.transpose() * s.C;
  Matrix q = s.C.transpose() * (Matrix::Identity(p, p) + s.D * r_inv * s.D.transpose()) * s.C;
  q.diagonal().array() += regularization * q.norm();
  Matrix h(2 * n, 2 * n);
  h << f, s.B * r_inv * s.B.transpose(), -q, -f.transpose();
  const Eigen::ComplexEigenSolver<Matrix> eigen(h);
  if (eigen.info() != Eigen::Success) return false;
  Eigen::MatrixXcd stable(2 * n, n);
  Index count = 0;
  for (Index i = 0; i < 2 * n; ++i)
    if (eigen.eigenvalues()(i).real() < 0.0 && count++ < n) stable.col(count - 1) = eigen.eigenvectors().col(i);
  if (count != n) return false;
  x = (stable.bottomRows(n) * stable.topRows(n).inverse()).real();
  x = (0.5 * (x + x.transpose())).eval();
  return x.allFinite();
}

// Whether the LMI above holds for a stable s, with room for every rounding error: the products carry
// at most k eps |.||.| each, and a Cholesky that completes on -M - tau I proves -M - tau I + E > 0
// with ||E|| <= (k + 1) k eps trace(-M) (Demmel), so tau covers both.
bool lmi_certifies(const StateSpace& s, const Matrix& x, double gamma) {
  const Index n = s.states(), m = s.inputs(), k = n + m;
  Matrix lmi(k, k);
  lmi.topLeftCorner(n, n) = s.A.transpose() * x + x * s.A + s.C.transpose() * s.C;
  lmi.topRightCorner(n, m) = x * s.B + s.C.transpose() * s.D;
  lmi.bottomLeftCorner(m, n) = lmi.topRightCorner(n, m).transpose();
  lmi.bottomRightCorner(m, m) = s.D.transpose() * s.D;
  lmi.bottomRightCorner(m, m).diagonal().array() -= gamma * gamma;
  const double products = 2.0 * n * s.A.norm() * x.norm() + s.outputs() * s.C.squaredNorm() +
                          2.0 * n * x.norm() * s.B.norm() + 2.0 * s.outputs() * s.C.norm() * s.D.norm() +
                          s.outputs() * s.D.squaredNorm() + gamma * gamma;
  const double tau = 4.0 * kEps * (products + (k + 1.0) * k * (-lmi.trace()));
  Matrix negated = -lmi;
  negated.diagonal().array() -= tau;
  return Eigen::LLT<Matrix>(negated).info() == Eigen::Success;
}
}  // namespace

int main(int argc, char** argv) {
  std::string config_path;
  int samples = 2000, reuse = 200;
  bool unknown = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--config") && i + 1 < argc)
      config_path = argv[++i];
    else if (!std::strcmp(argv[i], "--samples") && i + 1 < argc)
      samples = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--reuse") && i + 1 < argc)
      reuse = std::atoi(argv[++i]);
    else
      unknown = true;
  }
  if (unknown || config_path.empty() || samples < 2 || reuse < 1) {
    std::fprintf(stderr, "usage: storage_probe --config FILE [--samples N >= 2] [--reuse R >= 1]\n");
    return 2;
  }
  const dyra::Config config = dyra::load_config(config_path);
  const dyra::DualYoulaModel model = config.make_model();
  const dyra::DeltaSampler sampler(model.uncertainty(), config.monte_carlo.seed);
  dyra::SampleWorkspace ws(model, config.monte_carlo.hinf);
  std::vector<StateSpace> systems;
  std::vector<double> norms;
  double gamma_hat = 0.0;
  for (int i = 0; i < samples; ++i) {
    sampler.sample(i, config.bounds, ws.sampler, ws.delta);
    const dyra::SampleEvaluation e = dyra::evaluate_sample(model, ws.delta, ws);
    if (!e.stable || e.settled) continue;  // S(0) = 0 and unstable samples say nothing about storages
    systems.push_back(ws.dual_youla.system);
    norms.push_back(e.hinf.value);
    gamma_hat = std::max(gamma_hat, e.hinf.value);
  }
  const std::size_t count = systems.size();
  fmt::print("{}: {} stable samples of {}, gamma_hat = {:.6g}, {} states\n", config_path, count, samples, gamma_hat,
             count ? systems[0].states() : 0);
  const std::vector<double> levels = {1.0, 1.2, 1.5, 2.0};

  const dyra::CertifySummary upper = dyra::certify_upper_bound(model, config.bounds);
  if (upper.status == dyra::CertifyStatus::kCertified) {
    const double gamma_f = 1.01 * upper.gamma_upper;
    const StateSpace channel = dyra::scaled_channel(model, config.bounds, gamma_f, upper.scalings);
    Matrix x;
    if (riccati_storage(channel, 1.0, 1e-6, x)) {
      x *= gamma_f * gamma_f;  // r scaled by 1/gamma_f: the storage for S(Delta) at gamma_f
      fmt::print("robust storage (gamma_upper = {:.6g} = {:.3f} gamma_hat):", upper.gamma_upper,
                 upper.gamma_upper / gamma_hat);
      for (double level : levels) {
        std::size_t pass = 0;
        for (const StateSpace& s : systems) pass += lmi_certifies(s, x, level * gamma_hat);
        fmt::print("  {:.1f} gamma_hat {:.1f} %", level, 100.0 * pass / count);
      }
      std::size_t pass = 0;
      for (const StateSpace& s : systems) pass += lmi_certifies(s, x, gamma_f);
      fmt::print("  1.01 gamma_upper {:.1f} %\n", 100.0 * pass / count);
    } else {
      fmt::print("robust storage: no stabilizing Riccati solution at 1.01 gamma_upper\n");
    }
  } else {
    fmt::print("robust storage: none (the scaled small-gain test has no certificate: gamma_upper = inf)\n");
  }

  std::vector<std::size_t> pass(levels.size(), 0);
  std::size_t tried = 0, own_pass = 0, sources = 0;
  Matrix x;
  for (std::size_t k = 0; k + 1 < count; k += static_cast<std::size_t>(reuse) + 1) {
    if (!riccati_storage(systems[k], gamma_hat, 1e-3, x)) continue;
    ++sources;
    own_pass += lmi_certifies(systems[k], x, gamma_hat);
    for (std::size_t j = k + 1; j < std::min(count, k + 1 + reuse); ++j, ++tried)
      for (std::size_t l = 0; l < levels.size(); ++l) pass[l] += lmi_certifies(systems[j], x, levels[l] * gamma_hat);
  }
  fmt::print("own storages ({} sources, {} certify their own sample; {} reuses):", sources, own_pass, tried);
  for (std::size_t l = 0; l < levels.size(); ++l)
    fmt::print("  {:.1f} gamma_hat {:.1f} %", levels[l], tried ? 100.0 * pass[l] / tried : 0.0);
  fmt::print("\n");
  return 0;
}
