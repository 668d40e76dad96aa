#pragma once
// Rigid-body dynamics of a serial chain, written once over the scalar type: the composite-rigid-body
// algorithm for M(q) and the recursive Newton-Euler algorithm for g(q) and c(q, q') = C(q, q')q'.
// With double they equal KDL's (tests/test_chain_dynamics.cpp); with proven::Interval they enclose
// every value over a box of joint positions, speeds and payload masses. Internal to the robot module.
//
// Each link's pose in its parent is B J(q) A (robot.hpp); for a revolute joint
// J(q) = I + sin q K + (1 - cos q) K^2, K = [axis]x, so the rotation and the origin are
//   R = R0 + sin q R1 + (1 - cos q) R2,  p = p0 + sin q p1 + (1 - cos q) p2
// with constant matrices: no product of interval matrices along the chain's fixed transforms.
// Quantities are in link coordinates (velocities of the link origin, inertia about it).

#include <Eigen/Core>
#include <array>
#include <vector>

#include "dyra/robot/robot.hpp"

namespace dyra::proven {

struct ChainLink {
  bool revolute = true;
  Eigen::Matrix3d R0, R1, R2;  // parent <- link rotation (prismatic: R0 only)
  Eigen::Vector3d p0, p1, p2;  // link origin in the parent (prismatic: p0 + q p1)
  Eigen::Vector3d s_w, s_v;    // the joint's motion: angular and origin-velocity parts per unit q'
  double mass = 0.0;
  Eigen::Vector3d h;  // first moment m c about the link origin
  Eigen::Matrix3d J;  // rotational inertia about the link origin
  double rotor = 0.0;
};

struct ChainData {
  std::vector<ChainLink> links;
  Eigen::Vector3d gravity;
  // A point mass (the payload) whose mass is the caller's, at this offset in the last link's frame.
  Eigen::Vector3d payload_offset = Eigen::Vector3d::Zero();
  int dof() const { return static_cast<int>(links.size()); }
};

ChainData chain_data(const RobotDescription& robot, const Eigen::Vector3d& payload_offset = Eigen::Vector3d::Zero());

// Whether two chains move alike: the same joints, fixed transforms and gravity, bit for bit.
bool same_kinematics(const ChainData& a, const ChainData& b);

// Whether M, c and g are free of the last joint's angle: its body (with the payload point) is
// symmetric about the joint's axis, so the joint turns it into itself. Checked exactly on the data:
// a revolute joint whose axis is a coordinate axis of the link through its origin, the first
// moment and the payload offset on it, and the inertia diagonal with equal entries across it.
bool last_joint_is_free(const ChainData& chain);

// A lower bound of lambda_min(M(q)) for every q and every payload >= 0: M is the rotors' diagonal
// plus sum_i J_i^T I_i J_i, which is positive semidefinite when every link's spatial inertia I_i
// is, so lambda_min(M) >= min_i rotor_i, less a trace of rounding. Proven on the chain's data (the
// Schur complement J - Q(h) / m of each link checked by its principal minors in interval
// arithmetic); 0 when a link cannot be proven physical or a rotor is negative.
double mass_matrix_floor(const ChainData& chain);

// The chain with a's kinematics and the inertial parameters a - b (mass, first moment, inertia
// about the origin, rotor). M, c and g are linear in those parameters, so for chains of the same
// kinematics its M, c, g are exactly a's minus b's, with no cancellation left to the arithmetic.
ChainData inertia_difference(const ChainData& a, const ChainData& b);

template <class T>
using Vec3 = std::array<T, 3>;
template <class T>
using Mat3 = std::array<T, 9>;  // row-major

// Per-evaluation scratch; sized once for a chain.
template <class T>
struct ChainScratch {
  std::vector<Mat3<T>> R;
  std::vector<Vec3<T>> p, w, v, aw, av, fn, ff, hc;
  std::vector<Mat3<T>> Jc;
  std::vector<T> mc;
  explicit ChainScratch(int n) : R(n), p(n), w(n), v(n), aw(n), av(n), fn(n), ff(n), hc(n), Jc(n), mc(n) {}
};

// The link poses at joint values given by their sines, cosines and values (prismatic joints use q).
template <class T>
void chain_poses(const ChainData& chain, const T* q, const T* sin_q, const T* cos_q, ChainScratch<T>& s);

// M(q) with the rotor inertias on the diagonal, row-major n x n, for a payload of `payload` kg at
// chain.payload_offset (after chain_poses).
template <class T>
void chain_mass_matrix(const ChainData& chain, const T& payload, ChainScratch<T>& s, T* M);

// Newton-Euler torques (no rotor inertia, as KDL's JntToCoriolis/JntToGravity): with
// with_gravity and qdot = 0 it is g(q); without gravity it is c(q, q') (after chain_poses).
template <class T>
void chain_bias_torque(const ChainData& chain, const T& payload, const T* qdot, bool with_gravity, ChainScratch<T>& s,
                       T* tau);

}  // namespace dyra::proven
