#include "dyra/io/report_json.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace dyra {

namespace {

using nlohmann::json;

json number(double value) {
  if (std::isnan(value)) return nullptr;
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return value;
}

json to_json(const ReportValue& v) {
  using K = ReportValue::Kind;
  switch (v.kind) {
    case K::kNull:
      return nullptr;
    case K::kBool:
      return v.boolean;
    case K::kInteger:
      return v.integer;
    case K::kUnsigned:
      return v.unsigned_integer;
    case K::kNumber:
      return number(v.number);
    case K::kString:
      return v.text;
    case K::kList: {
      json list = json::array();
      for (const ReportValue& each : v.items) list.push_back(to_json(each));
      return list;
    }
    case K::kObject: {
      json j = json::object();
      for (std::size_t k = 0; k < v.keys.size(); ++k) j[v.keys[k]] = to_json(v.items[k]);
      return j;
    }
    case K::kMatrix: {
      json rows = json::array();
      for (Index i = 0; i < v.matrix.rows(); ++i) {
        json row = json::array();
        for (Index k = 0; k < v.matrix.cols(); ++k) row.push_back(number(v.matrix(i, k)));
        rows.push_back(row);
      }
      return rows;
    }
  }
  return nullptr;
}

}  // namespace

std::string report_json(const ReportValue& report, int indent) { return to_json(report).dump(indent); }

}  // namespace dyra
