#include "dyra/io/config.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "dyra/io/input_file.hpp"

namespace dyra {

namespace {

const std::map<std::string, std::set<std::string>>& schema() {
  static const std::map<std::string, std::set<std::string>> keys = {
      {"model", {"name", "type", "dof", "structure", "psi_joints", "psi_velocities"}},
      {"plant", {"A11", "B11", "B13", "C11", "D11", "D13", "C31", "D31"}},
      {"uncertainty", {"alpha_M", "alpha_Psi", "block", "scale", "source", "source_model", "source_hash"}},
      {"controller", {"type", "Kp", "Kd", "Kff", "tau", "A", "B", "C", "D", "FG", "FK"}},
      {"sampling", {"p", "delta", "samples", "seed", "method", "stop_at_first_unstable"}},
      {"hinf", {"tolerance", "stability_margin"}},
      {"sweep", {"axis", "warm_start", "refine", "certify"}},
  };
  return keys;
}

std::string describe(const toml::node& node) {
  std::ostringstream out;
  if (auto* s = node.as_string()) {
    out << '"' << s->get() << '"';
  } else if (node.is_table()) {
    out << "a table";
  } else {
    node.visit([&](auto&& n) { out << n; });
  }
  return out.str();
}

class Reader {
 public:
  Reader(toml::table& root, std::string origin, std::set<std::string> overridden)
      : root_(root), origin_(std::move(origin)), overridden_(std::move(overridden)) {}

  [[noreturn]] void fail(const std::string& key, const toml::node* value, const std::string& expected) const {
    const std::string where = overridden_.count(key) ? " (set by --set)" : "";
    if (value) {
      throw ConfigError(
          fmt::format("{}: key '{}'{} = {}: expected {}", origin_, key, where, describe(*value), expected));
    }
    throw ConfigError(fmt::format("{}: key '{}'{}: expected {}", origin_, key, where, expected));
  }

  const toml::node* find(const std::string& key) const { return root_.at_path(key).node(); }

  double number(const std::string& key, std::optional<double> fallback, const char* expected = "a number") const {
    const toml::node* node = find(key);
    if (!node) {
      if (fallback) return *fallback;
      fail(key, nullptr, std::string(expected) + " (required)");
    }
    if (auto v = node->value<double>(); v && node->is_number()) {
      if (!std::isfinite(*v)) fail(key, node, expected);
      return *v;
    }
    fail(key, node, expected);
  }

  std::int64_t integer(const std::string& key, std::optional<std::int64_t> fallback, const char* expected) const {
    const toml::node* node = find(key);
    if (!node) {
      if (fallback) return *fallback;
      fail(key, nullptr, std::string(expected) + " (required)");
    }
    if (auto* i = node->as_integer()) return i->get();
    if (auto* f = node->as_floating_point()) {
      const double v = f->get();
      if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 9e15) return static_cast<std::int64_t>(v);
    }
    fail(key, node, expected);
  }

  std::string string(const std::string& key, const std::string& fallback) const {
    const toml::node* node = find(key);
    if (!node) return fallback;
    if (auto* s = node->as_string()) return s->get();
    fail(key, node, "a string");
  }

  bool boolean(const std::string& key, bool fallback) const {
    const toml::node* node = find(key);
    if (!node) return fallback;
    if (auto* b = node->as_boolean()) return b->get();
    fail(key, node, "true or false");
  }

  // A scalar (same gain on every joint) or a list of `dof` numbers.
  Vector per_joint(const std::string& key, int dof, std::optional<double> fallback) const {
    const toml::node* node = find(key);
    if (!node) {
      if (!fallback) fail(key, nullptr, "a number or a list of one number per joint (required)");
      return Vector::Constant(dof, *fallback);
    }
    if (node->is_number()) return Vector::Constant(dof, number(key, std::nullopt));
    if (auto* arr = node->as_array()) {
      if (static_cast<int>(arr->size()) != dof)
        fail(key, node, fmt::format("a list of {} numbers (one per joint), got {}", dof, arr->size()));
      Vector v(dof);
      for (int i = 0; i < dof; ++i) {
        const toml::node& e = *arr->get(i);
        auto x = e.value<double>();
        if (!e.is_number() || !x || !std::isfinite(*x)) fail(key, node, "finite numbers");
        v(i) = *x;
      }
      return v;
    }
    fail(key, node, "a number or a list of one number per joint");
  }

