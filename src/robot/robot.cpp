#include "dyra/robot/robot.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <stdexcept>

namespace dyra {

namespace {

bool finite(const Eigen::Isometry3d& t) { return t.matrix().allFinite(); }

KDL::Vector to_kdl(const Eigen::Vector3d& v) { return KDL::Vector(v.x(), v.y(), v.z()); }

KDL::Frame to_kdl(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.linear();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                    to_kdl(t.translation()));
}

}  // namespace

bool RobotDescription::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (links.empty()) return fail(fmt::format("robot '{}': no moving joints", name));
  if (!gravity.allFinite()) return fail(fmt::format("robot '{}': gravity is not finite", name));
  if (gravity.stableNorm() > kMaxGravity)
    return fail(fmt::format("robot '{}': gravity of magnitude {:.6g} m/s^2; expected at most {:g}", name,
                            gravity.stableNorm(), kMaxGravity));
  for (const LinkDescription& link : links) {
    const std::string where = fmt::format("link '{}'", link.name);
    if (!finite(link.before_joint) || !finite(link.after_joint) || !link.axis.allFinite())
      return fail(where + ": a joint transform or axis is not finite");
    if (link.axis.norm() < 1e-12) return fail(where + ": the joint axis is zero; expected a unit vector");
    const LinkInertial& in = link.inertial;
    if (!std::isfinite(in.mass) || in.mass < 0.0)
      return fail(fmt::format("{}: mass {} is not a finite number >= 0", where, in.mass));
    if (!in.com.allFinite() || !in.inertia.allFinite()) return fail(where + ": centre of mass or inertia not finite");
    if (in.mass > kMaxMass)
      return fail(fmt::format("{}: mass {:.6g} kg; expected at most {:g}", where, in.mass, kMaxMass));
    if (in.com.stableNorm() > kMaxLength)
      return fail(fmt::format("{}: centre of mass {:.6g} m from the link frame; expected at most {:g}", where,
                              in.com.stableNorm(), kMaxLength));
    for (const Eigen::Isometry3d* t : {&link.before_joint, &link.after_joint})
      if (t->translation().stableNorm() > kMaxLength)
        return fail(fmt::format("{}: a joint offset of {:.6g} m; expected at most {:g}", where,
                                t->translation().stableNorm(), kMaxLength));
    if (in.inertia.cwiseAbs().maxCoeff() > kMaxInertia || link.rotor_inertia > kMaxInertia)
      return fail(fmt::format("{}: an inertia of {:.6g} kg m^2; expected at most {:g}", where,
                              std::max(in.inertia.cwiseAbs().maxCoeff(), link.rotor_inertia), kMaxInertia));
    if (link.viscous > kMaxFriction || std::abs(link.coulomb_positive) > kMaxFriction ||
        std::abs(link.coulomb_negative) > kMaxFriction)
      return fail(fmt::format("{}: a friction value above {:g}", where, kMaxFriction));
    if (link.velocity_limit > kMaxVelocityLimit)
      return fail(fmt::format("{}: velocity limit {:.6g}; expected at most {:g} (0: none)", where, link.velocity_limit,
                              kMaxVelocityLimit));
    const double scale = std::max(1.0, in.inertia.cwiseAbs().maxCoeff());
    if ((in.inertia - in.inertia.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale)
      return fail(where + ": the rotational inertia is not symmetric");
    const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(in.inertia).eigenvalues();
    if (eig.minCoeff() < -1e-12 * scale)
      return fail(fmt::format(
          "{}: the rotational inertia about the centre of mass is not positive semi-definite (eigenvalues {:.6g}, "
          "{:.6g}, {:.6g}); expected eigenvalues >= 0",
          where, eig(0), eig(1), eig(2)));
    for (double v : {link.rotor_inertia, link.viscous, link.lower, link.upper, link.coulomb_positive,
                     link.coulomb_negative, link.velocity_limit})
      if (!std::isfinite(v)) return fail(where + ": a rotor, friction or limit value is not finite");
    if (link.rotor_inertia < 0.0)
      return fail(fmt::format("{}: rotor inertia {} < 0; expected >= 0", where, link.rotor_inertia));
    if (link.viscous < 0.0) return fail(fmt::format("{}: viscous friction {} < 0; expected >= 0", where, link.viscous));
    if (link.velocity_limit < 0.0)
      return fail(fmt::format("{}: velocity limit {} < 0; expected >= 0 (0: none)", where, link.velocity_limit));
    if (link.lower > link.upper)
      return fail(fmt::format("{}: joint limits [{}, {}] have lower > upper", where, link.lower, link.upper));
  }
  return true;
}

