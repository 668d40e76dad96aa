#include <gtest/gtest.h>

#include <set>
#include <string>

#include "dyra/core/montecarlo.hpp"
#include "dyra/core/plant.hpp"
#include "dyra/core/simulation.hpp"
#include "dyra/io/config.hpp"
#include "dyra/robot/bounds.hpp"
#include "dyra/search/sweep.hpp"

namespace dyra {
namespace {

// Every parseable enum: each value's name parses back to it, names are distinct, and name_list
// lists them all for the error messages.
template <class E>
void expect_round_trip(std::initializer_list<E> values) {
  std::set<std::string> names;
  for (E v : values) {
    const std::string name = to_string(v);
    EXPECT_NE(name, "unknown");
    EXPECT_TRUE(names.insert(name).second) << name << " twice";
    E back{};
    ASSERT_TRUE(from_string(name, &back)) << name;
    EXPECT_EQ(back, v) << name;
    EXPECT_NE(name_list(E{}).find("\"" + name + "\""), std::string::npos) << name;
  }
  E unused{};
  EXPECT_FALSE(from_string("no such name", &unused));
  EXPECT_FALSE(from_string("", &unused));
}

TEST(EnumNames, EveryNameParsesBackAndIsListed) {
  expect_round_trip(
      {InnerLoop::kPFL, InnerLoop::kAID, InnerLoop::kSID, InnerLoop::kDS, InnerLoop::kGC, InnerLoop::kNID});
  expect_round_trip({PsiMethod::kTightest, PsiMethod::kTightestMinv, PsiMethod::kA1, PsiMethod::kTableC1});
  expect_round_trip({MonteCarloMethod::kCertified, MonteCarloMethod::kReference});
  expect_round_trip({Structure::kRevolute, Structure::kGeneral});
  expect_round_trip({ParameterKey::kAlphaM, ParameterKey::kAlphaPsi, ParameterKey::kKp, ParameterKey::kKd,
                     ParameterKey::kKff, ParameterKey::kTau, ParameterKey::kScale});
  expect_round_trip({ControllerType::kPd, ControllerType::kPdFiltered, ControllerType::kStateSpace});
  expect_round_trip({ModelType::kManipulator, ModelType::kGeneralizedPlant});
  expect_round_trip({SimulationVerdict::kStable, SimulationVerdict::kDiverged, SimulationVerdict::kAboveSpeedLimit, SimulationVerdict::kLeftJointLimits,
                     SimulationVerdict::kIntegrationFailed});
}

TEST(EnumNames, ListsReadAsEnglish) {
  EXPECT_EQ(name_list(Structure{}), "\"revolute\" or \"general\"");
  EXPECT_EQ(name_list(PsiMethod{}), "\"tightest\", \"tightest-minv\", \"A1\" or \"table-c1\"");
  EXPECT_EQ(std::string(to_string(HinfStatus::kMarginal)), "marginal");
  EXPECT_EQ(std::string(to_string(static_cast<HinfStatus>(99))), "unknown");
}

}  // namespace
}  // namespace dyra
