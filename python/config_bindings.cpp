// dyra.Config (a TOML config with its overrides), dyra.load_config, and dyra.Model (a generalized
// plant from numpy arrays, held to a config's rules).

#include <fmt/format.h>

#include <string>
#include <vector>

#include "bindings.hpp"
#include "dyra/core/uncertainty.hpp"
#include "dyra/search/sweep.hpp"

namespace dyra::python {
namespace {

PlantModel make_plant_model(const Matrix& A11, const Matrix& B11, const Matrix& B13, const Matrix& C11,
                            const Matrix& C31, const std::vector<std::tuple<std::string, Index, Index, double>>& blocks,
                            const Matrix& K_D, std::optional<Matrix> D11, std::optional<Matrix> D13,
                            std::optional<Matrix> D31, std::optional<Matrix> K_A, std::optional<Matrix> K_B,
                            std::optional<Matrix> K_C) {
  GeneralizedPlant p;
  std::vector<double> radii;
  for (const auto& [name, rows, cols, radius] : blocks) {
    p.uncertainty.blocks.push_back({name, rows, cols});
    radii.push_back(radius);
  }
  check_structure(p.uncertainty);  // the config reader's rules for blocks
  const Index nw = p.uncertainty.rows(), nz = p.uncertainty.cols();
  p.A11 = A11, p.B11 = B11, p.B13 = B13, p.C11 = C11, p.C31 = C31;
  p.D11 = D11.value_or(Matrix::Zero(nz, nw));
  p.D13 = D13.value_or(Matrix::Zero(nz, B13.cols()));
  p.D31 = D31.value_or(Matrix::Zero(C31.rows(), nw));
  p.validate();
  Controller k;
  const Index nk = K_A ? K_A->rows() : 0;
  k.A = K_A.value_or(Matrix(0, 0));
  k.B = K_B.value_or(Matrix(nk, C31.rows()));
  k.C = K_C.value_or(Matrix(B13.cols(), nk));
  k.D = K_D;
  UncertaintyBounds bounds(std::move(radii));
  DualYoulaModel model(std::move(p), std::move(k));
  check_bounds(model.uncertainty(), bounds);
  check_well_posed(model, bounds);  // as a config's [[uncertainty.block]]
  return {std::move(model), std::move(bounds)};
}

}  // namespace

void bind_configs(py::module_& m) {
  py::class_<Config>(m, "Config", "A run configuration read from TOML, with its overrides applied")
      .def_readonly("path", &Config::path)
      .def_readonly("name", &Config::name)
      .def_readonly("hash", &Config::hash)
      .def_readonly("canonical", &Config::canonical)
      .def_property_readonly("model_type", [](const Config& c) { return std::string(to_string(c.model_type)); })
      .def_property_readonly("bounds", [](const Config& c) { return c.bounds.radius; })
      .def_property_readonly("block_names",
                             [](const Config& c) {
                               std::vector<std::string> names;
                               for (const UncertaintyBlock& b : c.uncertainty().blocks) names.push_back(b.name);
                               return names;
                             })
      .def(
          "with_value",
          [](const Config& c, const std::string& key, double value) {
            ParameterKey k{};
            if (!from_string(key, &k))
              throw ConfigError("key '" + key + "': expected a numeric config key, one of " +
                                name_list(ParameterKey{}));
            return c.with(k, value);
          },
          py::arg("key"), py::arg("value"), "This config with one parameter changed in memory (as --set would)");

  m.def("load_config", &load_config, py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
        "Reads a TOML config; overrides are TABLE.KEY=VALUE strings, as --set");

  py::class_<PlantModel>(m, "Model", "A generalized plant, its blocks with radii, and K0 in state space")
      .def(py::init(&make_plant_model), py::arg("A11"), py::arg("B11"), py::arg("B13"), py::arg("C11"), py::arg("C31"),
           py::arg("blocks"), py::arg("K_D"), py::arg("D11") = py::none(), py::arg("D13") = py::none(),
           py::arg("D31") = py::none(), py::arg("K_A") = py::none(), py::arg("K_B") = py::none(),
           py::arg("K_C") = py::none(),
           "blocks: a list of (name, rows, cols, radius); K0 is u = K_D y + K_C x_K, x_K' = K_A x_K + K_B y")
      .def_static(
          "from_config",
          [](const Config& c) {
            return PlantModel{c.make_model(), c.bounds};
          },
          py::arg("config"))
      .def_property_readonly("bounds", [](const PlantModel& p) { return p.bounds.radius; })
      .def_property_readonly("states", [](const PlantModel& p) { return p.model.states(); })
      .def_property_readonly("inputs", [](const PlantModel& p) { return p.model.inputs(); })
      .def_property_readonly("outputs", [](const PlantModel& p) { return p.model.outputs(); });
}

}  // namespace dyra::python