std::optional<double> velocity_limit_norm(const RobotDescription& robot) {
  double sum = 0.0;
  for (const LinkDescription& l : robot.links) {
    if (!(l.velocity_limit > 0.0)) return std::nullopt;
    sum += l.velocity_limit * l.velocity_limit;
  }
  return std::sqrt(sum);
}

LinkInertial combine_inertials(const LinkInertial& a, const LinkInertial& b) {
  LinkInertial sum;
  sum.mass = a.mass + b.mass;
  if (sum.mass <= 0.0) {
    sum.inertia = a.inertia + b.inertia;
    return sum;
  }
  sum.com = (a.mass * a.com + b.mass * b.com) / sum.mass;
  // Parallel-axis shift of each part to the common centre of mass.
  auto shifted = [&](const LinkInertial& part) {
    const Eigen::Vector3d r = part.com - sum.com;
    return Eigen::Matrix3d(part.inertia +
                           part.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose()));
  };
  sum.inertia = shifted(a) + shifted(b);
  return sum;
}

RobotDescription with_payload(const RobotDescription& description, double mass, const Eigen::Vector3d& offset) {
  if (description.links.empty()) throw std::invalid_argument("with_payload: the robot has no links");
  if (!std::isfinite(mass) || mass < 0.0)
    throw std::invalid_argument(fmt::format("payload mass {} is not a finite number >= 0", mass));
  RobotDescription result = description;
  LinkInertial point;
  point.mass = mass;
  point.com = offset;
  result.links.back().inertial = combine_inertials(result.links.back().inertial, point);
  return result;
}

struct RobotModel::Impl {
  KDL::Chain chain;
  // The same chain with the rotor inertias as KDL joint inertias (which KDL's mass matrix and
  // Newton-Euler solvers add on the diagonal), for forward and inverse dynamics.
  KDL::Chain rotor_chain;
  Vector rotor;
  KDL::Vector gravity;
};

