#include "dyra/mpi/distributed.hpp"

#include <fmt/format.h>

#include <bit>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include "core/packing.hpp"

#ifdef DYRA_WITH_MPI
// The C API only: the deprecated C++ bindings would need libmpi_cxx.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace dyra {

namespace {
int g_rank = 0;
int g_size = 1;
bool g_mpi = false;

// Whether an MPI starter launched this process (Open MPI, MPICH/Hydra, Slurm PMI/PMIx).
bool launched_by_mpi() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK", "MPI_LOCALNRANKS"})
    if (std::getenv(var)) return true;
  return false;
}

}  // namespace

void Cluster::init(int* argc, char*** argv) {
#ifdef DYRA_WITH_MPI
  if (!launched_by_mpi()) return;
  int provided = 0;
  // Only the main thread calls MPI; the thread pools and rank 0's local worker never do.
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  g_mpi = true;
#else
  (void)argc;
  (void)argv;
#endif
}

void Cluster::finalize() {
#ifdef DYRA_WITH_MPI
  if (g_mpi) MPI_Finalize();
  g_mpi = false;
#endif
}

int Cluster::rank() { return g_rank; }
int Cluster::size() { return g_size; }

bool Cluster::compiled_with_mpi() {
#ifdef DYRA_WITH_MPI
  return true;
#else
  return false;
#endif
}

void Cluster::broadcast(std::string& bytes) {
#ifdef DYRA_WITH_MPI
  if (!g_mpi || g_size == 1) return;
  std::uint64_t size = bytes.size();
  MPI_Bcast(&size, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  bytes.resize(size);
  MPI_Bcast(bytes.data(), static_cast<int>(size), MPI_CHAR, 0, MPI_COMM_WORLD);
#else
  (void)bytes;
#endif
}

void Cluster::abort(const std::string& message, int code) {
  if (!message.empty()) std::fprintf(stderr, "%s\n", message.c_str());
  std::fflush(stderr);
#ifdef DYRA_WITH_MPI
  if (g_mpi) {
    // A rank without the message waits first, so that rank 0 (which reports) is not killed by this
    // abort before its message is out; an error of this rank alone still ends the run.
    if (message.empty() && rank() != 0) std::this_thread::sleep_for(std::chrono::seconds(2));
    MPI_Abort(MPI_COMM_WORLD, code);
  }
#endif
  std::exit(code);
}

std::vector<std::uint64_t> pack_summary(const MonteCarloSummary& s) {
  std::vector<std::uint64_t> w;
  pack_fields(w, s);
  return w;
}

MonteCarloSummary unpack_summary(const std::vector<std::uint64_t>& w, const MonteCarloSummary& shape) {
  MonteCarloSummary s = shape;
  std::size_t k = 0;
  unpack_fields(w, k, s);
  if (k != w.size()) throw std::runtime_error("unpack_summary: trailing words");
  return s;
}

MonteCarloSummary run_monte_carlo_distributed(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                              const MonteCarloOptions& options) {
  if (!Cluster::distributed()) return run_monte_carlo(model, bounds, options);
#ifdef DYRA_WITH_MPI
  const std::uint64_t n = options.sample_count();
  const auto r = static_cast<std::uint64_t>(Cluster::rank()), k = static_cast<std::uint64_t>(Cluster::size());
  MonteCarloOptions part = options;
  part.range_begin = n * r / k;
  part.range_end = n * (r + 1) / k;
  const auto start = std::chrono::steady_clock::now();
  MonteCarloSummary mine;
  if (part.range_end > part.range_begin) {
    mine = run_monte_carlo(model, bounds, part);
  } else {
    mine.options = part;
    mine.bounds = bounds;
    mine.samples = n;
    mine.samples_checked = 0;
  }
  const std::vector<std::uint64_t> words = pack_summary(mine);
  const int count = static_cast<int>(words.size());
  std::vector<int> counts(Cluster::rank() == 0 ? Cluster::size() : 0), offsets;
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<std::uint64_t> all;
  if (Cluster::rank() == 0) {
    int total = 0;
    for (int c : counts) offsets.push_back(total), total += c;
    all.resize(static_cast<std::size_t>(total));
  }
  MPI_Gatherv(words.data(), count, MPI_UINT64_T, all.data(), counts.data(), offsets.data(), MPI_UINT64_T, 0,
              MPI_COMM_WORLD);
  if (Cluster::rank() != 0) return mine;
  std::vector<MonteCarloSummary> parts;
  for (int p = 0; p < Cluster::size(); ++p) {
    const std::vector<std::uint64_t> slice(all.begin() + offsets[p], all.begin() + offsets[p] + counts[p]);
    MonteCarloSummary s = unpack_summary(slice, mine);
    if (s.samples_checked > 0 || s.status != MonteCarloStatus::kNotRun) parts.push_back(std::move(s));
  }
  MonteCarloSummary merged = merge_monte_carlo(model, parts);
  merged.options = options;
  merged.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return merged;
#else
  return run_monte_carlo(model, bounds, options);
#endif
}

namespace {
constexpr std::uint64_t kStop = ~std::uint64_t{0};
constexpr int kTagRequest = 1, kTagWork = 2, kTagResult = 3;

// Rank 0's bookkeeping: the next item to hand out, the results waiting for in-order delivery.
struct Dispatcher {
  Dispatcher(const std::vector<std::size_t>& items, const std::atomic<bool>* stop) : todo(items), cancel(stop) {}
  const std::vector<std::size_t>& todo;
  const std::atomic<bool>* cancel;
  std::mutex mutex;
  std::size_t next = 0;       // into todo: the next item to hand out
  std::size_t delivered = 0;  // into todo: the next item to deliver
  std::map<std::size_t, std::string> results;
  bool failed = false;  // an empty (cancelled) result: delivery stops there

  bool cancelled() const { return cancel && cancel->load(); }
  // The next item, or kStop.
  std::uint64_t take() {
    std::lock_guard<std::mutex> lock(mutex);
    if (cancelled() || failed || next == todo.size()) return kStop;
    return todo[next++];
  }
  void store(std::size_t item, std::string text) {
    std::lock_guard<std::mutex> lock(mutex);
    if (text.empty()) failed = true;
    results[item] = std::move(text);
  }
  // Delivers the complete in-order prefix.
  void flush(const std::function<void(std::size_t, const std::string&)>& deliver) {
    for (;;) {
      std::string text;
      std::size_t item = 0;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (delivered == todo.size()) return;
        auto it = results.find(todo[delivered]);
        if (it == results.end() || it->second.empty()) return;
        item = it->first;
        text = std::move(it->second);
        results.erase(it);
        ++delivered;
      }
      deliver(item, text);
    }
  }
};
}  // namespace

