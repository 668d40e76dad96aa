#include "dyra/io/q_file.hpp"

#include <fmt/format.h>

#include <sstream>

#include "dyra/core/discrete.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/toml_reader.hpp"

namespace dyra {

QFile parse_q_file(const std::string& text, const std::string& origin, const DualYoulaModel& model) {
  TomlReader r(text, origin);
  r.check_keys({"q.ts", "q.inputs", "q.A", "q.B", "q.C", "q.D"});
  if (!r.has("q")) throw ConfigError(fmt::format("{}: no [q] table; expected [q] with A, B, C, D", origin));
  const Index n = model.inputs(), ny = model.outputs(), nfb = model.plant().states();
  const std::string inputs = r.string("q.inputs", "all");
  if (inputs != "all" && inputs != "feedback") r.fail("q.inputs", "\"all\" (5n columns) or \"feedback\" (2n columns)");
  const Index cols = inputs == "all" ? ny : nfb;
  QFile f;
  f.path = origin;
  f.hash = fnv1a_hex(text);
  YoulaParameter& q = f.q;
  if (r.has("q.ts")) {
    q.ts = r.number("q.ts");
    if (!(q.ts > 0.0 && q.ts <= kMaxSamplingTime))
      r.fail("q.ts", fmt::format("a sampling time in (0, {}] s (omit it for a continuous Q)", kMaxSamplingTime));
  }
  Matrix A = r.has("q.A") ? r.matrix("q.A") : Matrix(0, 0);
  if (A.rows() != A.cols()) r.fail("q.A", fmt::format("a square matrix, got {}x{}", A.rows(), A.cols()));
  const Index nq = A.rows();
  Matrix B = nq > 0 ? r.matrix("q.B", nq, cols) : Matrix(0, cols);
  Matrix C = nq > 0 ? r.matrix("q.C", n, nq) : Matrix(n, 0);
  if (nq == 0)
    for (const char* key : {"q.B", "q.C"})
      if (r.has(key)) r.fail(key, "no B or C without a state matrix A (a static Q is D alone)");
  Matrix D = r.has("q.D") ? r.matrix("q.D", n, cols) : Matrix(Matrix::Zero(n, cols));
  q.system.A = A;
  q.system.B = Matrix::Zero(nq, ny);
  q.system.B.leftCols(cols) = B;
  q.system.C = C;
  q.system.D = Matrix::Zero(n, ny);
  q.system.D.leftCols(cols) = D;
  std::string error;
  if (!q.IsValid(model, &error)) throw ConfigError(fmt::format("{}: {}", origin, error));
  return f;
}

QFile load_q_file(const std::string& path, const DualYoulaModel& model) {
  return parse_q_file(read_text_file(path, "Q file"), path, model);
}

std::string toml_matrix_text(const Matrix& m) {
  std::string out = "[";
  for (Index i = 0; i < m.rows(); ++i) {
    out += i == 0 ? "[" : ",\n     [";
    for (Index j = 0; j < m.cols(); ++j) out += fmt::format("{}{:.17g}", j == 0 ? "" : ", ", m(i, j));
    out += "]";
  }
  return out + "]";
}

std::string q_file_text(const YoulaParameter& q, int dof, const std::string& comment) {
  std::string out;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) out += "# " + line + "\n";
  const Index nfb = 2 * dof;
  const bool feedback = q.system.B.rightCols(q.system.B.cols() - nfb).cwiseAbs().sum() == 0.0 &&
                        q.system.D.rightCols(q.system.D.cols() - nfb).cwiseAbs().sum() == 0.0;
  const Index cols = feedback ? nfb : q.system.D.cols();
  out += "[q]\n";
  if (q.is_discrete()) out += fmt::format("ts = {}\n", format_number(q.ts));
  out += fmt::format("inputs = \"{}\"\n", feedback ? "feedback" : "all");
  if (q.order() > 0) {
    out += "A = " + toml_matrix_text(q.system.A) + "\n";
    out += "B = " + toml_matrix_text(q.system.B.leftCols(cols)) + "\n";
    out += "C = " + toml_matrix_text(q.system.C) + "\n";
  }
  out += "D = " + toml_matrix_text(q.system.D.leftCols(cols)) + "\n";
  return out;
}

}  // namespace dyra
