#pragma once
/// \file io/parallel_for.hpp
/// A loop over [0, count) cut into bands, each band on its own thread (at most 16, one per
/// hardware thread), for the readers' placement work (io/gltf.hpp, io/obj.hpp) and the PNG
/// encoder's bands (io/png.hpp). Host-only. The job must
/// not call the cancel hook (ReadControl is asked from the calling thread only: ask it before
/// and after). An exception thrown in a band is rethrown here once every band has stopped,
/// that of the lowest band first, so the error the caller sees is the one the serial loop
/// would have met first when each band stops at its first error. Under an address-space limit
/// (RLIMIT_AS, docs/robustness.md) the loop runs on the calling thread alone, as the OBJ
/// reader does (each thread's malloc arena reserves 64 MiB of address space).
#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

#include <sys/resource.h>

namespace gpurt::detail {

/// True under an address-space limit (ulimit -v): a thread of its own then costs more than
/// a limit sized by the input pays for (its stack and its 64 MiB malloc arena).
inline bool address_space_limited() {
    struct rlimit as {};
    return ::getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY;
}

/// How many bands parallel_for cuts `count` into: one per `grain` items, at most one per
/// hardware thread and 16, at least 1; 1 under an address-space limit.
inline std::size_t parallel_bands(std::size_t count, std::size_t grain) {
    if (address_space_limited()) return 1;
    const std::size_t hw = std::min(16u, std::max(1u, std::thread::hardware_concurrency()));
    return std::max<std::size_t>(1, std::min(hw, count / std::max<std::size_t>(grain, 1)));
}

/// Calls job(band, begin, end) for `bands` consecutive ranges covering [0, count), band 0 on
/// this thread and each other on its own (one that cannot start runs here).
template <class Job>
void parallel_for_bands(std::size_t count, std::size_t bands, Job&& job) {
    bands = std::max<std::size_t>(1, bands);
    std::vector<std::exception_ptr> errors(bands);
    const auto run = [&](std::size_t b) {
        try {
            job(b, count * b / bands, count * (b + 1) / bands);
        } catch (...) { errors[b] = std::current_exception(); }
    };
    std::vector<std::thread> workers;
    workers.reserve(bands);  // before any thread starts: only a thread's start can fail below
    for (std::size_t b = 1; b < bands; ++b) {
        try {
            workers.emplace_back(run, b);
        } catch (...) {  // no thread (system_error, or bad_alloc for its state)
            run(b);
        }
    }
    run(0);
    for (std::thread& t : workers) t.join();
    for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);
}

/// parallel_for_bands with parallel_bands(count, grain) bands.
template <class Job>
void parallel_for(std::size_t count, std::size_t grain, Job&& job) {
    parallel_for_bands(count, parallel_bands(count, grain), job);
}

}  // namespace gpurt::detail
