#pragma once
/// \file cli/exit_codes.hpp
/// The exit statuses of the gpurt program (docs/cli.md lists them).

namespace gpurt::cli {

constexpr int k_exit_ok = 0;       ///< the image (or other output) was written
constexpr int k_exit_failure = 1;  ///< I/O failure, CUDA error, no GPU for --device gpu, internal error
constexpr int k_exit_usage = 2;    ///< bad scene file or bad command line; nothing written
/// Interrupted by signal `sig`: 128 + sig, as shells report it (130 for SIGINT, 143 for SIGTERM).
constexpr int exit_for_signal(int sig) { return 128 + sig; }

}  // namespace gpurt::cli
