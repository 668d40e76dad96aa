#pragma once
// NLopt's local searches, with their endings handled in one place (bounds, refine, certify). NLopt
// is a private dependency: this header is not installed.

#include <exception>
#include <nlopt.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace dyra::detail {

enum class LocalSearchEnd {
  kConverged,  // a stopping tolerance or the evaluation budget was met
  kStopped,    // the objective asked to stop (threw nlopt::forced_stop)
  kRoundoff,   // rounding stalled the search (typical at a nonsmooth maximum)
  kFailed,     // NLopt's generic failure
};

// Sets `objective` (to maximize or minimize) on `opt` and runs it from `x`. Every ending above
// leaves in `x` the best point NLopt reached; the caller decides what it is worth. An exception
// the objective throws (other than forced_stop) ends the search and is rethrown here: NLopt would
// otherwise turn it into its generic failure and the search would end silently.
inline LocalSearchEnd run_local_search(nlopt::opt& opt, bool maximize, nlopt::func objective, void* data,
                                       std::vector<double>& x, double& value) {
  struct Guard {
    nlopt::func objective;
    void* data;
    std::exception_ptr error;
  } guard{objective, data, nullptr};
  const nlopt::func guarded = [](unsigned n, const double* at, double* gradient, void* raw) -> double {
    Guard& g = *static_cast<Guard*>(raw);
    try {
      return g.objective(n, at, gradient, g.data);
    } catch (const nlopt::forced_stop&) {
      throw;
    } catch (...) {
      g.error = std::current_exception();
      throw nlopt::forced_stop();
    }
  };
  if (maximize)
    opt.set_max_objective(guarded, &guard);
  else
    opt.set_min_objective(guarded, &guard);
  try {
    opt.optimize(x, value);
    return LocalSearchEnd::kConverged;
  } catch (const nlopt::forced_stop&) {
    if (guard.error) std::rethrow_exception(guard.error);
    return LocalSearchEnd::kStopped;
  } catch (const nlopt::roundoff_limited&) {
    return LocalSearchEnd::kRoundoff;
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()) != "nlopt failure") throw;
    return LocalSearchEnd::kFailed;
  }
}

}  // namespace dyra::detail
