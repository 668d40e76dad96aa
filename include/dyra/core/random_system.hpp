#pragma once
// Random stable continuous-time systems in the manner of MATLAB's rss, for the random Youla
// parameters of the paper's Figure 9 (document: README "Figure 9").
//
// Poles: one at a time, a complex pair with probability 1/2 (when two states are left),
// -exp(N(0,1)) +- 3 exp(N(0,1)) j; else a real pole -exp(N(0,1)), which repeats the previous real
// pole with probability 0.05. A is the real modal form in random orthogonal coordinates (Haar);
// B, C and D have N(0,1) entries, each set to zero with probability 1/4.

#include "dyra/core/sampling.hpp"
#include "dyra/core/state_space.hpp"

namespace dyra {

StateSpace random_stable_system(RandomStream& stream, Index order, Index inputs, Index outputs);

}  // namespace dyra
