// URDF robot models: graph checks, chain extraction, fixed-link merging, and the KDL model built
// from a URDF that loads.
#include "dyra/io/robot_file.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = dyra::fuzz::text_of(data, size);
  dyra::fuzz::expect_clear_outcome([&] {
    const dyra::RobotFile file = dyra::parse_robot_urdf(text, "fuzz.urdf");
    if (file.robot.dof() > 12) return;
    const dyra::RobotModel model(file.robot);
    dyra::RobotWorkspace ws(model);
    dyra::Matrix m(model.dof(), model.dof());
    dyra::mass_matrix(model, ws, dyra::Vector::Zero(file.robot.dof()), m);
  });
  return 0;
}
