// The progress line (see progress.hpp).
#include "progress.hpp"

#include <cstdio>

#include <unistd.h>

namespace gpurt::cli {

ProgressLine::ProgressLine(bool enabled) : enabled_(enabled), start_(Clock::now()), last_(start_) {}

bool ProgressLine::wanted(bool quiet) { return !quiet && ::isatty(STDERR_FILENO) == 1; }

void ProgressLine::update(int done, int total) {
    if (!enabled_ || total <= 0) return;
    // A thread that finds another printing skips this report rather than wait.
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return;
    const Clock::time_point now = Clock::now();
    if (now - start_ < k_delay || (printed_ && now - last_ < k_interval)) return;
    last_ = now;
    printed_ = true;
    const double seconds = std::chrono::duration<double>(now - start_).count();
    const int percent = static_cast<int>(100.0 * done / total);
    std::fprintf(stderr, "\rgpurt: rendering %3d%% (%d/%d tiles), %.1f s\033[K", percent, done, total, seconds);
    std::fflush(stderr);
}

void ProgressLine::finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!printed_) return;
    std::fputs("\r\033[K", stderr);
    std::fflush(stderr);
    printed_ = false;
}

}  // namespace gpurt::cli
