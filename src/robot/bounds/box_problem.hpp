#pragma once
// The proven bounds' problem on a box: the true robot and the controller's model as chains
// (Problem) and the per-scalar scratch of one box's evaluation (Evaluation, with its third-order
// twin for Taylor2), posed by poses(). Internal to the robot module.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <type_traits>
#include <vector>

#include "dyra/robot/bounds.hpp"
#include "robot/bounds/affine_arithmetic.hpp"
#include "robot/bounds/chain_dynamics.hpp"
#include "robot/bounds/interval.hpp"
#include "robot/bounds/robot_evaluator.hpp"
#include "robot/bounds/taylor_model.hpp"
#include "robot/bounds/third_order_mass.hpp"

namespace dyra::proven::box {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline RobotDescription without_inertia(const RobotDescription& robot) {
  RobotDescription unit = robot;
  for (LinkDescription& link : unit.links) {
    link.inertial = LinkInertial{};
    link.rotor_inertia = 0.0;
  }
  return unit;
}

// The true robot and the controller's model as chains, and what each bound searches over.
struct Problem {
  int n = 0;
  InnerLoop loop = InnerLoop::kAID;
  ChainData truth;
  std::optional<ChainData> unit, model;  // payload: a massless chain carrying a unit point mass; AID: M_hat's
  // AID whose model moves like the truth: the model's inertial parameters minus the truth's, so
  // M_hat - M, c_hat - c and g_hat - g come from one chain.
  std::optional<ChainData> difference;
  std::optional<PayloadRange> payload;
  Vector diagonal;
  std::vector<int> rows;
  std::vector<double> lower, upper;  // joint limits
  double lambda_floor = 0.0;         // proven lambda_min(M) >= it everywhere (mass_matrix_floor)
  bool payload_tensor = false;       // a payload on an all-revolute chain: payload_coriolis_tensor
  std::vector<int> mass_joints, state_joints;
  // Friction errors f_hat - f per joint: viscous, and Coulomb for q' > 0 and q' < 0.
  std::vector<double> viscous_error, coulomb_positive_error, coulomb_negative_error;
  const RobotDescription* truth_description = nullptr;
};

inline Problem make_problem(const RobotDescription& truth, const Estimate& estimate, const BoundsOptions& options,
                            const Vector& diagonal) {
  Problem pb;
  pb.n = truth.dof();
  pb.loop = estimate.loop;
  pb.truth_description = &truth;
  pb.diagonal = diagonal;
  pb.payload = estimate.payload;
  const Eigen::Vector3d offset = estimate.payload ? estimate.payload->offset : Eigen::Vector3d::Zero();
  pb.truth = proven::chain_data(truth, offset);
  if (estimate.payload) pb.unit = proven::chain_data(without_inertia(truth), offset);
  pb.payload_tensor =
      estimate.payload && std::all_of(truth.links.begin(), truth.links.end(),
                                      [](const LinkDescription& l) { return l.type == JointType::kRevolute; });
  if (estimate.model) pb.model = proven::chain_data(*estimate.model);
  if (pb.model && estimate.loop == InnerLoop::kAID && proven::same_kinematics(pb.truth, *pb.model))
    pb.difference = proven::inertia_difference(*pb.model, pb.truth);
  pb.rows = bounds_detail::all_or(options.psi_joints, pb.n);
  pb.lambda_floor = proven::mass_matrix_floor(pb.truth);  // the payload is a point mass >= 0
  // A revolute joint turning through more than a full turn: M, c and g are 2 pi-periodic in its
  // angle, so one period (a window just wider than 2 pi, from the lower limit) holds every value.
  const double period = next_up(2.0 * 3.141592653589793);  // > 2 pi (the double below pi, doubled)
  for (const LinkDescription& link : truth.links) {
    pb.lower.push_back(link.lower);
    const bool turns = link.type == JointType::kRevolute && link.upper - link.lower > period;
    pb.upper.push_back(turns ? add_up(link.lower, period) : link.upper);
  }
  // M and C do not depend on the first joint; g does not either when its axis is along gravity
  // (or it is prismatic). The estimate model's first joint must say the same.
  auto first_joint_free_of_gravity = [](const RobotDescription& r) {
    const LinkDescription& l = r.links.front();
    if (l.type == JointType::kPrismatic) return true;
    return (l.before_joint.linear() * l.axis).cross(r.gravity).squaredNorm() == 0.0;
  };
  // n_tilde has no gravity error at all when the loop cancels g exactly (g_hat = g) or n entirely.
  const bool no_gravity_error =
      !estimate.payload &&
      (estimate.loop == InnerLoop::kPFL || estimate.loop == InnerLoop::kSID || estimate.loop == InnerLoop::kGC);
  const bool gravity_free = no_gravity_error || (first_joint_free_of_gravity(truth) &&
                                                 (!estimate.model || first_joint_free_of_gravity(*estimate.model)));
  // Nor on the last joint when every chain's last body is symmetric about its axis (the boxes hold
  // it at 0).
  const auto free = [](const std::optional<ChainData>& c) { return !c || proven::last_joint_is_free(*c); };
  const int last =
      pb.n > 1 && proven::last_joint_is_free(pb.truth) && free(pb.unit) && free(pb.model) && free(pb.difference)
          ? pb.n - 1
          : -1;
  for (int j = 0; j < pb.n; ++j) {
    if (j == last) continue;
    if (j > 0) pb.mass_joints.push_back(j);
    if (j > 0 || !gravity_free) pb.state_joints.push_back(j);
  }
  const bool compensated = estimate.payload.has_value() || estimate.loop == InnerLoop::kPFL;
  for (int i = 0; i < pb.n; ++i) {
    const LinkDescription& l = truth.links[i];
    double v = 0.0, cp = 0.0, cn = 0.0;
    if (!compensated) {
      double vh = 0.0, cph = 0.0, cnh = 0.0;
      if (estimate.model) {
        const LinkDescription& e = estimate.model->links[i];
        vh = e.viscous;
        cph = e.coulomb_positive;
        cnh = e.coulomb_negative;
      }
      v = vh - l.viscous;
      cp = cph - l.coulomb_positive;
      cn = cnh - l.coulomb_negative;
    }
    pb.viscous_error.push_back(v);
    pb.coulomb_positive_error.push_back(cp);
    pb.coulomb_negative_error.push_back(cn);
  }
  return pb;
}

template <class T>
struct Evaluation;

// A second-order evaluation's third-order twin: its coordinates lifted (when masses() could), the
// chain posed there, and the payload's kinematics; M, Gamma and g_unit are computed in it and
// lowered back.
struct ThirdOrder {
  ThirdOrderCoordinates coordinates;
  std::unique_ptr<Evaluation<Taylor3>> ev;
  bool posed = false;         // by the last masses()
  bool model_posed = false;   // the estimate model's chain too
  std::vector<Taylor3> qdot;  // q' lifted (coriolis_errors)
  explicit ThirdOrder(int n);
  ~ThirdOrder();
};

template <class T>
struct Evaluation {
  ChainScratch<T> truth, model;
  std::vector<T> q, s, c, qdot, zero, M, Mhat, E, g, ghat, cor, corhat, n_tilde, slope;
  std::vector<Vec3<T>> axis, jacobian, shift, base_axis, base_jacobian;  // payload_jacobian's
  std::unique_ptr<ThirdOrder> third;                                     // Taylor2's
  explicit Evaluation(int n)
      : truth(n),
        model(n),
        q(n),
        s(n),
        c(n),
        qdot(n, T(0.0)),
        zero(n, T(0.0)),
        M(n * n),
        Mhat(n * n),
        E(n * n),
        g(n),
        ghat(n),
        cor(n),
        corhat(n),
        n_tilde(n),
        slope(n),
        axis(n),
        jacobian(n),
        shift(n),
        base_axis(n),
        base_jacobian(n) {
    if constexpr (std::is_same_v<T, Taylor2>) third = std::make_unique<ThirdOrder>(n);
  }
};

inline ThirdOrder::ThirdOrder(int n) : coordinates(n), ev(std::make_unique<Evaluation<Taylor3>>(n)), qdot(n) {}
inline ThirdOrder::~ThirdOrder() = default;

template <class T>
void sines(const std::vector<T>& q, std::vector<T>& s, std::vector<T>& c) {
  for (std::size_t i = 0; i < q.size(); ++i) proven::sin_cos(q[i], &s[i], &c[i]);
}

// The link poses of the truth (and of the estimate model) at ev.s, ev.c.
template <class T>
void poses(const Problem& pb, Evaluation<T>& ev) {
  proven::chain_poses(pb.truth, ev.q.data(), ev.s.data(), ev.c.data(), ev.truth);
  if (pb.model && !pb.difference) proven::chain_poses(*pb.model, ev.q.data(), ev.s.data(), ev.c.data(), ev.model);
}

}  // namespace dyra::proven::box
