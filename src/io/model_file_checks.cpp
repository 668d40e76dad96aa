#include "io/model_file_checks.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "dyra/io/input_file.hpp"

namespace dyra {

namespace model_file_checks {

std::string read_text(const std::string& path) { return read_text_file(path, "robot model or trajectory file"); }

void check_robot(const std::string& path, const RobotDescription& robot) {
  if (const int ch = first_control_character(robot.name); ch >= 0)
    throw ConfigError(fmt::format("{}: robot name '{}' has a control character (code {}); expected one line", path,
                                  printable(robot.name), ch));
  std::string error;
  if (!robot.IsValid(&error)) throw ConfigError(fmt::format("{}: {}", path, error));
}

LinkInertial moved_inertial(const LinkInertial& part, const Eigen::Isometry3d& pose) {
  LinkInertial out;
  out.mass = part.mass;
  out.com = pose * part.com;
  out.inertia = pose.linear() * part.inertia * pose.linear().transpose();
  return out;
}

std::string name_list_of(const std::vector<std::string>& names, std::size_t most) {
  std::vector<std::string> shown;
  for (const auto& n : names) {
    if (shown.size() == most) {
      shown.push_back(fmt::format("... ({} in all)", names.size()));
      break;
    }
    shown.push_back(fmt::format("'{}'", n));
  }
  return fmt::format("{}", fmt::join(shown, ", "));
}

}  // namespace model_file_checks

}  // namespace dyra
