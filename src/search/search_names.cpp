// The search module's enum <-> name tables (the names are part of the file formats and the JSON
// output: change one only with a format version).

#include "core/enum_table.hpp"
#include "dyra/search/certify.hpp"
#include "dyra/search/margin.hpp"
#include "dyra/search/refine.hpp"
#include "dyra/search/sweep.hpp"

namespace dyra {
namespace {

constexpr enum_table::Named<CertifyStatus> kCertifyStatus[] = {{CertifyStatus::kNotRun, "not_run"},
                                                               {CertifyStatus::kCertified, "certified"},
                                                               {CertifyStatus::kNoCertificate, "no_certificate"}};
constexpr enum_table::Named<RefineObjective> kRefineObjective[] = {
    {RefineObjective::kHinfNorm, "hinf_norm"}, {RefineObjective::kSpectralAbscissa, "spectral_abscissa"}};
constexpr enum_table::Named<RefineStatus> kRefineStatus[] = {{RefineStatus::kNotRun, "not_run"},
                                                             {RefineStatus::kFinite, "finite"},
                                                             {RefineStatus::kDestabilizing, "destabilizing"}};
constexpr enum_table::Named<MarginStatus> kMarginStatus[] = {{MarginStatus::kNotRun, "not_run"},
                                                             {MarginStatus::kBracketed, "bracketed"},
                                                             {MarginStatus::kUnstableAtFrom, "unstable_at_from"},
                                                             {MarginStatus::kNotFound, "not_found"}};
constexpr enum_table::Named<ParameterKey> kParameterKey[] = {
    {ParameterKey::kAlphaM, "uncertainty.alpha_M"}, {ParameterKey::kAlphaPsi, "uncertainty.alpha_Psi"},
    {ParameterKey::kKp, "controller.Kp"},           {ParameterKey::kKd, "controller.Kd"},
    {ParameterKey::kKff, "controller.Kff"},         {ParameterKey::kTau, "controller.tau"},
    {ParameterKey::kScale, "uncertainty.scale"}};

}  // namespace

const char* to_string(CertifyStatus v) { return enum_table::name_in(kCertifyStatus, v); }
const char* to_string(RefineObjective v) { return enum_table::name_in(kRefineObjective, v); }
const char* to_string(RefineStatus v) { return enum_table::name_in(kRefineStatus, v); }
const char* to_string(MarginStatus v) { return enum_table::name_in(kMarginStatus, v); }
const char* to_string(ParameterKey v) { return enum_table::name_in(kParameterKey, v); }
bool from_string(std::string_view text, ParameterKey* v) { return enum_table::parse_in(kParameterKey, text, v); }
std::string name_list(ParameterKey) { return enum_table::list_in(kParameterKey); }

}  // namespace dyra
