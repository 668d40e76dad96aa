// The per-sample path allocates nothing once a thread's workspace is warm. malloc is interposed
// (glibc) to count calls from this thread while the counter is armed.

#include <gtest/gtest.h>

#include <cstdlib>

#include "dyra/core/montecarlo.hpp"
#include "dyra/core/youla_controller.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/robot/inner_loop.hpp"
#include "dyra/robot/robot_plant.hpp"
#include "sanitizers.hpp"

#if !DYRA_UNDER_ASAN
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* __libc_memalign(std::size_t, std::size_t);

namespace {
thread_local bool g_armed = false;
thread_local long g_allocations = 0;
}  // namespace

void count_allocation() {
  ++g_allocations;
  if (std::getenv("DYRA_ABORT_ON_ALLOCATION")) std::abort();  // for finding one under gdb
}

extern "C" void* malloc(std::size_t size) {
  if (g_armed) count_allocation();
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
  if (g_armed) count_allocation();
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t size) {
  if (g_armed) count_allocation();
  return __libc_realloc(p, size);
}
extern "C" void* memalign(std::size_t alignment, std::size_t size) {
  if (g_armed) count_allocation();
  return __libc_memalign(alignment, size);
}
extern "C" int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  if (g_armed) count_allocation();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;
}
extern "C" void* aligned_alloc(std::size_t alignment, std::size_t size) {
  if (g_armed) count_allocation();
  return __libc_memalign(alignment, size);
}
#endif

namespace dyra {
namespace {

// What the certified engine does for one sample, through the public pieces it is made of.
struct Outcome {
  int unstable = 0, certified = 0, norms = 0;
};
void one_sample(const DualYoulaModel& model, const DeltaSampler& sampler, const UncertaintyBounds& bounds,
                std::uint64_t i, double& gamma, SampleWorkspace& ws, Outcome& out) {
  sampler.sample(i, bounds, ws.sampler, ws.delta);
  const SampleEvaluation e = check_sample(model, ws.delta, ws);
  if (!e.stable) {
    ++out.unstable;
    return;
  }
  if (e.settled) return;
  if (gamma > 0.0 && ws.hinf.certify_below(ws.dual_youla.system, gamma * (1 - 1e-6))) {
    ++out.certified;
    return;
  }
  const HinfSummary h = ws.hinf.norm_of_stable(ws.dual_youla.system, ws.poles);
  ++out.norms;
  gamma = std::max(gamma, h.value);
}

void expect_no_allocation(const std::string& config_name, const std::vector<std::string>& overrides) {
#if DYRA_UNDER_ASAN
  GTEST_SKIP() << "malloc is ASan's under the sanitizer build";
#else
  const Config c = load_config(std::string(DYRA_SOURCE_DIR) + "/configs/" + config_name + ".toml", overrides);
  const DualYoulaModel model = c.make_model();
  const DeltaSampler sampler(model.uncertainty(), 5);
  SampleWorkspace ws(model, c.monte_carlo.hinf);
  double gamma = -1.0;
  Outcome warm, hot;
  for (std::uint64_t i = 0; i < 200; ++i) one_sample(model, sampler, c.bounds, i, gamma, ws, warm);
  // Restart the running maximum so the armed stretch also computes full norms.
  gamma = -1.0;
  g_allocations = 0;
  g_armed = true;
  for (std::uint64_t i = 200; i < 1200; ++i) one_sample(model, sampler, c.bounds, i, gamma, ws, hot);
  g_armed = false;
  EXPECT_EQ(g_allocations, 0) << config_name;
  EXPECT_GT(hot.norms, 0) << "the armed stretch must exercise full norms";
  EXPECT_GT(hot.certified + hot.unstable, 0);
#endif
}

TEST(NoAllocation, PlanarElbowStaticPd) { expect_no_allocation("elbow_aid", {}); }
TEST(NoAllocation, PlanarElbowDynamicPd) { expect_no_allocation("elbow_aid_filtered", {}); }
TEST(NoAllocation, PlanarElbowUnstableSamples) { expect_no_allocation("elbow_sid", {}); }
TEST(NoAllocation, P560) { expect_no_allocation("p560", {}); }
// Stiff gains: the certificate goes through the reciprocal system (and at times the unsquared Hamiltonian).
TEST(NoAllocation, StiffGainsCertifyThroughTheReciprocalSystem) {
  expect_no_allocation("elbow_aid", {"controller.Kp=24", "controller.Kd=6000"});
}

// The closed-loop simulation's step loop (inner loop, KDL forward dynamics, Bogacki-Shampine, the
// discrete K(Q)) allocates nothing once its workspace is warm, with the time series off.
TEST(NoAllocation, P560ClosedLoopSimulation) {
#if DYRA_UNDER_ASAN
  GTEST_SKIP() << "malloc is ASan's under the sanitizer build";
#else
  const Config c = load_config(std::string(DYRA_SOURCE_DIR) + "/configs/p560.toml");
  const DualYoulaModel model = c.make_model();
  const RobotFile file = load_robot_file(std::string(DYRA_SOURCE_DIR) + "/models/p560.toml");
  const RobotModel truth(with_payload(file.robot, 0.8, file.payload_offset));
  Estimate estimate;
  estimate.loop = InnerLoop::kAID;
  estimate.payload = PayloadRange{};
  const InverseDynamicsLaw law(truth.description(), file.robot, estimate, Vector(), 1e-3);
  RobotPlant plant(truth, law, 1e-3);
  const SinusoidTrajectory reference =
      load_trajectory_toml(std::string(DYRA_SOURCE_DIR) + "/models/p560_trajectory.toml", 6);
  YoulaParameter q = zero_parameter(model);
  q.system.A = -Matrix::Identity(2, 2);
  q.system.B = Matrix::Zero(2, 30);
  q.system.B(0, 0) = q.system.B(1, 7) = 1.0;
  q.system.C = Matrix::Zero(6, 2);
  q.system.C(0, 0) = q.system.C(1, 1) = 0.5;
  Vector x0 = Vector::Zero(12);
  x0.head(6) = reference.q0;
  SimulationOptions options;
  options.duration = 0.5;
  options.record = false;
  for (bool continuous : {false, true}) {
    options.continuous_controller = continuous;
    const StateSpace k = implemented_controller(model, q, continuous, options.ts);
    SimulationWorkspace ws;
    (void)simulate(plant, k, reference, x0, options, ws);  // warm
    g_allocations = 0;
    g_armed = true;
    const SimulationSummary s = simulate(plant, k, reference, x0, options, ws);
    g_armed = false;
    EXPECT_TRUE(s.stable()) << s.reason;
    EXPECT_GT(s.integrator.steps, 100);
    EXPECT_EQ(g_allocations, 0) << (continuous ? "continuous" : "discrete");
  }
#endif
}

TEST(NoAllocation, TheCounterSeesAllocations) {
#if DYRA_UNDER_ASAN
  GTEST_SKIP();
#else
  g_allocations = 0;
  g_armed = true;
  Matrix m(40, 40);
  m.setZero();
  g_armed = false;
  EXPECT_GE(g_allocations, 1);
#endif
}

}  // namespace
}  // namespace dyra
