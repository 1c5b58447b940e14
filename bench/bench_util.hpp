#pragma once
/// \file bench/bench_util.hpp
/// Small helpers shared by the benchmark programs: wall-clock timing, medians, and a
/// chunked parallel-for over rays for the CPU paths (ours and Embree's).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

namespace gpurt::bench {

inline double now_ms() {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

inline double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Calls body(begin, end) on chunks of `chunk` items from `threads` threads.
inline void parallel_chunks(std::size_t count, int threads, std::size_t chunk,
                            const std::function<void(std::size_t, std::size_t)>& body) {
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
        for (;;) {
            const std::size_t b = next.fetch_add(chunk);
            if (b >= count) return;
            body(b, std::min(count, b + chunk));
        }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
}

inline int hardware_threads() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

}  // namespace gpurt::bench
