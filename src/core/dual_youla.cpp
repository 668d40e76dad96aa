#include "dyra/core/dual_youla.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace dyra {

DualYoulaModel::DualYoulaModel(GeneralizedPlant plant, Controller controller)
    : plant_(std::move(plant)), controller_(std::move(controller)) {
  plant_.validate();
  gains_ = default_stabilizing_gains(plant_, controller_);
  build();
}

DualYoulaModel::DualYoulaModel(GeneralizedPlant plant, Controller controller, StabilizingGains gains)
    : plant_(std::move(plant)), controller_(std::move(controller)), gains_(std::move(gains)) {
  plant_.validate();
  build();
}

void DualYoulaModel::build() {
  const GeneralizedPlant& p = plant_;
  const Controller& k = controller_;
  k.validate(p);
  const Index nx = p.states();
  const Index nk = k.states();
  const Index nu = p.controls();
  const Index ny = p.measurements();
  check_size("F_G", nu, nx, gains_.FG);
  check_size("F_K", ny, nk, gains_.FK);

  nominal_loop_.resize(nx + nk, nx + nk);
  nominal_loop_.topLeftCorner(nx, nx) = p.A11 + p.B13 * k.D * p.C31;
  nominal_loop_.topRightCorner(nx, nk) = p.B13 * k.C;
  nominal_loop_.bottomLeftCorner(nk, nx) = k.B * p.C31;
  nominal_loop_.bottomRightCorner(nk, nk) = k.A;

  double abscissa = 0.0;
  if (!is_hurwitz(nominal_loop_, kNominalStabilityMargin, &abscissa)) {
    throw std::invalid_argument(fmt::format("controller: K0 does not stabilize the nominal loop (closed loop: {})",
                                            hurwitz_failure(nominal_loop_, kNominalStabilityMargin, abscissa)));
  }
  factor_a_ = p.A11 + p.B13 * gains_.FG;
  if (!is_hurwitz(factor_a_, kNominalStabilityMargin, &abscissa)) {
    throw std::invalid_argument(
        fmt::format("controller.FG: A11 + B13 F_G is not stable ({}); expected a stabilizing state feedback",
                    hurwitz_failure(factor_a_, kNominalStabilityMargin, abscissa)));
  }
  if (nk > 0) {
    const Matrix controller_factor = k.A + k.B * gains_.FK;
    if (!is_hurwitz(controller_factor, kNominalStabilityMargin, &abscissa)) {
      throw std::invalid_argument(
          fmt::format("controller.FK: A_K + B_K F_K is not stable ({}); expected a stabilizing feedback",
                      hurwitz_failure(controller_factor, kNominalStabilityMargin, abscissa)));
    }
  }

  const Index nw = p.uncertainty_inputs();
  const Index nz = p.uncertainty_outputs();
  loop_input_.resize(nx + nk, nw);
  loop_input_.topRows(nx) = p.B11 + p.B13 * k.D * p.D31;
  loop_input_.bottomRows(nk) = k.B * p.D31;
  loop_output_.resize(nz, nx + nk);
  loop_output_.leftCols(nx) = p.C11 + p.D13 * k.D * p.C31;
  loop_output_.rightCols(nk) = p.D13 * k.C;
  factor_output_ = p.C11 + p.D13 * gains_.FG;
  measurement_output_.resize(ny, nx + nk);
  measurement_output_.leftCols(nx) = p.C31;
  measurement_output_.rightCols(nk) = -gains_.FK;
  feedthrough_ = p.D11 + p.D13 * k.D * p.D31;
  has_feedthrough_ = !feedthrough_.isZero(0.0);
  has_d31_ = !p.D31.isZero(0.0);
}

StateSpace DualYoulaModel::uncertainty_channel() const {
  const Index nl = loop_states(), nx = plant_.states();
  const Index nw = plant_.uncertainty_inputs(), nz = plant_.uncertainty_outputs();
  const Index nu = inputs(), ny = outputs();
  StateSpace t;
  t.A = Matrix::Zero(nl + nx, nl + nx);
  t.A.topLeftCorner(nl, nl) = nominal_loop_;
  t.A.bottomRightCorner(nx, nx) = factor_a_;
  t.B = Matrix::Zero(nl + nx, nw + nu);
  t.B.topLeftCorner(nl, nw) = loop_input_;
  t.B.bottomRightCorner(nx, nu) = plant_.B13;
  t.C = Matrix::Zero(nz + ny, nl + nx);
  t.C.topLeftCorner(nz, nl) = loop_output_;
  t.C.topRightCorner(nz, nx) = factor_output_;
  t.C.bottomLeftCorner(ny, nl) = measurement_output_;
  t.D = Matrix::Zero(nz + ny, nw + nu);
  t.D.topLeftCorner(nz, nw) = feedthrough_;
  t.D.topRightCorner(nz, nu) = plant_.D13;
  t.D.bottomLeftCorner(ny, nw) = plant_.D31;
  return t;
}

