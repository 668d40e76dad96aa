// The io module's enum <-> name tables (the names are part of the file formats and the JSON
// output: change one only with a format version).

#include "core/enum_table.hpp"
#include "dyra/io/config.hpp"

namespace dyra {
namespace {

constexpr enum_table::Named<ModelType> kModelType[] = {{ModelType::kManipulator, "manipulator"},
                                                       {ModelType::kGeneralizedPlant, "generalized_plant"}};
constexpr enum_table::Named<ControllerType> kControllerType[] = {{ControllerType::kPd, "pd"},
                                                                 {ControllerType::kPdFiltered, "pd_filtered"},
                                                                 {ControllerType::kStateSpace, "state_space"}};

}  // namespace

const char* to_string(ControllerType v) { return enum_table::name_in(kControllerType, v); }
const char* to_string(ModelType v) { return enum_table::name_in(kModelType, v); }
bool from_string(std::string_view text, ControllerType* v) { return enum_table::parse_in(kControllerType, text, v); }
bool from_string(std::string_view text, ModelType* v) { return enum_table::parse_in(kModelType, text, v); }
std::string name_list(ControllerType) { return enum_table::list_in(kControllerType); }
std::string name_list(ModelType) { return enum_table::list_in(kModelType); }

}  // namespace dyra
