#include "robot/mujoco_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <mutex>

namespace dyra::mujoco {

namespace {

thread_local std::vector<std::string>* collected = nullptr;

void collect_warning(const char* message) {
  if (collected) collected->push_back(message);
}

void install_warning_handler() {
  static std::once_flag once;
  std::call_once(once, [] { mju_user_warning = collect_warning; });
}

// MuJoCo's messages span lines ("Error: ...\nObject name = b, id = 1, line = 4"): one line.
std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

Compiled compile(const char* file, const mjVFS* vfs) {
  install_warning_handler();
  Compiled out;
  collected = &out.warnings;
  char error[2000] = "";
  out.model.reset(mj_loadXML(file, vfs, error, sizeof error));
  collected = nullptr;
  if (!out.model)
    out.error = one_line(error[0] ? error : "MuJoCo could not compile the file");
  else if (error[0])
    out.warnings.push_back(one_line(error));
  for (std::string& w : out.warnings) w = one_line(w);
  return out;
}

}  // namespace

Compiled compile_file(const std::string& path) { return compile(path.c_str(), nullptr); }

Compiled compile_text(const std::string& text, const std::string& name) {
  std::unique_ptr<mjVFS> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  struct Cleanup {
    mjVFS* vfs;
    ~Cleanup() { mj_deleteVFS(vfs); }
  } cleanup{vfs.get()};
  const bool made = mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(text.size())) == 0;
  const int file = made ? mj_findFileVFS(vfs.get(), name.c_str()) : -1;
  if (file >= 0) std::memcpy(vfs->filedata[file], text.data(), text.size());
  return compile(file >= 0 ? name.c_str() : "", vfs.get());
}

std::string version() {
  const int v = mj_version();
  return fmt::format("{}.{}.{}", v / 100, (v / 10) % 10, v % 10);
}

std::string name_of(const mjModel& m, int type, int id) {
  const char* name = mj_id2name(&m, type, id);
  if (name && name[0]) return name;
  const char* kind = type == mjOBJ_BODY     ? "body"
                     : type == mjOBJ_JOINT  ? "joint"
                     : type == mjOBJ_TENDON ? "tendon"
                                            : "object";
  return fmt::format("{} #{}", kind, id);
}

}  // namespace dyra::mujoco