DualYoulaWorkspace::DualYoulaWorkspace(const DualYoulaModel& model) {
  const Index nl = model.loop_states();
  const Index nx = model.plant().states();
  const Index nw = model.plant().uncertainty_inputs();
  const Index nz = model.plant().uncertainty_outputs();
  const Index ny = model.outputs();
  const Index nu = model.inputs();
  loop_gain.resize(nw, nz);
  loop_block.resize(nl, nl);
  input_gain.resize(nl, nz);
  output_gain.resize(ny, nz);
  well_posed.resize(nw, nw);
  lu = Eigen::PartialPivLU<Matrix>(nw);
  system.A = Matrix::Zero(nl + nx, nl + nx);
  system.A.bottomRightCorner(nx, nx) = model.factor_dynamics();
  system.B = Matrix::Zero(nl + nx, nu);
  system.B.bottomRows(nx) = model.plant().B13;
  system.C = Matrix::Zero(ny, nl + nx);
  system.C.leftCols(nl) = model.measurement_output();
  system.D = Matrix::Zero(ny, nu);
}

std::optional<IllPosedBlock> find_ill_posed_block(const DualYoulaModel& model, const UncertaintyBounds& bounds) {
  const UncertaintyStructure& s = model.uncertainty();
  check_bounds(s, bounds);
  if (!model.has_feedthrough()) return std::nullopt;
  const Matrix& m = model.feedthrough();  // z x w
  for (std::size_t k = 0; k < s.size(); ++k) {
    const UncertaintyBlock& b = s.blocks[k];
    const double gain = bounds.radius[k] *
                        max_singular_value(ConstMatrixRef(m.block(s.col_offset(k), s.row_offset(k), b.cols, b.rows)));
    if (gain >= 1.0) return IllPosedBlock{k, gain};
  }
  return std::nullopt;
}

void check_well_posed(const DualYoulaModel& model, const UncertaintyBounds& bounds) {
  const auto bad = find_ill_posed_block(model, bounds);
  if (!bad) return;
  const UncertaintyBlock& b = model.uncertainty().blocks[bad->block];
  const double radius = bounds.radius[bad->block];
  throw std::invalid_argument(fmt::format(
      "block '{}': the loop is not well posed: with radius {} a Delta_{} makes I - Delta M singular (radius * "
      "sigma_max of M's block from w_{} to z_{} = {:.6g} >= 1, M = D11 + D13 D_K D31); expected a radius below {:.6g}",
      b.name, radius, b.name, b.name, b.name, bad->gain, radius / bad->gain));
}

namespace {
// Relative reciprocal condition below which I - Delta M counts as singular.
constexpr double kIllPosedRcond = 1e-13;

AssemblyStatus compute_loop_gain(const DualYoulaModel& model, ConstMatrixRef delta, DualYoulaWorkspace& ws) {
  check_size("Delta", model.uncertainty().rows(), model.uncertainty().cols(), delta);
  if (!model.has_feedthrough()) {
    ws.loop_gain = delta;
    return AssemblyStatus::kOk;
  }
  ws.well_posed.setIdentity();
  ws.well_posed.noalias() -= delta * model.feedthrough();
  ws.lu.compute(ws.well_posed);
  if (!(ws.lu.rcond() > kIllPosedRcond)) return AssemblyStatus::kIllPosed;
  ws.loop_gain = ws.lu.solve(delta);
  return AssemblyStatus::kOk;
}
}  // namespace

AssemblyStatus assemble_loop_block(const DualYoulaModel& model, ConstMatrixRef delta, DualYoulaWorkspace& ws) {
  const AssemblyStatus status = compute_loop_gain(model, delta, ws);
  if (status != AssemblyStatus::kOk) return status;
  ws.input_gain.noalias() = model.loop_input() * ws.loop_gain;
  ws.loop_block = model.nominal_loop();
  ws.loop_block.noalias() += ws.input_gain * model.loop_output();
  return AssemblyStatus::kOk;
}

AssemblyStatus assemble_dual_youla(const DualYoulaModel& model, ConstMatrixRef delta, DualYoulaWorkspace& ws) {
  const AssemblyStatus status = assemble_loop_block(model, delta, ws);
  if (status != AssemblyStatus::kOk) return status;
  assemble_system(model, ws);
  return AssemblyStatus::kOk;
}

void assemble_system(const DualYoulaModel& model, DualYoulaWorkspace& ws) {
  const Index nl = model.loop_states();
  const Index nx = model.plant().states();
  const GeneralizedPlant& p = model.plant();
  StateSpace& s = ws.system;
  s.A.topLeftCorner(nl, nl) = ws.loop_block;
  s.A.topRightCorner(nl, nx).noalias() = ws.input_gain * model.factor_output();
  s.B.topRows(nl).noalias() = ws.input_gain * p.D13;
  if (model.has_measurement_feedthrough()) {
    ws.output_gain.noalias() = p.D31 * ws.loop_gain;
    s.C.leftCols(nl) = model.measurement_output();
    s.C.leftCols(nl).noalias() += ws.output_gain * model.loop_output();
    s.C.rightCols(nx).noalias() = ws.output_gain * model.factor_output();
    s.D.noalias() = ws.output_gain * p.D13;
  }
}

}  // namespace dyra
