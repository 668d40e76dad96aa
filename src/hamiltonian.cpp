#include "dyra/hamiltonian.hpp"

namespace dyra {
// The sizes dyra instantiates: the elbow (8, 10 states: static, filtered-PD K0), the P560 (24, 30)
// and the dynamic-size fallback.
template class BasicSquareReducedHamiltonian<8>;
template class BasicSquareReducedHamiltonian<10>;
template class BasicSquareReducedHamiltonian<24>;
template class BasicSquareReducedHamiltonian<30>;
template class BasicSquareReducedHamiltonian<Eigen::Dynamic>;
}  // namespace dyra
