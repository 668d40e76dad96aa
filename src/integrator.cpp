#include "dyra/integrator.hpp"

namespace dyra {

const char* to_string(IntegrationStatus status) {
  switch (status) {
    case IntegrationStatus::kOk:
      return "ok";
    case IntegrationStatus::kStepTooSmall:
      return "step_too_small";
    case IntegrationStatus::kNonFinite:
      return "non_finite";
  }
  return "unknown";
}

void BogackiShampine::resize(Index size) {
  for (Vector* v : {&k1_, &k2_, &k3_, &k4_, &stage_, &y_new_}) v->setZero(size);
}

}  // namespace dyra
