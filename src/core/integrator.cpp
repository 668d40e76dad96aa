#include "dyra/core/integrator.hpp"

namespace dyra {

void BogackiShampine::resize(Index size) {
  for (Vector* v : {&k1_, &k2_, &k3_, &k4_, &stage_, &y_new_}) v->setZero(size);
}

}  // namespace dyra