bool run_items_distributed(const std::vector<std::size_t>& todo, const std::function<std::string(std::size_t)>& compute,
                           const std::function<void(std::size_t, const std::string&)>& deliver,
                           const std::atomic<bool>* cancel) {
  if (!Cluster::distributed()) {
    for (std::size_t item : todo) {
      if (cancel && cancel->load()) return false;
      const std::string text = compute(item);
      if (text.empty()) return false;
      deliver(item, text);
    }
    return true;
  }
#ifdef DYRA_WITH_MPI
  if (Cluster::rank() != 0) {
    // Worker: ask, compute, answer (the answer asks for the next item).
    std::uint64_t none = 0;
    MPI_Send(&none, 1, MPI_UINT64_T, 0, kTagRequest, MPI_COMM_WORLD);
    for (;;) {
      std::uint64_t item = 0;
      MPI_Recv(&item, 1, MPI_UINT64_T, 0, kTagWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (item == kStop) return true;
      std::string text = compute(static_cast<std::size_t>(item));
      std::vector<char> message(sizeof(std::uint64_t) + text.size());
      std::memcpy(message.data(), &item, sizeof item);
      std::memcpy(message.data() + sizeof item, text.data(), text.size());
      MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, 0, kTagResult, MPI_COMM_WORLD);
    }
  }
  // Rank 0: dispatch to the workers from this thread, compute in a second one, deliver in order.
  Dispatcher d(todo, cancel);
  std::thread local([&] {
    for (std::uint64_t item = d.take(); item != kStop; item = d.take()) {
      d.store(static_cast<std::size_t>(item), compute(static_cast<std::size_t>(item)));
    }
  });
  int stopped = 0;
  const int workers = Cluster::size() - 1;
  std::vector<char> buffer;
  while (stopped < workers) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      d.flush(deliver);
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      continue;
    }
    int bytes = 0;
    MPI_Get_count(&status, MPI_CHAR, &bytes);
    buffer.resize(static_cast<std::size_t>(std::max(bytes, 8)));
    MPI_Recv(buffer.data(), bytes, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (status.MPI_TAG == kTagResult) {
      std::uint64_t item = 0;
      std::memcpy(&item, buffer.data(), sizeof item);
      d.store(static_cast<std::size_t>(item), std::string(buffer.data() + sizeof item, buffer.data() + bytes));
    }
    const std::uint64_t next = d.take();
    MPI_Send(&next, 1, MPI_UINT64_T, status.MPI_SOURCE, kTagWork, MPI_COMM_WORLD);
    if (next == kStop) ++stopped;
    d.flush(deliver);
  }
  local.join();
  d.flush(deliver);
  return d.delivered == todo.size();
#else
  return false;
#endif
}

}  // namespace dyra
