// The dyra Python module: configs and models (from a TOML file or from numpy arrays), and the
// analyses as one call each, returning dicts whose keys and values are the CLI's JSON ones (the
// same field tables write both). The GIL is released while a run computes; errors become Python
// exceptions with the CLI's messages (ConfigError for a bad config, ValueError for a bad argument).
// One file per command group: bindings.cpp (what they share), config_bindings.cpp,
// analysis_bindings.cpp, robot_bindings.cpp.

#include "bindings.hpp"
#include "dyra/core/version.hpp"

PYBIND11_MODULE(dyra, m) {
  using namespace dyra;
  using namespace dyra::python;
  m.doc() = "dyra, the double-Youla robustness analyzer: gamma_S of S(Delta) and the Q it admits";
  m.attr("__version__") = version();
  py::register_exception<ConfigError>(m, "ConfigError", PyExc_ValueError);

  bind_configs(m);
  bind_analyses(m);
  bind_robot(m);
}
