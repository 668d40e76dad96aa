// The core module's enum <-> name tables (the names are part of the file formats and the JSON
// output: change one only with a format version).

#include "core/enum_table.hpp"
#include "dyra/core/dual_youla.hpp"
#include "dyra/core/hinf.hpp"
#include "dyra/core/integrator.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/network_parameter.hpp"
#include "dyra/core/plant.hpp"
#include "dyra/core/q_parameterization.hpp"
#include "dyra/core/simulation.hpp"

namespace dyra {
namespace {

constexpr enum_table::Named<QStructure> kQStructure[] = {{QStructure::kDecentralized, "decentralized"},
                                                         {QStructure::kFull, "full"}};
constexpr enum_table::Named<AssemblyStatus> kAssemblyStatus[] = {{AssemblyStatus::kOk, "ok"},
                                                                 {AssemblyStatus::kIllPosed, "ill_posed"}};
constexpr enum_table::Named<HinfStatus> kHinfStatus[] = {{HinfStatus::kNotRun, "not_run"},
                                                         {HinfStatus::kStable, "stable"},
                                                         {HinfStatus::kUnstable, "unstable"},
                                                         {HinfStatus::kFailed, "failed"},
                                                         {HinfStatus::kMarginal, "marginal"}};
constexpr enum_table::Named<IntegrationStatus> kIntegrationStatus[] = {
    {IntegrationStatus::kOk, "ok"},
    {IntegrationStatus::kStepTooSmall, "step_too_small"},
    {IntegrationStatus::kNonFinite, "non_finite"}};
constexpr enum_table::Named<MonteCarloStatus> kMonteCarloStatus[] = {{MonteCarloStatus::kNotRun, "not_run"},
                                                                     {MonteCarloStatus::kFinite, "finite"},
                                                                     {MonteCarloStatus::kUnstable, "unstable"}};
constexpr enum_table::Named<MonteCarloMethod> kMonteCarloMethod[] = {{MonteCarloMethod::kCertified, "certified"},
                                                                     {MonteCarloMethod::kReference, "reference"}};
constexpr enum_table::Named<Structure> kStructure[] = {{Structure::kRevolute, "revolute"},
                                                       {Structure::kGeneral, "general"}};
constexpr enum_table::Named<SimulationVerdict> kSimulationVerdict[] = {
    {SimulationVerdict::kStable, "stable"},
    {SimulationVerdict::kDiverged, "diverged"},
    {SimulationVerdict::kAboveSpeedLimit, "above_speed_limit"},
    {SimulationVerdict::kLeftJointLimits, "left_joint_limits"},
    {SimulationVerdict::kIntegrationFailed, "integration_failed"}};
constexpr enum_table::Named<Activation> kActivation[] = {
    {Activation::kTanh, "tanh"}, {Activation::kRelu, "relu"}, {Activation::kIdentity, "identity"}};

}  // namespace

const char* to_string(QStructure v) { return enum_table::name_in(kQStructure, v); }
const char* to_string(AssemblyStatus v) { return enum_table::name_in(kAssemblyStatus, v); }
const char* to_string(HinfStatus v) { return enum_table::name_in(kHinfStatus, v); }
const char* to_string(IntegrationStatus v) { return enum_table::name_in(kIntegrationStatus, v); }
const char* to_string(MonteCarloStatus v) { return enum_table::name_in(kMonteCarloStatus, v); }
const char* to_string(MonteCarloMethod v) { return enum_table::name_in(kMonteCarloMethod, v); }
const char* to_string(Structure v) { return enum_table::name_in(kStructure, v); }
const char* to_string(SimulationVerdict v) { return enum_table::name_in(kSimulationVerdict, v); }
bool from_string(std::string_view text, QStructure* v) { return enum_table::parse_in(kQStructure, text, v); }
bool from_string(std::string_view text, MonteCarloMethod* v) {
  return enum_table::parse_in(kMonteCarloMethod, text, v);
}
bool from_string(std::string_view text, Structure* v) { return enum_table::parse_in(kStructure, text, v); }
bool from_string(std::string_view text, SimulationVerdict* v) {
  return enum_table::parse_in(kSimulationVerdict, text, v);
}
std::string name_list(QStructure) { return enum_table::list_in(kQStructure); }
std::string name_list(MonteCarloMethod) { return enum_table::list_in(kMonteCarloMethod); }
std::string name_list(Structure) { return enum_table::list_in(kStructure); }
std::string name_list(SimulationVerdict) { return enum_table::list_in(kSimulationVerdict); }
const char* to_string(Activation v) { return enum_table::name_in(kActivation, v); }
bool from_string(std::string_view text, Activation* v) { return enum_table::parse_in(kActivation, text, v); }
std::string name_list(Activation) { return enum_table::list_in(kActivation); }

}  // namespace dyra