  std::vector<int> joints(const std::string& key, int dof) const {
    const toml::node* node = find(key);
    if (!node) return {};
    auto* arr = node->as_array();
    if (!arr || arr->empty()) fail(key, node, fmt::format("a non-empty list of joint numbers 1..{}", dof));
    std::vector<int> out;
    std::set<int> seen;
    for (const toml::node& e : *arr) {
      auto* i = e.as_integer();
      if (!i || i->get() < 1 || i->get() > dof || !seen.insert(static_cast<int>(i->get())).second)
        fail(key, node, fmt::format("distinct joint numbers in 1..{}", dof));
      out.push_back(static_cast<int>(i->get()) - 1);
    }
    return out;
  }

  // A matrix as a list of rows; rows x cols when those are >= 0.
  std::optional<Matrix> matrix(const std::string& key, Index rows, Index cols) const {
    const toml::node* node = find(key);
    if (!node) return std::nullopt;
    const std::string shape = fmt::format("a {}x{} matrix as a list of {} rows of {} numbers", rows, cols, rows, cols);
    auto* arr = node->as_array();
    if (!arr) fail(key, node, shape);
    if (static_cast<Index>(arr->size()) != rows) fail(key, node, shape + fmt::format(", got {} rows", arr->size()));
    Matrix m(rows, cols);
    for (Index i = 0; i < rows; ++i) {
      auto* row = arr->get(static_cast<std::size_t>(i))->as_array();
      if (!row || static_cast<Index>(row->size()) != cols)
        fail(key, node, shape + fmt::format(", row {} differs", i + 1));
      for (Index j = 0; j < cols; ++j) {
        const toml::node& e = *row->get(static_cast<std::size_t>(j));
        auto x = e.value<double>();
        if (!e.is_number() || !x || !std::isfinite(*x))
          fail(key, node, shape + fmt::format(", entry ({}, {}) is not a finite number", i + 1, j + 1));
        m(i, j) = *x;
      }
    }
    return m;
  }

  // Rows of a matrix without knowing its size in advance.
  Index rows_of(const std::string& key) const {
    const toml::node* node = find(key);
    auto* arr = node ? node->as_array() : nullptr;
    return arr ? static_cast<Index>(arr->size()) : -1;
  }

  // Columns of a matrix's first row, or -1.
  Index cols_of(const std::string& key) const {
    const toml::node* node = find(key);
    auto* arr = node ? node->as_array() : nullptr;
    auto* row = arr && !arr->empty() ? arr->get(0)->as_array() : nullptr;
    return row ? static_cast<Index>(row->size()) : -1;
  }

  void check_unknown_keys() const {
    for (auto&& [table_key, node] : root_) {
      const std::string table(table_key.str());
      auto it = schema().find(table);
      if (it == schema().end()) {
        throw ConfigError(
            fmt::format("{}: unknown table or key '{}': expected one of [model], [plant], [uncertainty], "
                        "[controller], [sampling], [hinf], [sweep]",
                        origin_, table));
      }
      auto* tbl = node.as_table();
      if (!tbl) fail(table, &node, "a table");
      for (auto&& [key, value] : *tbl) {
        const std::string k(key.str());
        if (!it->second.count(k)) {
          std::string allowed;
          for (const auto& a : it->second) allowed += (allowed.empty() ? "" : ", ") + a;
          throw ConfigError(fmt::format("{}: unknown key '{}.{}': expected one of {}", origin_, table, k, allowed));
        }
      }
    }
  }

