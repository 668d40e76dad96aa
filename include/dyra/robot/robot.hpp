#pragma once
// Rigid-body manipulator models: M(q), C(q, q')q', g(q) and friction f(q') of a serial chain
// (paper (1); Appendix A). The dynamics come from Orocos KDL; this header keeps KDL out of sight.
//
// A RobotDescription is plain data (from a DH table in TOML or a URDF, see io/robot_file.hpp).
// A RobotModel is the immutable, validated model built from it; a RobotWorkspace holds the solver
// scratch of one thread. Free functions evaluate the dynamics (Pinocchio's model/data split).

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dyra/core/fwd.hpp"

namespace dyra {

enum class JointType { kRevolute, kPrismatic };
const char* to_string(JointType type);

// The inertia of one link: mass, centre of mass and rotational inertia about the centre of mass,
// both in the link frame.
struct LinkInertial {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

// One moving joint and the link it carries. The link frame is
//   parent frame * before_joint * J(q) * after_joint,
// where J(q) rotates about (revolute) or translates along (prismatic) `axis`. Standard DH puts the
// whole a, alpha, d, theta transform in after_joint, modified DH splits it, a URDF joint is all
// before_joint.
struct LinkDescription {
  std::string name;   // the link's (or joint's) name, used in every message about it
  std::string joint;  // the joint's name
  JointType type = JointType::kRevolute;
  Eigen::Isometry3d before_joint = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  Eigen::Isometry3d after_joint = Eigen::Isometry3d::Identity();
  LinkInertial inertial;
  double rotor_inertia = 0.0;  // reflected actuator inertia at the joint (G^2 Jm), added to M's diagonal
  double viscous = 0.0;        // joint-side viscous friction: f = viscous q' + Coulomb
  double coulomb_positive = 0.0, coulomb_negative = 0.0;  // joint-side Coulomb torque for q' > 0 and q' < 0
  double lower = 0.0, upper = 0.0;                        // joint limits (rad or m)
  // A revolute joint without limits: [lower, upper] is one turn, the workspace the bounds search (M, g
  // and c are 2 pi-periodic in q_i), and a simulation does not stop it anywhere.
  bool continuous = false;
  double velocity_limit = 0.0;  // |q'_i| limit (rad/s or m/s); 0: not given
};

struct RobotDescription {
  std::string name;
  std::string source;  // where the parameters come from (file, citation)
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};
  std::vector<LinkDescription> links;

  int dof() const { return static_cast<int>(links.size()); }

  // Names the first inconsistent link: non-finite numbers, a negative mass, a rotational inertia
  // that is not symmetric positive semi-definite, a zero axis, limits with lower > upper, or a
  // value outside the physical ranges below (a typo such as 1e300 kg would otherwise overflow the
  // bounds to inf).
  bool IsValid(std::string* error) const;
  static constexpr double kMaxMass = 1e6;           // kg per link (and payload)
  static constexpr double kMaxInertia = 1e6;        // kg m^2: rotational and rotor inertia
  static constexpr double kMaxLength = 1e3;         // m: joint offsets and centres of mass
  static constexpr double kMaxGravity = 1e3;        // m/s^2
  static constexpr double kMaxFriction = 1e9;       // N m s/rad viscous, N m Coulomb
  static constexpr double kMaxVelocityLimit = 1e6;  // rad/s or m/s
};

// ||(v_1, ..., v_n)|| of the joint velocity limits when every joint has one (a ball around their
// box: ||q'|| <= it whenever every |q'_i| <= v_i), else nothing.
std::optional<double> velocity_limit_norm(const RobotDescription& robot);

// A point mass `mass` at `offset` in the last link's frame, added to that link (the payload).
RobotDescription with_payload(const RobotDescription& description, double mass, const Eigen::Vector3d& offset);

// The sum of two inertials of one link (parallel-axis theorem), both in the link frame.
LinkInertial combine_inertials(const LinkInertial& a, const LinkInertial& b);

class RobotModel {
 public:
  // Throws std::invalid_argument with IsValid's message.
  explicit RobotModel(RobotDescription description);

  const RobotDescription& description() const { return description_; }
  int dof() const { return description_.dof(); }

  struct Impl;
  const Impl& impl() const { return *impl_; }
  const std::shared_ptr<const Impl>& shared_impl() const { return impl_; }

 private:
  RobotDescription description_;
  std::shared_ptr<const Impl> impl_;
};

// Solver scratch for one thread; not shared between threads.
class RobotWorkspace {
 public:
  explicit RobotWorkspace(const RobotModel& model);
  ~RobotWorkspace();
  RobotWorkspace(RobotWorkspace&&) noexcept;
  RobotWorkspace& operator=(RobotWorkspace&&) noexcept;

  struct Scratch;
  Scratch& scratch() { return *scratch_; }

 private:
  std::unique_ptr<Scratch> scratch_;
};

// M(q), including the rotor inertias.
void mass_matrix(const RobotModel& model, RobotWorkspace& workspace, ConstVectorRef q, MatrixRef M);
// C(q, q') q' (Coriolis and centripetal torques).
void coriolis_torque(const RobotModel& model, RobotWorkspace& workspace, ConstVectorRef q, ConstVectorRef qdot,
                     VectorRef c);
// The Christoffel-symbol C(q, q') (the factorization with M' - 2C skew), by polarization of the
// quadratic form C(q, q')q': column j is (c(q' + e_j) - c(q' - e_j)) / 4.
void coriolis_matrix(const RobotModel& model, RobotWorkspace& workspace, ConstVectorRef q, ConstVectorRef qdot,
                     MatrixRef C);
// g(q): the torque that holds the arm against gravity.
void gravity_torque(const RobotModel& model, RobotWorkspace& workspace, ConstVectorRef q, VectorRef g);
// f(q') = viscous q' + Coulomb (zero at q'_i = 0); `viscous_only` leaves the Coulomb part out.
void friction_torque(const RobotModel& model, ConstVectorRef qdot, VectorRef f, bool viscous_only = false);
// The same law with each Coulomb torque scaled by tanh(|q'_i| / smoothing): continuous through
// q' = 0, equal to friction_torque to rounding once |q'_i| > 20 smoothing; smoothing = 0 is
// friction_torque itself.
void smooth_friction_torque(const RobotModel& model, ConstVectorRef qdot, double smoothing, VectorRef f);

// Rigid-body inverse dynamics tau = M(q) q'' + C(q, q') q' + g(q) (rotor inertias included, no
// friction), one recursive Newton-Euler pass of KDL.
void inverse_dynamics(const RobotModel& model, RobotWorkspace& workspace, ConstVectorRef q, ConstVectorRef qdot,
                      ConstVectorRef qddot, VectorRef tau);
// Forward dynamics q'' = M(q)^-1 (tau - C(q, q') q' - g(q)) from KDL: its joint-space inertia and
// Newton-Euler bias with the rotor inertias as joint inertias, solved by Cholesky (what KDL's
// ChainFdSolver_RNE does). Friction is the caller's: pass tau - f.
void forward_dynamics(const RobotModel& model, RobotWorkspace& workspace, ConstVectorRef q, ConstVectorRef qdot,
                      ConstVectorRef tau, VectorRef qddot);

}  // namespace dyra
