#pragma once
// The analyses' reports as dyra prints them for a reader (the CLI without --json): certify, gamma
// --bracket, refine, margin and controller. An embedding program can print the same text.

#include <string>

#include "dyra/core/dual_youla.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/controller_check.hpp"
#include "dyra/search/bracket.hpp"
#include "dyra/search/certify.hpp"
#include "dyra/search/margin.hpp"
#include "dyra/search/refine.hpp"

namespace dyra {

std::string certify_text(const Config& config, const UncertaintyStructure& blocks, const CertifySummary& s);
std::string bracket_text(const Config& config, const UncertaintyStructure& blocks, const BracketSummary& b);
// `delta_file`: where the witness was written (empty: not written).
std::string refine_text(const Config& config, const UncertaintyStructure& blocks, const RefineSummary& r,
                        const std::string& delta_file);
// `sets`: the --set flags that give the config at the margin's upper end (for the eval command shown).
std::string margin_text(const Config& base, const std::string& axis, const MarginSummary& m,
                        const std::string& delta_file, const std::string& sets);
std::string controller_text(const Config& config, const DualYoulaModel& model, const ControllerCheck& check);

}  // namespace dyra
