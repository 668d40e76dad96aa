#include "slicot_oracle.hpp"

#include <algorithm>
#include <complex>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <vector>

#ifdef DYRA_HAVE_SLICOT
extern "C" void ab13dd_(const char* dico, const char* jobe, const char* equil, const char* jobd, const int* n,
                        const int* m, const int* p, double* fpeak, double* a, const int* lda, double* e, const int* lde,
                        double* b, const int* ldb, double* c, const int* ldc, double* d, const int* ldd, double* gpeak,
                        const double* tol, int* iwork, double* dwork, const int* ldwork, std::complex<double>* cwork,
                        const int* lcwork, int* info, std::size_t, std::size_t, std::size_t, std::size_t);

#endif

namespace dyra::oracle {

#ifndef DYRA_HAVE_SLICOT
bool slicot_available() { return false; }
SlicotResult slicot_hinf_norm(const StateSpace&, double) {
  throw std::logic_error("slicot_hinf_norm: this build has no SLICOT");
}
#else
bool slicot_available() { return true; }

SlicotResult slicot_hinf_norm(const StateSpace& sys, double tolerance) {
  const int n = static_cast<int>(sys.states()), m = static_cast<int>(sys.inputs()), p = static_cast<int>(sys.outputs());
  Matrix a = sys.A, b = sys.B, c = sys.C, d = sys.D;  // column-major, as Fortran wants
  double e = 0.0;
  double fpeak[2] = {0.0, 1.0};
  double gpeak[2] = {0.0, 0.0};
  const int lda = std::max(1, n), lde = 1, ldb = std::max(1, n), ldc = std::max(1, p), ldd = std::max(1, p);
  const int ldwork = std::max(1, 15 * n * n + p * p + m * m + (6 * n + 3) * (p + m) + 4 * p * m + n * m + 22 * n +
                                     7 * std::min(p, m)) *
                     2;
  const int lcwork = std::max(1, (n + m) * (n + p) + 2 * std::min(p, m) + std::max(p, m)) * 2;
  std::vector<int> iwork(std::max(1, n));
  std::vector<double> dwork(ldwork);
  std::vector<std::complex<double> > cwork(lcwork);
  SlicotResult result;
  ab13dd_("C", "I", "N", "D", &n, &m, &p, fpeak, a.data(), &lda, &e, &lde, b.data(), &ldb, c.data(), &ldc, d.data(),
          &ldd, gpeak, &tolerance, iwork.data(), dwork.data(), &ldwork, cwork.data(), &lcwork, &result.info, 1, 1, 1,
          1);
  result.value = gpeak[1] == 0.0 ? std::numeric_limits<double>::infinity() : gpeak[0];
  result.frequency = fpeak[1] == 0.0 ? std::numeric_limits<double>::infinity() : fpeak[0];
  return result;
}

#endif

}  // namespace dyra::oracle
