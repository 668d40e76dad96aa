// Trajectory files (dyra bounds --trajectory, simulate, qstudy): the first byte picks dof = 1..6; a
// trajectory that loads is also evaluated at its start, middle and end.
#include "dyra/io/robot_file.hpp"
#include "dyra/robot/bounds.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int dof = 1 + data[0] % 6;
  const std::string text = dyra::fuzz::text_of(data + 1, size - 1);
  dyra::fuzz::expect_clear_outcome([&] {
    const dyra::SinusoidTrajectory t = dyra::parse_trajectory_toml(text, "fuzz.toml", dof);
    dyra::Vector q(dof), qdot(dof), qddot(dof);
    for (double s : {0.0, 0.5, 1.0}) t.at(s * t.duration, q, qdot, qddot);
  });
  return 0;
}