 private:
  toml::table& root_;
  std::string origin_;
  std::set<std::string> overridden_;
};

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

void apply_override(toml::table& root, const std::string& assignment, const std::string& origin,
                    std::set<std::string>& overridden) {
  if (const int ch = first_control_character(assignment); ch >= 0)
    throw ConfigError(fmt::format("--set '{}': a control character (code {}); expected one line KEY=VALUE",
                                  printable(assignment), ch));
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(fmt::format("--set '{}': expected KEY=VALUE, e.g. uncertainty.alpha_M=0.5", assignment));
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  const auto dot = key.find('.');
  if (dot == std::string::npos || key.find('.', dot + 1) != std::string::npos)
    throw ConfigError(fmt::format("--set '{}': key '{}' must be TABLE.KEY, e.g. controller.Kp", assignment, key));
  const std::string table = key.substr(0, dot), name = key.substr(dot + 1);
  auto it = schema().find(table);
  if (it == schema().end() || !it->second.count(name))
    throw ConfigError(fmt::format("--set '{}': unknown key '{}' (config {})", assignment, key, origin));
  toml::table parsed;
  try {
    parsed = toml::parse("value = " + text);
    if (parsed.size() != 1) throw ConfigError(fmt::format("--set '{}': expected one value after '='", assignment));
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
    parsed.insert("value", text);  // a bare word: the string itself
  }
  if (!root.contains(table)) root.insert(table, toml::table{});
  auto* tbl = root[table].as_table();
  if (!tbl) throw ConfigError(fmt::format("{}: '{}' is not a table", origin, table));
  tbl->insert_or_assign(name, *parsed.get("value"));
  overridden.insert(key);
}

// [[uncertainty.block]] and [plant] of a generalized plant: sizes from the blocks (w, z), A11 (x),
// B13 (u) and C31 (y); D11, D13 and D31 default to zero.
void read_generalized_plant(const Reader& r, Config& c) {
  const toml::node* blocks_node = r.find("uncertainty.block");
  const toml::array* list = blocks_node ? blocks_node->as_array() : nullptr;
  const char* help = "a non-empty array of [[uncertainty.block]] tables with name, rows, cols and radius";
  if (!list || list->empty()) r.fail("uncertainty.block", blocks_node, std::string(help) + " (required)");
  GeneralizedPlant& p = c.general_plant;
  std::vector<double> radii;
  std::set<std::string> names;
  for (std::size_t k = 0; k < list->size(); ++k) {
    const std::string prefix = fmt::format("uncertainty.block[{}]", k + 1);
    const toml::table* t = list->get(k)->as_table();
    if (!t) r.fail(prefix, list->get(k), help);
    for (auto&& [key, value] : *t) {
      const std::string name(key.str());
      if (name != "name" && name != "rows" && name != "cols" && name != "radius")
        r.fail(prefix + "." + name, &value, "only name, rows, cols and radius in a block");
    }
    UncertaintyBlock block;
    const toml::node* name = t->get("name");
    if (!name || !name->as_string() || !is_block_name(name->as_string()->get()))
      r.fail(prefix + ".name", name, "a name of letters, digits and _ (it names the block's radius, alpha_<name>)");
    block.name = name->as_string()->get();
    if (!names.insert(block.name).second) r.fail(prefix + ".name", name, "a name no other block has");
    auto size_of = [&](const char* key) {
      const toml::node* v = t->get(key);
      if (!v || !v->as_integer() || v->as_integer()->get() < 1 || v->as_integer()->get() > kMaxBlockSize)
        r.fail(prefix + "." + key, v, fmt::format("an integer 1..{}", kMaxBlockSize));
      return static_cast<Index>(v->as_integer()->get());
    };
    block.rows = size_of("rows");
    block.cols = size_of("cols");
    const toml::node* radius = t->get("radius");
    auto value = radius ? radius->value<double>() : std::nullopt;
    if (!radius || !radius->is_number() || !value || !std::isfinite(*value) || *value < 0)
      r.fail(prefix + ".radius", radius, "a number >= 0 (the bound on the block's spectral norm)");
    p.uncertainty.blocks.push_back(block);
    radii.push_back(*value);
  }
  c.bounds = UncertaintyBounds(std::move(radii));

  const Index nw = p.uncertainty.rows(), nz = p.uncertainty.cols();
  const Index nx = r.rows_of("plant.A11");
  if (nx < 1 || nx > 256) r.fail("plant.A11", r.find("plant.A11"), "a square matrix of 1..256 rows (required)");
  const Index nu = r.cols_of("plant.B13");
  if (nu < 1) r.fail("plant.B13", r.find("plant.B13"), fmt::format("a {}x(number of controls) matrix (required)", nx));
  const Index ny = r.rows_of("plant.C31");
  if (ny < 1)
    r.fail("plant.C31", r.find("plant.C31"), fmt::format("a (number of measurements)x{} matrix (required)", nx));
  auto required = [&](const char* key, Index rows, Index cols) {
    auto m = r.matrix(key, rows, cols);
    if (!m) r.fail(key, nullptr, fmt::format("a {}x{} matrix (required)", rows, cols));
    return *m;
  };
  p.A11 = required("plant.A11", nx, nx);
  p.B11 = required("plant.B11", nx, nw);  // w: the blocks' rows
  p.B13 = required("plant.B13", nx, nu);
  p.C11 = required("plant.C11", nz, nx);  // z: the blocks' columns
  p.D11 = r.matrix("plant.D11", nz, nw).value_or(Matrix::Zero(nz, nw));
  p.D13 = r.matrix("plant.D13", nz, nu).value_or(Matrix::Zero(nz, nu));
  p.C31 = required("plant.C31", ny, nx);
  p.D31 = r.matrix("plant.D31", ny, nw).value_or(Matrix::Zero(ny, nw));
  p.validate();
}

// A generalized plant is checked when it is read: K0 must stabilize it (make_model), and no block
// may make w = Delta z ill-posed at its radius.
void check_generalized_loop(const Config& c) {
  const DualYoulaModel model = c.make_model();
  try {
    check_well_posed(model, c.bounds);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(fmt::format("{}: uncertainty.{}", c.path, e.what()));
  }
}

Config build_config(toml::table& root, const std::string& origin, const std::vector<std::string>& overrides) {
  std::set<std::string> overridden;
  for (const auto& o : overrides) apply_override(root, o, origin, overridden);
  Reader r(root, origin, overridden);
  r.check_unknown_keys();

  Config c;
  c.path = origin;
  c.name = r.string("model.name", "");
  // The name goes into CSV headers and tables: a control character could forge a line there.
  if (first_control_character(c.name) >= 0)
    r.fail("model.name", nullptr, "a name without control characters (newline, tab, ...)");
  const std::string model_type = r.string("model.type", "manipulator");
  if (!from_string(model_type, &c.model_type)) r.fail("model.type", r.find("model.type"), name_list(ModelType{}));
  const bool general = c.model_type == ModelType::kGeneralizedPlant;
  if (general) {
    for (const char* k : {"model.dof", "model.structure", "model.psi_joints", "model.psi_velocities",
                          "uncertainty.alpha_M", "uncertainty.alpha_Psi"})
      if (r.find(k))
        r.fail(k, r.find(k),
               "no manipulator keys when model.type = \"generalized_plant\" (give [plant] and [[uncertainty.block]])");
    read_generalized_plant(r, c);
  } else {
    for (const char* k : {"plant", "uncertainty.block"})
      if (r.find(k)) r.fail(k, r.find(k), "model.type = \"generalized_plant\" for a [plant] or [[uncertainty.block]]");
    const std::int64_t dof = r.integer("model.dof", std::nullopt, "an integer 1..64");
    if (dof < 1 || dof > 64) r.fail("model.dof", r.find("model.dof"), "an integer 1..64");
    c.plant.dof = static_cast<int>(dof);
    const std::string structure = r.string("model.structure", "revolute");
    if (!from_string(structure, &c.plant.structure))
      r.fail("model.structure", r.find("model.structure"), name_list(Structure{}));
    c.plant.psi_joints = r.joints("model.psi_joints", c.plant.dof);
    c.plant.psi_velocities = r.joints("model.psi_velocities", c.plant.dof);
    const double alpha_M = r.number("uncertainty.alpha_M", std::nullopt, "a number >= 0");
    if (alpha_M < 0) r.fail("uncertainty.alpha_M", r.find("uncertainty.alpha_M"), "a number >= 0");
    const double alpha_Psi = r.number("uncertainty.alpha_Psi", std::nullopt, "a number >= 0");
    if (alpha_Psi < 0) r.fail("uncertainty.alpha_Psi", r.find("uncertainty.alpha_Psi"), "a number >= 0");
    c.bounds = UncertaintyBounds{alpha_M, alpha_Psi};
  }
  c.bound_scale = r.number("uncertainty.scale", 1.0, "a number >= 0 (it multiplies every bound)");
  if (!(c.bound_scale >= 0))
    r.fail("uncertainty.scale", r.find("uncertainty.scale"), "a number >= 0 (it multiplies every bound)");
  if (c.bound_scale != 1.0) c.bounds = c.bounds.scaled(c.bound_scale);
  c.radii_source = r.string("uncertainty.source", "given");
  if (c.radii_source != "proven" && c.radii_source != "searched" && c.radii_source != "given")
    r.fail("uncertainty.source", r.find("uncertainty.source"), "\"proven\", \"searched\" or \"given\"");
  c.radii_model = r.string("uncertainty.source_model", "");
  c.radii_model_hash = r.string("uncertainty.source_hash", "");
  if (c.radii_source != "given" && (general || c.radii_model.empty()))
    r.fail("uncertainty.source", r.find("uncertainty.source"),
           general ? "\"given\" for a generalized plant" : "uncertainty.source_model beside it (the robot model)");
  // Radii changed here are no longer what the model gave: a proven pair scaled down, or either one
  // set, is the user's.
  if (overridden.count("uncertainty.alpha_M") || overridden.count("uncertainty.alpha_Psi") || c.bound_scale < 1.0)
    c.radii_source = "given";

  // Sizes of u, y and the plant state: the manipulator's (n, 5n, 2n) or the [plant] matrices'.
  const int n = general ? static_cast<int>(c.general_plant.controls()) : c.plant.dof;
  const Index ny = general ? c.general_plant.measurements() : 5 * n;
  const Index nx = general ? c.general_plant.states() : 2 * n;
  const std::string type = r.string("controller.type", general ? "state_space" : "pd");
  if (!from_string(type, &c.controller_type))
    r.fail("controller.type", r.find("controller.type"), name_list(ControllerType{}));
  const char* pd_only[] = {"controller.Kp", "controller.Kd", "controller.Kff", "controller.tau"};
  const char* ss_only[] = {"controller.A", "controller.B", "controller.C", "controller.D"};
  if (general && c.controller_type != ControllerType::kStateSpace)
    r.fail("controller.type", r.find("controller.type"),
           "\"state_space\" for a generalized plant (a PD needs the manipulator's measurements)");
  if (c.controller_type == ControllerType::kStateSpace) {
    for (const char* k : pd_only)
      if (r.find(k)) r.fail(k, r.find(k), "no gains when controller.type = \"state_space\" (give A, B, C, D)");
    const Index nk = std::max<Index>(0, r.rows_of("controller.A"));
    c.controller.A = r.matrix("controller.A", nk, nk).value_or(Matrix(0, 0));
    c.controller.B = Matrix(0, ny);
    c.controller.C = Matrix(n, 0);
    if (nk > 0) {
      auto b = r.matrix("controller.B", nk, ny);
      if (!b) r.fail("controller.B", nullptr, fmt::format("a {}x{} matrix (required with A)", nk, ny));
      auto cm = r.matrix("controller.C", n, nk);
      if (!cm) r.fail("controller.C", nullptr, fmt::format("a {}x{} matrix (required with A)", n, nk));
      c.controller.B = *b;
      c.controller.C = *cm;
    }
    if (nk == 0) {
      for (const char* k : {"controller.B", "controller.C"})
        if (r.find(k)) r.fail(k, r.find(k), "no B or C without a state matrix A");
    }
    auto d = r.matrix("controller.D", n, ny);
    if (!d) r.fail("controller.D", nullptr, fmt::format("a {}x{} matrix (required)", n, ny));
    c.controller.D = *d;
  } else {
    for (const char* k : ss_only)
      if (r.find(k)) r.fail(k, r.find(k), "no state-space matrices when controller.type is a PD (use \"state_space\")");
    c.gains.Kp = r.per_joint("controller.Kp", n, std::nullopt);
    c.gains.Kd = r.per_joint("controller.Kd", n, std::nullopt);
    c.gains.Kff = r.per_joint("controller.Kff", n, 0.0);
    if (c.controller_type == ControllerType::kPdFiltered) {
      c.tau = r.number("controller.tau", std::nullopt, "a time constant > 0 in seconds");
      if (!(c.tau > 0)) r.fail("controller.tau", r.find("controller.tau"), "a time constant > 0 in seconds");
      c.controller = make_filtered_pd(c.gains, c.tau);
    } else {
      if (r.find("controller.tau"))
        r.fail("controller.tau", r.find("controller.tau"), "tau only with type = \"pd_filtered\"");
      c.controller = make_pd(c.gains);
    }
  }
  c.FG = r.matrix("controller.FG", n, nx);
  const Index nk = c.controller.states();
  if (r.find("controller.FK") && nk == 0)
    r.fail("controller.FK", r.find("controller.FK"), "no FK for a static controller");
  c.FK = r.matrix("controller.FK", ny, nk);

  c.monte_carlo.p = r.number("sampling.p", 0.9999, "a probability 0 < p < 1");
  if (!(c.monte_carlo.p > 0 && c.monte_carlo.p < 1))
    r.fail("sampling.p", r.find("sampling.p"), "a probability 0 < p < 1");
  c.monte_carlo.delta = r.number("sampling.delta", 1e-4, "a number 0 < delta < 1");
  if (!(c.monte_carlo.delta > 0 && c.monte_carlo.delta < 1))
    r.fail("sampling.delta", r.find("sampling.delta"), "a number 0 < delta < 1");
  const std::int64_t samples = r.integer("sampling.samples", 0, "an integer 1 to 2^40");
  if (samples < 0 || (r.find("sampling.samples") && samples < 1) || static_cast<std::uint64_t>(samples) > kMaxSamples)
    r.fail("sampling.samples", r.find("sampling.samples"), "an integer 1 to 2^40 (as --samples)");
  c.monte_carlo.samples = static_cast<std::uint64_t>(samples);
  const std::int64_t seed = r.integer("sampling.seed", 1, "an integer >= 0");
  if (seed < 0) r.fail("sampling.seed", r.find("sampling.seed"), "an integer >= 0");
  c.monte_carlo.seed = static_cast<std::uint64_t>(seed);
  const std::string method = r.string("sampling.method", "certified");
  if (!from_string(method, &c.monte_carlo.method))
    r.fail("sampling.method", r.find("sampling.method"), name_list(MonteCarloMethod{}));
  c.monte_carlo.stop_at_first_unstable = r.boolean("sampling.stop_at_first_unstable", false);
  c.monte_carlo.hinf.tolerance = r.number("hinf.tolerance", 1e-8, "a number 0 < tolerance < 0.1");
  c.monte_carlo.hinf.stability_margin = r.number("hinf.stability_margin", 1e-10, "a number 0 <= margin < 1e-2");
  std::string error;
  if (!c.monte_carlo.hinf.IsValid(&error)) throw ConfigError(fmt::format("{}: {}", origin, error));

  c.sweep_warm_start = r.boolean("sweep.warm_start", true);
  c.sweep_refine = r.boolean("sweep.refine", false);
  c.sweep_certify = r.boolean("sweep.certify", false);
  if (const toml::node* axes = r.find("sweep.axis")) {
    const toml::array* list = axes->as_array();
    if (!list || list->empty()) r.fail("sweep.axis", axes, "a non-empty array of [[sweep.axis]] tables");
    std::set<std::string> seen;
    for (std::size_t k = 0; k < list->size(); ++k) {
      const std::string prefix = fmt::format("sweep.axis[{}]", k + 1);
      const toml::table* t = list->get(k)->as_table();
      if (!t) r.fail(prefix, list->get(k), "a table with key and from/to/steps or values");
      for (auto&& [name, value] : *t) {
        const std::string n(name.str());
        if (n != "key" && n != "from" && n != "to" && n != "steps" && n != "scale" && n != "values")
          throw ConfigError(fmt::format("{}: unknown key '{}.{}': expected key, from, to, steps, scale or values",
                                        origin, prefix, n));
      }
      auto sub = [&](const char* name) { return t->get(name); };
      const toml::node* key_node = sub("key");
      SweepAxis axis;
      const std::string key_help = "one of " + name_list(ParameterKey{});
      if (!key_node || !key_node->as_string() || !from_string(key_node->as_string()->get(), &axis.key))
        r.fail(prefix + ".key", key_node, key_help);
      if (!seen.insert(to_string(axis.key)).second) r.fail(prefix + ".key", key_node, "each key on one axis only");
      if (is_gain(axis.key) && c.controller_type == ControllerType::kStateSpace)
        r.fail(prefix + ".key", key_node,
               "an uncertainty key: controller axes need controller.type \"pd\" or \"pd_filtered\"");
      if (general && (axis.key == ParameterKey::kAlphaM || axis.key == ParameterKey::kAlphaPsi))
        r.fail(prefix + ".key", key_node,
               "uncertainty.scale or a controller key: a generalized plant's blocks have no alpha_M, alpha_Psi");
      if (axis.key == ParameterKey::kTau && c.controller_type != ControllerType::kPdFiltered)
        r.fail(prefix + ".key", key_node, "a tau axis needs controller.type \"pd_filtered\"");
      const std::string scale = sub("scale") && sub("scale")->as_string() ? sub("scale")->as_string()->get()
                                                                          : std::string(sub("scale") ? "?" : "linear");
      if (scale != "linear" && scale != "log") r.fail(prefix + ".scale", sub("scale"), "\"linear\" or \"log\"");
      axis.logarithmic = scale == "log";
      if (const toml::node* values = sub("values")) {
        if (sub("from") || sub("to") || sub("steps"))
          r.fail(prefix + ".values", values, "either values or from/to/steps, not both");
        const toml::array* v = values->as_array();
        if (!v || v->empty()) r.fail(prefix + ".values", values, "a non-empty list of numbers");
        for (const toml::node& e : *v) {
          auto x = e.value<double>();
          if (!e.is_number() || !x || !std::isfinite(*x)) r.fail(prefix + ".values", values, "finite numbers");
          axis.values.push_back(*x);
        }
      } else {
        auto number_of = [&](const char* name) {
          const toml::node* n = sub(name);
          auto x = n ? n->value<double>() : std::nullopt;
          if (!n || !n->is_number() || !x || !std::isfinite(*x))
            r.fail(prefix + "." + name, n, "a finite number (or give values = [...])");
          return *x;
        };
        const double from = number_of("from"), to = number_of("to");
        const toml::node* steps_node = sub("steps");
        if (!steps_node || !steps_node->as_integer() || steps_node->as_integer()->get() < 1 ||
            steps_node->as_integer()->get() > 100000)
          r.fail(prefix + ".steps", steps_node, "an integer 1..100000");
        try {
          axis.values = spaced_values(from, to, static_cast<int>(steps_node->as_integer()->get()), axis.logarithmic);
        } catch (const std::invalid_argument& e) {
          throw ConfigError(fmt::format("{}: {}: {}", origin, prefix, e.what()));
        }
      }
      for (double v : axis.values) {
        const bool positive = is_gain(axis.key) && axis.key != ParameterKey::kKff;
        if (positive ? !(v > 0.0) : (is_bound(axis.key) && !(v >= 0.0)))
          r.fail(prefix, sub("values") ? sub("values") : sub("from"),
                 positive ? "gains > 0 on the axis" : "bounds >= 0 on the axis");
        if (axis.logarithmic && !(v > 0.0)) r.fail(prefix, sub("values"), "values > 0 on a log axis");
      }
      c.sweep.axes.push_back(std::move(axis));
    }
    bool scale = false, alpha = false;
    for (const SweepAxis& a : c.sweep.axes) {
      scale = scale || a.key == ParameterKey::kScale;
      alpha = alpha || a.key == ParameterKey::kAlphaM || a.key == ParameterKey::kAlphaPsi;
    }
    if (scale && alpha)
      throw ConfigError(
          fmt::format("{}: sweep.axis: an uncertainty.scale axis scales both bounds, so it cannot be "
                      "combined with an alpha_M or alpha_Psi axis",
                      origin));
    // Counted in double: the product of four axes of up to 100000 values each overflows no double.
    double points = 1.0;
    std::string shape;
    for (const SweepAxis& a : c.sweep.axes) {
      points *= static_cast<double>(a.values.size());
      shape += fmt::format("{}{}", shape.empty() ? "" : " x ", a.values.size());
    }
    if (points > static_cast<double>(kMaxSweepPoints))
      throw ConfigError(
          fmt::format("{}: sweep.axis: the grid has {:.0f} points ({}); expected at most {} "
                      "(one Monte Carlo run each): split it into several sweeps or coarsen an axis",
                      origin, points, shape, kMaxSweepPoints));
  }

  if (general) check_generalized_loop(c);

  std::ostringstream canonical;
  canonical << root;
  c.canonical = canonical.str();
  c.hash = fmt::format("{:016x}", fnv1a(c.canonical));
  return c;
}

}  // namespace

std::string config_label(const Config& config) { return config.name.empty() ? config.path : config.name; }

Config parse_config(const std::string& text, const std::string& origin, const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}:{}: TOML syntax error: {}", origin, e.source().begin.line,
                                  e.source().begin.column, e.description()));
  }
  return build_config(root, origin, overrides);
}

Config load_config(const std::string& path, const std::vector<std::string>& overrides) {
  return parse_config(read_text_file(path, "config file"), path, overrides);
}

}  // namespace dyra
