#pragma once
// A model compiled by MuJoCo (libmujoco), owned: what the MJCF reader and the MuJoCo engine share
// (internal). MuJoCo's warnings go to the compiling thread's list instead of its MUJOCO_LOG.TXT in
// the working directory.

#include <mujoco/mujoco.h>

#include <memory>
#include <string>
#include <vector>

namespace dyra::mujoco {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

struct Compiled {
  ModelPtr model;                     // null when MuJoCo rejected the file
  std::string error;                  // MuJoCo's message when it did (one line)
  std::vector<std::string> warnings;  // what it said and compiled anyway
};

// The MJCF or URDF file at `path` (includes and meshes found from its directory).
Compiled compile_file(const std::string& path);
// Text in memory, under the file name `name` (it cannot include other files).
Compiled compile_text(const std::string& text, const std::string& name);

// MuJoCo's version, "2.2.2".
std::string version();

// The name of object `id` of `type`, or "<kind> #id" when it has none.
std::string name_of(const mjModel& m, int type, int id);

}  // namespace dyra::mujoco
