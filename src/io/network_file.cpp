#include "dyra/io/network_file.hpp"

#include <fmt/format.h>

#include <set>
#include <sstream>

#include "dyra/io/csv.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/q_file.hpp"
#include "dyra/io/toml_reader.hpp"

namespace dyra {

namespace {
constexpr int kMaxLayers = 64;
constexpr double kBoundTolerance = 1e-12;  // relative: the recorded value is written to 17 digits

std::string layer_key(int k, const char* key) { return fmt::format("network.layer{}.{}", k, key); }

std::string vector_text(const Vector& v) {
  std::string out = "[";
  for (Index i = 0; i < v.size(); ++i) out += fmt::format("{}{:.17g}", i == 0 ? "" : ", ", v(i));
  return out + "]";
}
}  // namespace

bool is_network_file_text(const std::string& text, const std::string& origin) {
  return TomlReader(text, origin).has("network");
}

NetworkFile parse_network_file(const std::string& text, const std::string& origin, const DualYoulaModel& model) {
  TomlReader r(text, origin);
  int layers = 0;
  while (layers < kMaxLayers && r.has(fmt::format("network.layer{}", layers + 1))) ++layers;
  std::set<std::string> allowed = {"network.inputs", "network.gain_bound", "network.filter.A", "network.filter.B",
                                   "network.filter.C"};
  for (int k = 1; k <= layers; ++k)
    for (const char* key : {"W", "b", "activation"}) allowed.insert(layer_key(k, key));
  r.check_keys(allowed);
  if (!r.has("network"))
    throw ConfigError(
        fmt::format("{}: no [network] table; expected [network] with gain_bound, [network.filter] and "
                    "[network.layer1]",
                    origin));
  const Index n = model.inputs(), ny = model.outputs(), nfb = model.plant().states();
  const std::string inputs = r.string("network.inputs", "all");
  if (inputs != "all" && inputs != "feedback")
    r.fail("network.inputs", "\"all\" (5n columns) or \"feedback\" (2n columns)");
  const Index cols = inputs == "all" ? ny : nfb;
  NetworkFile f;
  f.path = origin;
  f.hash = fnv1a_hex(text);
  if (!r.has("network.gain_bound"))
    r.fail("network.gain_bound", "the gain bound gamma_Q the network was designed to (a number > 0)");
  f.recorded_bound = r.number("network.gain_bound");
  if (!(f.recorded_bound > 0.0)) r.fail("network.gain_bound", "a number > 0");
  NetworkParameter& q = f.q;
  const Matrix A = r.matrix("network.filter.A");
  if (A.rows() != A.cols() || A.rows() == 0)
    r.fail("network.filter.A", fmt::format("a non-empty square matrix, got {}x{}", A.rows(), A.cols()));
  const Index nf = A.rows();
  const Matrix B = r.matrix("network.filter.B", nf, cols);
  const Matrix C = r.matrix("network.filter.C", -1, nf);
  q.filter.A = A;
  q.filter.B = Matrix::Zero(nf, ny);
  q.filter.B.leftCols(cols) = B;
  q.filter.C = C;
  q.filter.D = Matrix::Zero(C.rows(), ny);
  if (layers == 0) r.fail("network.layer1", "at least one layer ([network.layer1] with W)");
  Index width = C.rows();
  for (int k = 1; k <= layers; ++k) {
    NetworkLayer l;
    l.W = r.matrix(layer_key(k, "W"), -1, width);
    if (k == layers && l.W.rows() != n)
      r.fail(layer_key(k, "W"), fmt::format("{} rows (the last layer gives s, one entry per joint)", n));
    l.b = r.has(layer_key(k, "b")) ? r.numbers(layer_key(k, "b"), l.W.rows()) : Vector(Vector::Zero(l.W.rows()));
    const std::string activation = r.string(layer_key(k, "activation"), "tanh");
    if (!from_string(activation, &l.activation)) r.fail(layer_key(k, "activation"), name_list(Activation{}));
    width = l.W.rows();
    q.layers.push_back(std::move(l));
  }
  std::string error;
  if (!q.IsValid(&error)) throw ConfigError(fmt::format("{}: {}", origin, error));
  try {
    f.bound = network_gain_bound(q);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(fmt::format("{}: {}", origin, e.what()));
  }
  if (f.bound.gain > f.recorded_bound * (1.0 + kBoundTolerance))
    throw ConfigError(fmt::format(
        "{}: network.gain_bound = {}, but the weights give gamma_Q <= {} (Lipschitz bound {} times ||F||_inf {}): "
        "the weights exceed the recorded bound; expected weights within it (or the file's true bound)",
        origin, format_number(f.recorded_bound), format_number(f.bound.gain), format_number(f.bound.lipschitz),
        format_number(f.bound.filter_norm)));
  return f;
}

NetworkFile load_network_file(const std::string& path, const DualYoulaModel& model) {
  return parse_network_file(read_text_file(path, "network Q file"), path, model);
}

std::string network_file_text(const NetworkParameter& q, double recorded, int dof, const std::string& comment) {
  std::string out;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) out += "# " + line + "\n";
  const Index nfb = 2 * dof;
  const Matrix& B = q.filter.B;
  const bool feedback = B.cols() > nfb && B.rightCols(B.cols() - nfb).cwiseAbs().sum() == 0.0;
  out += "[network]\n";
  out += fmt::format("inputs = \"{}\"\n", feedback ? "feedback" : "all");
  out += fmt::format("gain_bound = {:.17g}\n\n", recorded);
  out += "[network.filter]\n";
  out += "A = " + toml_matrix_text(q.filter.A) + "\n";
  out += "B = " + toml_matrix_text(feedback ? Matrix(B.leftCols(nfb)) : B) + "\n";
  out += "C = " + toml_matrix_text(q.filter.C) + "\n";
  for (std::size_t k = 0; k < q.layers.size(); ++k) {
    const NetworkLayer& l = q.layers[k];
    out += fmt::format("\n[network.layer{}]\n", k + 1);
    out += "W = " + toml_matrix_text(l.W) + "\n";
    out += "b = " + vector_text(l.b) + "\n";
    out += fmt::format("activation = \"{}\"\n", to_string(l.activation));
  }
  return out;
}

}  // namespace dyra
