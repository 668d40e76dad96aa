// Every enum <-> name conversion in dyra, one table per enum (the names are part of the file
// formats and the JSON output: change one only with a format version).

#include <fmt/format.h>

#include <string>
#include <string_view>

#include "dyra/bounds.hpp"
#include "dyra/certify.hpp"
#include "dyra/dual_youla.hpp"
#include "dyra/hinf.hpp"
#include "dyra/integrator.hpp"
#include "dyra/io/config.hpp"
#include "dyra/margin.hpp"
#include "dyra/montecarlo.hpp"
#include "dyra/plant.hpp"
#include "dyra/q_design.hpp"
#include "dyra/q_parameterization.hpp"
#include "dyra/refine.hpp"
#include "dyra/robot.hpp"
#include "dyra/simulation.hpp"
#include "dyra/sweep.hpp"

namespace dyra {
namespace {

template <class E>
struct Named {
  E value;
  const char* name;
};

template <class E, std::size_t N>
const char* name_in(const Named<E> (&table)[N], E value) {
  for (const Named<E>& entry : table)
    if (entry.value == value) return entry.name;
  return "unknown";
}

template <class E, std::size_t N>
bool parse_in(const Named<E> (&table)[N], std::string_view text, E* out) {
  for (const Named<E>& entry : table)
    if (text == entry.name) {
      *out = entry.value;
      return true;
    }
  return false;
}

// "a", "b" or "c"
template <class E, std::size_t N>
std::string list_in(const Named<E> (&table)[N]) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0) out += i + 1 == N ? " or " : ", ";
    out += fmt::format("\"{}\"", table[i].name);
  }
  return out;
}

constexpr Named<InnerLoop> kInnerLoop[] = {{InnerLoop::kPFL, "PFL"}, {InnerLoop::kAID, "AID"},
                                           {InnerLoop::kSID, "SID"}, {InnerLoop::kDS, "DS"},
                                           {InnerLoop::kGC, "GC"},   {InnerLoop::kNID, "NID"}};
constexpr Named<QStructure> kQStructure[] = {{QStructure::kDecentralized, "decentralized"},
                                             {QStructure::kFull, "full"}};
constexpr Named<DesignMethod> kDesignMethod[] = {{DesignMethod::kMultistart, "multistart"},
                                                 {DesignMethod::kGlobal, "global"}};
constexpr Named<PsiMethod> kPsiMethod[] = {{PsiMethod::kTightest, "tightest"},
                                           {PsiMethod::kTightestMinv, "tightest-minv"},
                                           {PsiMethod::kA1, "A1"},
                                           {PsiMethod::kTableC1, "table-c1"}};
constexpr Named<CertifyStatus> kCertifyStatus[] = {{CertifyStatus::kNotRun, "not_run"},
                                                   {CertifyStatus::kCertified, "certified"},
                                                   {CertifyStatus::kNoCertificate, "no_certificate"}};
constexpr Named<AssemblyStatus> kAssemblyStatus[] = {{AssemblyStatus::kOk, "ok"},
                                                     {AssemblyStatus::kIllPosed, "ill_posed"}};
constexpr Named<HinfStatus> kHinfStatus[] = {{HinfStatus::kNotRun, "not_run"},
                                             {HinfStatus::kStable, "stable"},
                                             {HinfStatus::kUnstable, "unstable"},
                                             {HinfStatus::kFailed, "failed"},
                                             {HinfStatus::kMarginal, "marginal"}};
constexpr Named<IntegrationStatus> kIntegrationStatus[] = {{IntegrationStatus::kOk, "ok"},
                                                           {IntegrationStatus::kStepTooSmall, "step_too_small"},
                                                           {IntegrationStatus::kNonFinite, "non_finite"}};
constexpr Named<MonteCarloStatus> kMonteCarloStatus[] = {{MonteCarloStatus::kNotRun, "not_run"},
                                                         {MonteCarloStatus::kFinite, "finite"},
                                                         {MonteCarloStatus::kUnstable, "unstable"}};
constexpr Named<MonteCarloMethod> kMonteCarloMethod[] = {{MonteCarloMethod::kCertified, "certified"},
                                                         {MonteCarloMethod::kReference, "reference"}};
constexpr Named<Structure> kStructure[] = {{Structure::kRevolute, "revolute"}, {Structure::kGeneral, "general"}};
constexpr Named<RefineObjective> kRefineObjective[] = {{RefineObjective::kHinfNorm, "hinf_norm"},
                                                       {RefineObjective::kSpectralAbscissa, "spectral_abscissa"}};
constexpr Named<RefineStatus> kRefineStatus[] = {{RefineStatus::kNotRun, "not_run"},
                                                 {RefineStatus::kFinite, "finite"},
                                                 {RefineStatus::kDestabilizing, "destabilizing"}};
constexpr Named<MarginStatus> kMarginStatus[] = {{MarginStatus::kNotRun, "not_run"},
                                                 {MarginStatus::kBracketed, "bracketed"},
                                                 {MarginStatus::kUnstableAtFrom, "unstable_at_from"},
                                                 {MarginStatus::kNotFound, "not_found"}};
