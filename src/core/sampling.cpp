#include "dyra/core/sampling.hpp"

#include <Random123/philox.h>

#include <cmath>
#include <numbers>

namespace dyra {

RandomStream::RandomStream(std::uint64_t seed, std::uint64_t sample, std::uint32_t stream)
    : key_{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)},
      counter_{static_cast<std::uint32_t>(sample), static_cast<std::uint32_t>(sample >> 32), stream, 0u} {}

void RandomStream::refill() {
  r123::Philox4x32 generator;
  const r123::Philox4x32::ctr_type ctr = {{counter_[0], counter_[1], counter_[2], counter_[3]}};
  const r123::Philox4x32::key_type key = {{key_[0], key_[1]}};
  const auto out = generator(ctr, key);
  for (int i = 0; i < 4; ++i) block_[i] = out[i];
  ++counter_[3];
  used_ = 0;
}

double RandomStream::uniform() {
  if (used_ + 2 > 4) refill();
  const std::uint64_t hi = block_[used_], lo = block_[used_ + 1];
  used_ += 2;
  const std::uint64_t bits = ((hi << 32) | lo) >> 11;  // 53 bits
  return (static_cast<double>(bits) + 0.5) * 0x1.0p-53;
}

double RandomStream::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_normal_;
  }
  const double radius = std::sqrt(-2.0 * std::log(uniform()));
  const double angle = 2.0 * std::numbers::pi * uniform();
  spare_normal_ = radius * std::sin(angle);
  has_spare_ = true;
  return radius * std::cos(angle);
}

void sample_unit_spectral_ball(RandomStream& stream, BallSamplerWorkspace& ws, MatrixRef out) {
  const Index n = out.rows(), m = out.cols();
  if (n == 0 || m == 0) return;
  const Index rows = n + m + 1;
  ws.gaussian.resize(rows, m);
  ws.householder.resize(m);
  ws.q.resize(rows, m);
  for (Index j = 0; j < m; ++j)
    for (Index i = 0; i < rows; ++i) ws.gaussian(i, j) = stream.normal();

  // Householder QR in place: rows k.. of column k hold the reflector v_k, householder(k) = beta_k,
  // and the signs of diag(R) are kept (without them Q is not Haar; Mezzadri 2007).
  Matrix& g = ws.gaussian;
  ws.signs.resize(m);
  auto& sign = ws.signs;
  for (Index k = 0; k < m; ++k) {
    auto x = g.col(k).tail(rows - k);
    const double norm = x.norm();
    const double alpha = x(0) > 0.0 ? -norm : norm;  // R(k,k) = alpha
    sign(k) = alpha >= 0.0 ? 1.0 : -1.0;
    x(0) -= alpha;
    const double vv = x.squaredNorm();
    const double beta = vv > 0.0 ? 2.0 / vv : 0.0;
    ws.householder(k) = beta;
    for (Index j = k + 1; j < m; ++j) {
      auto y = g.col(j).tail(rows - k);
      const double t = beta * x.dot(y);
      y -= t * x;
    }
  }
  // Thin Q = H_0 ... H_{m-1} [I; 0], accumulated backwards; then Q diag(sign(R)) is Haar.
  ws.q.setZero();
  for (Index k = 0; k < m; ++k) ws.q(k, k) = 1.0;
  for (Index k = m - 1; k >= 0; --k) {
    const auto v = g.col(k).tail(rows - k);
    const double beta = ws.householder(k);
    for (Index j = k; j < m; ++j) {
      auto y = ws.q.col(j).tail(rows - k);
      const double t = beta * v.dot(y);
      y -= t * v;
    }
  }
  for (Index j = 0; j < m; ++j) out.col(j) = sign(j) * ws.q.col(j).head(n);
}

DeltaSampler::DeltaSampler(const UncertaintyStructure& structure, std::uint64_t seed)
    : structure_(structure), seed_(seed) {}

void DeltaSampler::sample_unit(std::uint64_t index, SamplerWorkspace& ws, MatrixRef delta) const {
  check_size("Delta", structure_.rows(), structure_.cols(), delta);
  delta.setZero();
  if (ws.blocks.size() < structure_.size()) ws.blocks.resize(structure_.size());
  Index r = 0, c = 0;
  for (std::size_t k = 0; k < structure_.size(); ++k) {
    const UncertaintyBlock& b = structure_.blocks[k];
    RandomStream stream(seed_, index, static_cast<std::uint32_t>(k));
    sample_unit_spectral_ball(stream, ws.blocks[k], delta.block(r, c, b.rows, b.cols));
    r += b.rows;
    c += b.cols;
  }
}

void DeltaSampler::sample(std::uint64_t index, const UncertaintyBounds& bounds, SamplerWorkspace& ws,
                          MatrixRef delta) const {
  sample_unit(index, ws, delta);
  Index r = 0, c = 0;
  for (std::size_t k = 0; k < structure_.size(); ++k) {
    const UncertaintyBlock& b = structure_.blocks[k];
    delta.block(r, c, b.rows, b.cols) *= bounds.radius[k];
    r += b.rows;
    c += b.cols;
  }
}

}  // namespace dyra
