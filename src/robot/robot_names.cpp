// The robot module's enum <-> name tables (the names are part of the file formats and the JSON
// output: change one only with a format version).

#include "core/enum_table.hpp"
#include "dyra/robot/bounds.hpp"
#include "dyra/robot/q_design.hpp"
#include "dyra/robot/robot.hpp"
#include "dyra/robot/robot_simulation.hpp"

namespace dyra {
namespace {

constexpr enum_table::Named<InnerLoop> kInnerLoop[] = {{InnerLoop::kPFL, "PFL"}, {InnerLoop::kAID, "AID"},
                                                       {InnerLoop::kSID, "SID"}, {InnerLoop::kDS, "DS"},
                                                       {InnerLoop::kGC, "GC"},   {InnerLoop::kNID, "NID"}};
constexpr enum_table::Named<DesignFamily> kDesignFamily[] = {{DesignFamily::kLinear, "linear"},
                                                             {DesignFamily::kNetwork, "network"}};
constexpr enum_table::Named<DesignMethod> kDesignMethod[] = {{DesignMethod::kMultistart, "multistart"},
                                                             {DesignMethod::kGlobal, "global"}};
constexpr enum_table::Named<PsiMethod> kPsiMethod[] = {{PsiMethod::kTightest, "tightest"},
                                                       {PsiMethod::kTightestMinv, "tightest-minv"},
                                                       {PsiMethod::kA1, "A1"},
                                                       {PsiMethod::kTableC1, "table-c1"}};
constexpr enum_table::Named<RobotEngine> kRobotEngine[] = {{RobotEngine::kDyra, "dyra"},
                                                           {RobotEngine::kMujoco, "mujoco"}};
constexpr enum_table::Named<JointType> kJointType[] = {{JointType::kRevolute, "revolute"},
                                                       {JointType::kPrismatic, "prismatic"}};

}  // namespace

const char* to_string(DesignMethod v) { return enum_table::name_in(kDesignMethod, v); }
const char* to_string(DesignFamily v) { return enum_table::name_in(kDesignFamily, v); }
bool from_string(std::string_view text, DesignFamily* v) { return enum_table::parse_in(kDesignFamily, text, v); }
std::string name_list(DesignFamily) { return enum_table::list_in(kDesignFamily); }
const char* to_string(InnerLoop v) { return enum_table::name_in(kInnerLoop, v); }
const char* to_string(PsiMethod v) { return enum_table::name_in(kPsiMethod, v); }
const char* to_string(JointType v) { return enum_table::name_in(kJointType, v); }
bool from_string(std::string_view text, DesignMethod* v) { return enum_table::parse_in(kDesignMethod, text, v); }
bool from_string(std::string_view text, InnerLoop* v) { return enum_table::parse_in(kInnerLoop, text, v); }
bool from_string(std::string_view text, PsiMethod* v) { return enum_table::parse_in(kPsiMethod, text, v); }
std::string name_list(DesignMethod) { return enum_table::list_in(kDesignMethod); }
std::string name_list(InnerLoop) { return enum_table::list_in(kInnerLoop); }
std::string name_list(PsiMethod) { return enum_table::list_in(kPsiMethod); }
const char* to_string(RobotEngine v) { return enum_table::name_in(kRobotEngine, v); }
bool from_string(std::string_view text, RobotEngine* v) { return enum_table::parse_in(kRobotEngine, text, v); }
std::string name_list(RobotEngine) { return enum_table::list_in(kRobotEngine); }

}  // namespace dyra
