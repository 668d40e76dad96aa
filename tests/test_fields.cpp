#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "dyra/core/fields.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/report.hpp"
#include "dyra/core/simulation.hpp"
#include "dyra/robot/bounds.hpp"
#include "dyra/robot/q_design.hpp"
#include "dyra/search/certify.hpp"
#include "dyra/search/refine.hpp"

namespace dyra {
namespace {

MonteCarloSummary example() {
  MonteCarloSummary s;
  s.status = MonteCarloStatus::kFinite;
  s.gamma_hat = 0.25;
  s.q_bound = 4.0;
  s.peak_frequency = 2.0;
  s.samples = 100;
  s.unstable = 3;
  s.marginal = 1;
  s.norms_computed = 7;
  s.seconds = 1.5;
  s.worst_delta = Matrix::Identity(2, 2);
  s.best_norms = {{5, 0.25, 2.0}, {9, 0.2, 1.0}};
  return s;
}

TEST(Fields, FirstDifferenceNamesTheComparedFieldThatDiffers) {
  const MonteCarloSummary a = example();
  EXPECT_EQ(first_difference(a, a), "");
  // Every compared field is seen: change each in turn.
  for_each_field<MonteCarloSummary>([&](const auto& f) {
    if (!(f.roles & kCompared)) return;
    MonteCarloSummary b = a;
    using T = typename std::decay_t<decltype(f)>::Type;
    if constexpr (std::is_same_v<T, Matrix>) {
      b.*f.member = Matrix::Zero(3, 2);  // a different size is a difference, not an Eigen assertion
    } else if constexpr (std::is_same_v<T, std::vector<RankedSample>>) {
      (b.*f.member).push_back({1, 0.1, 0.5});
    } else if constexpr (std::is_same_v<T, bool>) {
      b.*f.member = !(a.*f.member);
    } else if constexpr (std::is_enum_v<T>) {
      b.*f.member = a.*f.member == MonteCarloStatus::kFinite ? MonteCarloStatus::kUnstable : MonteCarloStatus::kFinite;
    } else {
      b.*f.member = a.*f.member + 1;
    }
    EXPECT_EQ(first_difference(a, b), f.name);
  });
  // Work and timing statistics are not results.
  MonteCarloSummary b = a;
  b.norms_computed += 5;
  b.seconds *= 2.0;
  b.threads = 7;
  EXPECT_EQ(first_difference(a, b), "");
  // An undefined peak frequency is the same result on both sides.
  MonteCarloSummary c = a;
  b = a;
  b.peak_frequency = c.peak_frequency = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(first_difference(c, b), "");
}

TEST(Fields, SumCountersAddsTheSummedFieldsOnly) {
  MonteCarloSummary x = example(), y = example();
  y.unstable = 10;
  y.norms_computed = 1;
  y.samples_checked = 40;
  x.samples_checked = 60;
  MonteCarloSummary total = example();
  total.gamma_hat = 0.5;
  sum_counters(std::vector<MonteCarloSummary>{x, y}, total);
  EXPECT_EQ(total.unstable, 13u);
  EXPECT_EQ(total.norms_computed, 8u);
  EXPECT_EQ(total.marginal, 2u);
  EXPECT_EQ(total.samples_checked, 100u);
  EXPECT_EQ(total.samples, 100u);   // a result, not a counter
  EXPECT_EQ(total.gamma_hat, 0.5);  // untouched
  EXPECT_EQ(total.seconds, 1.5);    // timing is not summed
}

TEST(Fields, NamesAreUniqueAndReportedOnesAreScalars) {
  std::vector<std::string> names;
  for_each_field<MonteCarloSummary>([&](const auto& f) {
    names.emplace_back(f.name);
    using T = typename std::decay_t<decltype(f)>::Type;
    if (f.roles & kReported) EXPECT_TRUE(std::is_arithmetic_v<T> || std::is_enum_v<T>) << f.name;
  });
  std::vector<std::string> sorted = names;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
  EXPECT_EQ(names.size(), 20u);
}

// The names a report writes for S: an inlined struct's names land at S's level.
template <class S>
void reported_names(std::vector<std::string>& names) {
  for_each_field<S>([&](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::Type;
    if (!(f.roles & kReported)) return;
    if constexpr (requires { FieldTable<T>::fields; }) {
      if (f.roles & kInlined) return reported_names<T>(names);
    }
    names.emplace_back(f.name);
  });
}

template <class S>
bool reported_names_are_unique(std::size_t* count) {
  std::vector<std::string> names;
  reported_names<S>(names);
  *count = names.size();
  std::sort(names.begin(), names.end());
  return std::adjacent_find(names.begin(), names.end()) == names.end();
}

TEST(Fields, EveryReportWritesEachKeyOnce) {
  std::size_t n = 0;
  EXPECT_TRUE(reported_names_are_unique<SimulationSummary>(&n));
  EXPECT_EQ(n, 10u);  // seven results and the integrator's three counters, inlined
  EXPECT_TRUE(reported_names_are_unique<BoundsSummary>(&n));
  EXPECT_EQ(n, 22u);
  EXPECT_TRUE(reported_names_are_unique<AffineBound>(&n));
  EXPECT_TRUE(reported_names_are_unique<CertifySummary>(&n));
  EXPECT_TRUE(reported_names_are_unique<RefineSummary>(&n));
  EXPECT_TRUE(reported_names_are_unique<QDesignSummary>(&n));
  EXPECT_EQ(n, 21u);
}

// The one walk both front ends write from: reported fields only, in the table's order, with the
// kinds a JSON writer and a Python converter need (integers apart from numbers, enums by name,
// matrices whole, ranges and vectors as lists, described structs nested).
TEST(Report, TheWalkKeepsTheTablesOrderReportedFieldsAndKinds) {
  using K = ReportValue::Kind;
  const MonteCarloSummary s = example();
  const ReportValue r = report_of(s);
  ASSERT_EQ(r.kind, K::kObject);
  std::vector<std::string> reported;
  for_each_field<MonteCarloSummary>([&](const auto& f) {
    if (f.roles & kReported) reported.emplace_back(f.name);
  });
  EXPECT_EQ(r.keys, reported);
  auto at = [&](const std::string& key) -> const ReportValue& {
    const auto it = std::find(r.keys.begin(), r.keys.end(), key);
    if (it == r.keys.end()) throw std::logic_error("no key " + key);
    return r.items[static_cast<std::size_t>(it - r.keys.begin())];
  };
  EXPECT_EQ(at("status").kind, K::kString);
  EXPECT_EQ(at("status").text, to_string(MonteCarloStatus::kFinite));
  EXPECT_EQ(at("gamma_hat").kind, K::kNumber);
  EXPECT_EQ(at("gamma_hat").number, 0.25);
  EXPECT_EQ(at("samples").kind, K::kUnsigned);
  EXPECT_EQ(at("samples").unsigned_integer, 100u);
  EXPECT_EQ(std::count(r.keys.begin(), r.keys.end(), "worst_delta"), 0);  // not a reported field
  const ReportValue m = report_value(s.worst_delta);
  EXPECT_EQ(m.kind, K::kMatrix);
  EXPECT_EQ(m.matrix, Matrix::Identity(2, 2));
  BoundWitness w;
  w.value = 2.5;
  const ReportValue list = report_value(std::vector<BoundWitness>{w, w});
  ASSERT_EQ(list.kind, K::kList);
  ASSERT_EQ(list.items.size(), 2u);
  ASSERT_EQ(list.items[1].kind, K::kObject);
  EXPECT_EQ(list.items[1].items[0].kind, K::kNumber);

  // set() replaces in place; merge() keeps the first object's order.
  ReportValue a = ReportValue::object(), b = ReportValue::object();
  a.set("x", report_value(1));
  a.set("y", report_value(true));
  b.set("y", report_value(std::string("text")));
  b.set("z", report_value(Vector::Constant(2, std::numeric_limits<double>::infinity())));
  a.merge(b);
  EXPECT_EQ(a.keys, (std::vector<std::string>{"x", "y", "z"}));
  EXPECT_EQ(a.items[0].kind, K::kInteger);
  EXPECT_EQ(a.items[1].text, "text");
  ASSERT_EQ(a.items[2].items.size(), 2u);
  EXPECT_TRUE(std::isinf(a.items[2].items[0].number));  // the front ends spell inf and NaN
}

}  // namespace
}  // namespace dyra
