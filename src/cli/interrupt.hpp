#pragma once
// What the long-running subcommands share: SIGINT and SIGTERM turned into a flag the run polls (it
// stops at its next sample, run or evaluation and keeps what it finished), whether progress is
// shown, and durations as people read them.

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <string>

namespace dyra::cli {

namespace detail {
inline std::atomic<bool> g_interrupted{false};
extern "C" inline void on_interrupt(int) { g_interrupted.store(true); }
}  // namespace detail

// While it lives, SIGINT and SIGTERM set the flag `cancel()` points to (cleared on construction);
// the default handlers come back when it goes.
class InterruptFlag {
 public:
  InterruptFlag() {
    detail::g_interrupted.store(false);
    previous_int_ = std::signal(SIGINT, detail::on_interrupt);
    previous_term_ = std::signal(SIGTERM, detail::on_interrupt);
  }
  ~InterruptFlag() {
    std::signal(SIGINT, previous_int_ == SIG_ERR ? SIG_DFL : previous_int_);
    std::signal(SIGTERM, previous_term_ == SIG_ERR ? SIG_DFL : previous_term_);
  }
  InterruptFlag(const InterruptFlag&) = delete;
  InterruptFlag& operator=(const InterruptFlag&) = delete;
  const std::atomic<bool>* cancel() const { return &detail::g_interrupted; }
  bool fired() const { return detail::g_interrupted.load(); }

 private:
  void (*previous_int_)(int) = SIG_DFL;
  void (*previous_term_)(int) = SIG_DFL;
};

// Progress goes to stderr when asked for (--progress), or on a terminal unless --quiet or --json.
inline bool show_progress(bool progress, bool quiet, bool json) {
  return progress || (!quiet && !json && ::isatty(STDERR_FILENO));
}

inline std::string duration_text(double seconds) {
  if (!std::isfinite(seconds)) return "?";
  const long s = static_cast<long>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}h{:02}m", s / 3600, (s / 60) % 60);
  if (s >= 60) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}s", s);
}

}  // namespace dyra::cli