RobotModel::RobotModel(RobotDescription description) : description_(std::move(description)) {
  std::string error;
  if (!description_.IsValid(&error)) throw std::invalid_argument(error);
  auto impl = std::make_shared<Impl>();
  impl->rotor.resize(description_.dof());
  for (int i = 0; i < description_.dof(); ++i) {
    const LinkDescription& link = description_.links[i];
    const Eigen::Vector3d axis_in_parent = link.before_joint.linear() * link.axis.normalized();
    const KDL::Joint joint(link.joint, to_kdl(link.before_joint.translation()), to_kdl(axis_in_parent),
                           link.type == JointType::kRevolute ? KDL::Joint::RotAxis : KDL::Joint::TransAxis);
    const Eigen::Matrix3d& I = link.inertial.inertia;
    const KDL::RigidBodyInertia inertia(link.inertial.mass, to_kdl(link.inertial.com),
                                        KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
    // KDL's tip frame is parent * joint(q) * f_tip with the joint placed in the parent frame, so
    // f_tip carries both fixed transforms: before_joint * J(q) * after_joint.
    impl->chain.addSegment(KDL::Segment(link.name, joint, to_kdl(link.before_joint * link.after_joint), inertia));
    const KDL::Joint rotor_joint(link.joint, to_kdl(link.before_joint.translation()), to_kdl(axis_in_parent),
                                 link.type == JointType::kRevolute ? KDL::Joint::RotAxis : KDL::Joint::TransAxis,
                                 /*scale=*/1.0, /*offset=*/0.0, link.rotor_inertia);
    impl->rotor_chain.addSegment(
        KDL::Segment(link.name, rotor_joint, to_kdl(link.before_joint * link.after_joint), inertia));
    impl->rotor(i) = link.rotor_inertia;
  }
  impl->gravity = to_kdl(description_.gravity);
  impl_ = std::move(impl);
}

struct RobotWorkspace::Scratch {
  std::shared_ptr<const RobotModel::Impl> owner;
  KDL::ChainDynParam dynamics;
  // Forward dynamics from KDL's pieces on the rotor chain: the joint-space inertia (composite rigid
  // body, rotor inertias on the diagonal) and the Newton-Euler bias C q' + g at q'' = 0, solved here.
  // (KDL's ChainFdSolver_RNE does the same, but it keeps Eigen members that its header-inline
  // destructor frees with this build's Eigen allocator while the library allocated them with its
  // own: a heap mismatch under the sanitizer build.)
  KDL::ChainDynParam rotor_dynamics;
  KDL::ChainIdSolver_RNE inverse;
  KDL::JntArray q, qdot, qddot, in, out;
  KDL::Wrenches no_wrenches;
  KDL::JntSpaceInertiaMatrix mass, rotor_mass;
  Matrix forward_mass;
  Vector forward_rhs;
  Eigen::LLT<Matrix> forward_factor;
  Vector plus, minus, shifted;

  Scratch(const RobotModel& model, std::shared_ptr<const RobotModel::Impl> impl)
      : owner(std::move(impl)),
        dynamics(owner->chain, owner->gravity),
        rotor_dynamics(owner->rotor_chain, owner->gravity),
        inverse(owner->rotor_chain, owner->gravity),
        q(model.dof()),
        qdot(model.dof()),
        qddot(model.dof()),
        in(model.dof()),
        out(model.dof()),
        no_wrenches(owner->rotor_chain.getNrOfSegments(), KDL::Wrench::Zero()),
        mass(model.dof()),
        rotor_mass(model.dof()),
        forward_mass(model.dof(), model.dof()),
        forward_rhs(model.dof()),
        forward_factor(model.dof()),
        plus(model.dof()),
        minus(model.dof()),
        shifted(model.dof()) {}
};

RobotWorkspace::RobotWorkspace(const RobotModel& model)
    : scratch_(std::make_unique<Scratch>(model, model.shared_impl())) {}
RobotWorkspace::~RobotWorkspace() = default;
RobotWorkspace::RobotWorkspace(RobotWorkspace&&) noexcept = default;
RobotWorkspace& RobotWorkspace::operator=(RobotWorkspace&&) noexcept = default;

namespace {

void load(KDL::JntArray& target, ConstVectorRef source) {
  for (Index i = 0; i < source.size(); ++i) target(static_cast<unsigned>(i)) = source(i);
}

void check_dof(const char* what, const RobotModel& model, Index size) {
  if (size != model.dof())
    throw std::invalid_argument(fmt::format("{}: expected {} joint values, got {}", what, model.dof(), size));
}

void coriolis_into(const RobotModel& model, RobotWorkspace::Scratch& s, ConstVectorRef qdot, VectorRef c) {
  load(s.qdot, qdot);
  if (s.dynamics.JntToCoriolis(s.q, s.qdot, s.out) < 0) throw std::runtime_error("KDL: JntToCoriolis failed");
  for (int i = 0; i < model.dof(); ++i) c(i) = s.out(i);
}

}  // namespace

void mass_matrix(const RobotModel& model, RobotWorkspace& workspace, ConstVectorRef q, MatrixRef M) {
  check_dof("mass_matrix q", model, q.size());
  check_size("mass_matrix M", model.dof(), model.dof(), M);
  RobotWorkspace::Scratch& s = workspace.scratch();
  load(s.q, q);
  if (s.dynamics.JntToMass(s.q, s.mass) < 0) throw std::runtime_error("KDL: JntToMass failed");
  const int n = model.dof();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = s.mass(i, j);
  M.diagonal() += model.impl().rotor;
}

void coriolis_torque(const RobotModel& model, RobotWorkspace& workspace, ConstVectorRef q, ConstVectorRef qdot,
                     VectorRef c) {
  check_dof("coriolis_torque q", model, q.size());
  check_dof("coriolis_torque qdot", model, qdot.size());
  check_dof("coriolis_torque c", model, c.size());
  RobotWorkspace::Scratch& s = workspace.scratch();
  load(s.q, q);
  coriolis_into(model, s, qdot, c);
}

void coriolis_matrix(const RobotModel& model, RobotWorkspace& workspace, ConstVectorRef q, ConstVectorRef qdot,
                     MatrixRef C) {
  check_dof("coriolis_matrix q", model, q.size());
  check_dof("coriolis_matrix qdot", model, qdot.size());
  check_size("coriolis_matrix C", model.dof(), model.dof(), C);
  RobotWorkspace::Scratch& s = workspace.scratch();
  load(s.q, q);
  for (int j = 0; j < model.dof(); ++j) {
    s.shifted = qdot;
    s.shifted(j) += 1.0;
    coriolis_into(model, s, s.shifted, s.plus);
    s.shifted(j) -= 2.0;
    coriolis_into(model, s, s.shifted, s.minus);
    C.col(j) = 0.25 * (s.plus - s.minus);
  }
}

void gravity_torque(const RobotModel& model, RobotWorkspace& workspace, ConstVectorRef q, VectorRef g) {
  check_dof("gravity_torque q", model, q.size());
  check_dof("gravity_torque g", model, g.size());
  RobotWorkspace::Scratch& s = workspace.scratch();
  load(s.q, q);
  if (s.dynamics.JntToGravity(s.q, s.out) < 0) throw std::runtime_error("KDL: JntToGravity failed");
  for (int i = 0; i < model.dof(); ++i) g(i) = s.out(i);
}

void friction_torque(const RobotModel& model, ConstVectorRef qdot, VectorRef f, bool viscous_only) {
  check_dof("friction_torque qdot", model, qdot.size());
  check_dof("friction_torque f", model, f.size());
  for (int i = 0; i < model.dof(); ++i) {
    const LinkDescription& link = model.description().links[i];
    f(i) = link.viscous * qdot(i);
    if (viscous_only) continue;
    if (qdot(i) > 0.0) f(i) += link.coulomb_positive;
    if (qdot(i) < 0.0) f(i) += link.coulomb_negative;
  }
}

void smooth_friction_torque(const RobotModel& model, ConstVectorRef qdot, double smoothing, VectorRef f) {
  if (!(smoothing > 0.0)) {
    friction_torque(model, qdot, f);
    return;
  }
  check_dof("friction_torque qdot", model, qdot.size());
  check_dof("friction_torque f", model, f.size());
  for (int i = 0; i < model.dof(); ++i) {
    const LinkDescription& link = model.description().links[i];
    const double weight = std::tanh(std::abs(qdot(i)) / smoothing);
    f(i) = link.viscous * qdot(i);
    if (qdot(i) > 0.0) f(i) += weight * link.coulomb_positive;
    if (qdot(i) < 0.0) f(i) += weight * link.coulomb_negative;
  }
}

void inverse_dynamics(const RobotModel& model, RobotWorkspace& workspace, ConstVectorRef q, ConstVectorRef qdot,
                      ConstVectorRef qddot, VectorRef tau) {
  check_dof("inverse_dynamics q", model, q.size());
  check_dof("inverse_dynamics qdot", model, qdot.size());
  check_dof("inverse_dynamics qddot", model, qddot.size());
  check_dof("inverse_dynamics tau", model, tau.size());
  RobotWorkspace::Scratch& s = workspace.scratch();
  load(s.q, q);
  load(s.qdot, qdot);
  load(s.qddot, qddot);
  if (s.inverse.CartToJnt(s.q, s.qdot, s.qddot, s.no_wrenches, s.out) < 0)
    throw std::runtime_error("KDL: ChainIdSolver_RNE failed");
  for (int i = 0; i < model.dof(); ++i) tau(i) = s.out(i);
}

void forward_dynamics(const RobotModel& model, RobotWorkspace& workspace, ConstVectorRef q, ConstVectorRef qdot,
                      ConstVectorRef tau, VectorRef qddot) {
  check_dof("forward_dynamics q", model, q.size());
  check_dof("forward_dynamics qdot", model, qdot.size());
  check_dof("forward_dynamics tau", model, tau.size());
  check_dof("forward_dynamics qddot", model, qddot.size());
  RobotWorkspace::Scratch& s = workspace.scratch();
  const int n = model.dof();
  load(s.q, q);
  load(s.qdot, qdot);
  for (int i = 0; i < n; ++i) s.qddot(i) = 0.0;
  if (s.rotor_dynamics.JntToMass(s.q, s.rotor_mass) < 0) throw std::runtime_error("KDL: JntToMass failed");
  if (s.inverse.CartToJnt(s.q, s.qdot, s.qddot, s.no_wrenches, s.out) < 0)
    throw std::runtime_error("KDL: ChainIdSolver_RNE failed");
  for (int i = 0; i < n; ++i) {
    s.forward_rhs(i) = tau(i) - s.out(i);
    for (int j = 0; j < n; ++j) s.forward_mass(i, j) = s.rotor_mass(i, j);
  }
  s.forward_factor.compute(s.forward_mass);
  if (s.forward_factor.info() != Eigen::Success)
    throw std::runtime_error("forward dynamics: M(q) is not positive definite");
  s.forward_factor.solveInPlace(s.forward_rhs);
  qddot = s.forward_rhs;
}

}  // namespace dyra
