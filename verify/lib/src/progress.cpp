#include "thetad/verify/progress.hpp"

#include <unistd.h>

#include <cmath>

#include <fmt/format.h>

namespace thetad::verify {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "--";
  const long s = std::lround(seconds);
  if (s >= 3600) return fmt::format("{}h{:02}m{:02}s", s / 3600, (s / 60) % 60, s % 60);
  if (s >= 60) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}s", s);
}

ProgressBar::ProgressBar(std::size_t total, bool enabled, std::FILE* out)
    : total_(total), enabled_(enabled), out_(out), start_(std::chrono::steady_clock::now()), last_draw_(start_) {
  if (enabled_) {
    std::lock_guard lock(mutex_);
    draw_locked(true);
  }
}

ProgressBar::~ProgressBar() { finish(); }

bool ProgressBar::stderr_is_terminal() noexcept { return ::isatty(STDERR_FILENO) == 1; }

std::size_t ProgressBar::done() const {
  std::lock_guard lock(mutex_);
  return done_;
}

void ProgressBar::tick(bool failed) {
  std::lock_guard lock(mutex_);
  ++done_;
  if (failed) ++failed_;
  if (enabled_) draw_locked(false);
}

void ProgressBar::finish() {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (!enabled_) return;
  draw_locked(true);
  std::fputc('\n', out_);
  std::fflush(out_);
}

std::string ProgressBar::format(std::size_t done, std::size_t total, std::size_t failed, double elapsed_s, int width) {
  const double frac = total == 0 ? 1.0 : static_cast<double>(done) / static_cast<double>(total);
  const int filled = static_cast<int>(std::floor(frac * width));
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(static_cast<std::size_t>(width), '.');
  const double eta = done == 0 ? std::nan("") : elapsed_s * static_cast<double>(total - done) / static_cast<double>(done);
  std::string text = fmt::format("[{}] {}/{} runs {:3.0f}%  elapsed {}  ETA {}", bar, done, total, 100.0 * frac,
                                 format_duration(elapsed_s), done == total ? std::string("0s") : format_duration(eta));
  if (failed > 0) text += fmt::format("  failed {}", failed);
  return text;
}

void ProgressBar::draw_locked(bool force) {
  const auto now = std::chrono::steady_clock::now();
  if (!force && done_ != total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  // \r + erase-line keeps the bar on one terminal line.
  std::fputs(("\r\x1b[2K" + format(done_, total_, failed_, elapsed)).c_str(), out_);
  std::fflush(out_);
}

}  // namespace thetad::verify
