#pragma once
/// \file cli/progress.hpp
/// The one-line progress report of a long render on stderr.
#include <chrono>
#include <mutex>

namespace gpurt::cli {

/// Rewrites one stderr line ("\rgpurt: rendering  42% ...") at most ten times a second, once
/// the render has run for k_delay; silent when disabled (--quiet, or stderr is not a terminal).
/// update() may be called from several threads at once.
class ProgressLine {
public:
    static constexpr std::chrono::milliseconds k_delay{1000};
    static constexpr std::chrono::milliseconds k_interval{100};

    explicit ProgressLine(bool enabled);
    /// Reports `done` of `total` work items.
    void update(int done, int total);
    /// Clears the line if anything was printed. Call once, after the render.
    void finish();

    /// Whether progress should be shown at all: not quiet and stderr is a terminal.
    static bool wanted(bool quiet);

private:
    using Clock = std::chrono::steady_clock;
    bool enabled_;
    bool printed_ = false;
    Clock::time_point start_;
    Clock::time_point last_;
    std::mutex mutex_;
};

}  // namespace gpurt::cli
