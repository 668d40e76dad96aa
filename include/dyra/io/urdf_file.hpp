#pragma once
// URDF chains: the arm between two links of a URDF's tree, with the joints off it frozen. Every
// error is a ConfigError naming the file, the link or joint, and what was expected.

#include <map>
#include <string>

#include "dyra/io/input_error.hpp"
#include "dyra/io/model_file.hpp"
#include "dyra/io/request_options.hpp"

namespace dyra {

// Which chain of a URDF's tree is the arm, and where the joints off it stand. The chain runs from
// `root` (default: the URDF's root) to `tip` (default: the end of the only moving chain; with several
// the error lists them). Joints off the chain are frozen at `freeze` (default 0) and their links are
// merged into the chain link they hang from, as fixed links are. Gravity is -9.81 along the root
// frame's z; the last link's frame (the payload offset's) is the last moving joint's.
struct UrdfChain {
  std::string root, tip;
  std::map<std::string, double> freeze;  // joint name -> value (rad or m)
  bool empty() const { return root.empty() && tip.empty() && freeze.empty(); }
};

// The arm of the URDF at `path`, or of URDF text in memory (`origin` names it in messages and in
// RobotFile::path).
RobotFile load_robot_urdf(const std::string& path, const UrdfChain& chain = {});
RobotFile parse_robot_urdf(const std::string& text, const std::string& origin, const UrdfChain& chain = {});

// "joint=value,joint=value" (the --freeze flag) as a UrdfChain::freeze map; `option` names the flag.
std::map<std::string, double> parse_freeze_list(const std::string& text, const std::string& option);

// --root, --tip and --freeze (root, tip, freeze): the chain options of every command that reads a model.
const RequestOptions<UrdfChain>& urdf_chain_options();

}  // namespace dyra
