#include "dyra/core/plant.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace dyra {

namespace {
bool valid_joint_list(const std::vector<int>& joints, int dof, const char* name, std::string* error) {
  std::set<int> seen;
  for (int j : joints) {
    if (j < 0 || j >= dof) {
      if (error) *error = fmt::format("{}: joint index {} outside 0..{}", name, j, dof - 1);
      return false;
    }
    if (!seen.insert(j).second) {
      if (error) *error = fmt::format("{}: joint index {} listed twice", name, j);
      return false;
    }
  }
  return true;
}

std::vector<int> all_joints_if_empty(const std::vector<int>& joints, int dof) {
  if (!joints.empty()) return joints;
  std::vector<int> all(dof);
  for (int j = 0; j < dof; ++j) all[j] = j;
  return all;
}
}  // namespace

bool PlantOptions::IsValid(std::string* error) const {
  if (dof < 1 || dof > 64) {
    if (error) *error = fmt::format("dof: expected 1..64, got {}", dof);
    return false;
  }
  return valid_joint_list(psi_joints, dof, "psi_joints", error) &&
         valid_joint_list(psi_velocities, dof, "psi_velocities", error);
}

void GeneralizedPlant::validate() const {
  const Index nx = A11.rows();
  const Index nw = B11.cols();
  const Index nz = C11.rows();
  const Index nu = B13.cols();
  const Index ny = C31.rows();
  check_size("plant A11", nx, nx, A11);
  check_size("plant B11", nx, nw, B11);
  check_size("plant B13", nx, nu, B13);
  check_size("plant C11", nz, nx, C11);
  check_size("plant D11", nz, nw, D11);
  check_size("plant D13", nz, nu, D13);
  check_size("plant C31", ny, nx, C31);
  check_size("plant D31", ny, nw, D31);
  check_size("plant uncertainty structure", nw, nz, uncertainty.rows(), uncertainty.cols());
}

GeneralizedPlant make_manipulator_plant(const PlantOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("PlantOptions: " + error);
  const int n = options.dof;
  const std::vector<int> psi_joints = all_joints_if_empty(options.psi_joints, n);
  const std::vector<int> psi_velocities = all_joints_if_empty(options.psi_velocities, n);
  const Index n_psi = static_cast<Index>(psi_joints.size());
  const Index n_pos = options.structure == Structure::kGeneral ? n : 0;
  const Index n_vel = static_cast<Index>(psi_velocities.size());

  GeneralizedPlant p;
  p.dof = n;
  p.uncertainty = manipulator_uncertainty(n, n_psi, 1 + n_pos + n_vel);
  const Index nw = p.uncertainty.rows();
  const Index nz = p.uncertainty.cols();

  p.A11 = Matrix::Zero(2 * n, 2 * n);
  p.A11.topRightCorner(n, n).setIdentity();
  p.B11 = Matrix::Zero(2 * n, nw);
  p.B11.block(n, 0, n, n).setIdentity();
  for (Index k = 0; k < n_psi; ++k) p.B11(n + psi_joints[k], n + k) = 1.0;
  p.B13 = Matrix::Zero(2 * n, n);
  p.B13.bottomRows(n).setIdentity();

  // z rows: u (n), z_f (1, driven only by the exogenous constant), q (general), selected q'.
  p.C11 = Matrix::Zero(nz, 2 * n);
  for (Index k = 0; k < n_pos; ++k) p.C11(n + 1 + k, k) = 1.0;
  for (Index k = 0; k < n_vel; ++k) p.C11(n + 1 + n_pos + k, n + psi_velocities[k]) = 1.0;
  p.D11 = Matrix::Zero(nz, nw);
  p.D13 = Matrix::Zero(nz, n);
  p.D13.topRows(n).setIdentity();

  p.C31 = Matrix::Zero(5 * n, 2 * n);
  p.C31.topRows(2 * n).setIdentity();
  p.D31 = Matrix::Zero(5 * n, nw);
  p.validate();
  return p;
}

}  // namespace dyra