constexpr Named<JointType> kJointType[] = {{JointType::kRevolute, "revolute"}, {JointType::kPrismatic, "prismatic"}};
constexpr Named<SimulationVerdict> kSimulationVerdict[] = {
    {SimulationVerdict::kStable, "stable"},
    {SimulationVerdict::kDiverged, "diverged"},
    {SimulationVerdict::kLeftJointLimits, "left_joint_limits"},
    {SimulationVerdict::kIntegrationFailed, "integration_failed"}};
constexpr Named<ParameterKey> kParameterKey[] = {
    {ParameterKey::kAlphaM, "uncertainty.alpha_M"}, {ParameterKey::kAlphaPsi, "uncertainty.alpha_Psi"},
    {ParameterKey::kKp, "controller.Kp"},           {ParameterKey::kKd, "controller.Kd"},
    {ParameterKey::kKff, "controller.Kff"},         {ParameterKey::kTau, "controller.tau"},
    {ParameterKey::kScale, "uncertainty.scale"}};
constexpr Named<ModelType> kModelType[] = {{ModelType::kManipulator, "manipulator"},
                                           {ModelType::kGeneralizedPlant, "generalized_plant"}};
constexpr Named<ControllerType> kControllerType[] = {{ControllerType::kPd, "pd"},
                                                     {ControllerType::kPdFiltered, "pd_filtered"},
                                                     {ControllerType::kStateSpace, "state_space"}};

}  // namespace

const char* to_string(QStructure v) { return name_in(kQStructure, v); }
const char* to_string(DesignMethod v) { return name_in(kDesignMethod, v); }
const char* to_string(InnerLoop v) { return name_in(kInnerLoop, v); }
const char* to_string(PsiMethod v) { return name_in(kPsiMethod, v); }
const char* to_string(CertifyStatus v) { return name_in(kCertifyStatus, v); }
const char* to_string(AssemblyStatus v) { return name_in(kAssemblyStatus, v); }
const char* to_string(HinfStatus v) { return name_in(kHinfStatus, v); }
const char* to_string(IntegrationStatus v) { return name_in(kIntegrationStatus, v); }
const char* to_string(MonteCarloStatus v) { return name_in(kMonteCarloStatus, v); }
const char* to_string(MonteCarloMethod v) { return name_in(kMonteCarloMethod, v); }
const char* to_string(Structure v) { return name_in(kStructure, v); }
const char* to_string(RefineObjective v) { return name_in(kRefineObjective, v); }
const char* to_string(RefineStatus v) { return name_in(kRefineStatus, v); }
const char* to_string(MarginStatus v) { return name_in(kMarginStatus, v); }
const char* to_string(JointType v) { return name_in(kJointType, v); }
const char* to_string(SimulationVerdict v) { return name_in(kSimulationVerdict, v); }
const char* to_string(ParameterKey v) { return name_in(kParameterKey, v); }
const char* to_string(ControllerType v) { return name_in(kControllerType, v); }
const char* to_string(ModelType v) { return name_in(kModelType, v); }

bool from_string(std::string_view text, QStructure* v) { return parse_in(kQStructure, text, v); }
bool from_string(std::string_view text, DesignMethod* v) { return parse_in(kDesignMethod, text, v); }
bool from_string(std::string_view text, InnerLoop* v) { return parse_in(kInnerLoop, text, v); }
bool from_string(std::string_view text, PsiMethod* v) { return parse_in(kPsiMethod, text, v); }
bool from_string(std::string_view text, MonteCarloMethod* v) { return parse_in(kMonteCarloMethod, text, v); }
bool from_string(std::string_view text, Structure* v) { return parse_in(kStructure, text, v); }
bool from_string(std::string_view text, SimulationVerdict* v) { return parse_in(kSimulationVerdict, text, v); }
bool from_string(std::string_view text, ParameterKey* v) { return parse_in(kParameterKey, text, v); }
bool from_string(std::string_view text, ControllerType* v) { return parse_in(kControllerType, text, v); }
bool from_string(std::string_view text, ModelType* v) { return parse_in(kModelType, text, v); }

std::string name_list(QStructure) { return list_in(kQStructure); }
std::string name_list(DesignMethod) { return list_in(kDesignMethod); }
std::string name_list(InnerLoop) { return list_in(kInnerLoop); }
std::string name_list(PsiMethod) { return list_in(kPsiMethod); }
std::string name_list(MonteCarloMethod) { return list_in(kMonteCarloMethod); }
std::string name_list(Structure) { return list_in(kStructure); }
std::string name_list(ParameterKey) { return list_in(kParameterKey); }
std::string name_list(ControllerType) { return list_in(kControllerType); }
std::string name_list(ModelType) { return list_in(kModelType); }
std::string name_list(SimulationVerdict) { return list_in(kSimulationVerdict); }

}  // namespace dyra
