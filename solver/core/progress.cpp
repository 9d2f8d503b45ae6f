#include "core/progress.hpp"

#include <unistd.h>

#include <cmath>

namespace sphfdem {

namespace {
constexpr double terminal_refresh_s = 0.25;  // redraw rate on a terminal
constexpr double log_interval_s = 10.0;      // one plain line per this many seconds otherwise
}  // namespace

Progress::Progress(double end_time, std::FILE* stream, bool quiet)
    : end_time_(end_time),
      stream_(stream),
      quiet_(quiet),
      terminal_(stream != nullptr && isatty(fileno(stream)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_),
      interval_s_(terminal_ ? terminal_refresh_s : log_interval_s) {}

double Progress::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string Progress::line(long step, double time, double dt) const {
  const double wall = elapsed_s();
  const double fraction = end_time_ > 0.0 ? time / end_time_ : 1.0;
  char eta[32] = "?";
  if (fraction > 1e-6) std::snprintf(eta, sizeof eta, "%.1f s", wall * (1.0 - fraction) / fraction);
  char buffer[256];
  std::snprintf(buffer, sizeof buffer,
                "step %ld  t = %.6g / %.6g s (%.1f%%)  dt = %.3e s  wall %.1f s  left %s", step,
                time, end_time_, 100.0 * fraction, dt, wall, eta);
  return buffer;
}

void Progress::update(long step, double time, double dt) {
  if (quiet_ || stream_ == nullptr) return;
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_).count() < interval_s_) return;
  last_ = now;
  if (terminal_) {
    std::fprintf(stream_, "\r\033[K%s", line(step, time, dt).c_str());
  } else {
    std::fprintf(stream_, "[progress] %s\n", line(step, time, dt).c_str());
  }
  std::fflush(stream_);
}

void Progress::finish(long step, double time) {
  if (quiet_ || stream_ == nullptr) return;
  if (terminal_) std::fprintf(stream_, "\r\033[K");
  std::fprintf(stream_, "[done] %ld steps, t = %.6g s, wall %.2f s\n", step, time, elapsed_s());
  std::fflush(stream_);
}

}  // namespace sphfdem
