// A thread-safe progress bar on stderr: runs done / total, elapsed, ETA.
//
// Quiet (prints nothing) when disabled -- by default when stderr is not a
// terminal (isatty), so logs and test output stay clean. Redraws at most ten
// times a second; callable from OpenMP worker threads.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <mutex>
#include <string>

namespace thetad::verify {

class ProgressBar {
 public:
  /// `total` units of work; `enabled` false makes every call a no-op.
  ProgressBar(std::size_t total, bool enabled, std::FILE* out = stderr);
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  ~ProgressBar();

  /// True when stderr is a terminal (the default for `enabled`).
  [[nodiscard]] static bool stderr_is_terminal() noexcept;

  /// One unit done (`failed` counts it also as a failure shown on the bar).
  void tick(bool failed = false);
  /// Final redraw and newline (idempotent; also called by the destructor).
  void finish();

  [[nodiscard]] std::size_t done() const;

  /// The bar's text for the given state, without the leading '\r' (exposed for tests).
  [[nodiscard]] static std::string format(std::size_t done, std::size_t total, std::size_t failed,
                                          double elapsed_s, int width = 30);

 private:
  void draw_locked(bool force);

  std::size_t total_;
  bool enabled_;
  std::FILE* out_;
  mutable std::mutex mutex_;
  std::size_t done_ = 0;
  std::size_t failed_ = 0;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

/// "1h02m03s" / "2m03s" / "45s".
[[nodiscard]] std::string format_duration(double seconds);

}  // namespace thetad::verify
