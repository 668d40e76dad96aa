#include "dyra/robot/robot_plant.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace dyra {

RobotPlant::RobotPlant(const RobotModel& truth, const InverseDynamicsLaw& law, double coulomb_smoothing)
    : truth_(truth), law_(law), smoothing_(coulomb_smoothing), truth_ws_(truth), law_ws_(law.make_workspace()) {
  if (law.dof() != truth.dof())
    throw std::invalid_argument(
        fmt::format("robot plant: the inner loop has {} joints, the robot {}", law.dof(), truth.dof()));
  const int n = truth.dof();
  lower_.resize(n);
  upper_.resize(n);
  bool any = false;
  for (int i = 0; i < n; ++i) {
    const LinkDescription& link = truth.description().links[i];
    lower_(i) = link.continuous ? -std::numeric_limits<double>::infinity() : link.lower;
    upper_(i) = link.continuous ? std::numeric_limits<double>::infinity() : link.upper;
    any = any || link.lower < link.upper;
  }
  // A model without limits (all lower = upper = 0) has no joint range to check.
  if (!any) lower_.resize(0), upper_.resize(0);
  for (int i = 0; i < lower_.size(); ++i)
    if (!(lower_(i) < upper_(i))) {
      lower_(i) = -std::numeric_limits<double>::infinity();
      upper_(i) = std::numeric_limits<double>::infinity();
    }
  friction_.setZero(n);
  net_.setZero(n);
}

void RobotPlant::actuate(ConstVectorRef x, ConstVectorRef u, VectorRef held) {
  const int n = truth_.dof();
  law_.torque(law_ws_, x.head(n), x.tail(n), u, held);
}

void RobotPlant::derivative(ConstVectorRef x, ConstVectorRef held, VectorRef xdot) {
  const int n = truth_.dof();
  smooth_friction_torque(truth_, x.tail(n), smoothing_, friction_);
  net_ = held - friction_;
  xdot.head(n) = x.tail(n);
  forward_dynamics(truth_, truth_ws_, x.head(n), x.tail(n), net_, xdot.tail(n));
}

}  // namespace dyra
