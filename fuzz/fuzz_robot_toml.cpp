// TOML robot models (DH tables): a model that loads is also turned into its KDL chain and its mass
// matrix and bias evaluated at q = 0, as dyra bounds and simulate do next.
#include "dyra/io/robot_file.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = dyra::fuzz::text_of(data, size);
  dyra::fuzz::expect_clear_outcome([&] {
    const dyra::RobotFile file = dyra::parse_robot_toml(text, "fuzz.toml");
    const dyra::RobotDescription robot = dyra::robot_with_file_payload(file);
    if (robot.dof() > 12) return;
    const dyra::RobotModel model(robot);
    dyra::RobotWorkspace ws(model);
    dyra::Matrix m(model.dof(), model.dof());
    dyra::mass_matrix(model, ws, dyra::Vector::Zero(robot.dof()), m);
  });
  return 0;
}
