#pragma once
/// \file cpu/simd.hpp
/// The one place that knows the host's vector instruction sets: which ones this build can
/// emit, which ones the running CPU has, and the intrinsics header. The wide traversal
/// (cpu/wide_bvh.hpp) is compiled once per instruction set from cpu/wide_traverse.inc and
/// picks one at run time, so a binary built for plain x86-64 still uses AVX2 where the CPU
/// has it and runs on a CPU without it. Intrinsics rather than a library: Highway's run-time
/// dispatch re-includes a source file per target (it fits a .cc file, not a header-only
/// library), and std::experimental::simd has no run-time dispatch at all; the kernels here
/// are a few dozen lines of compares, minimums and maximums. Host only: nvcc never sees it.
#include <cstdint>

#if !defined(__CUDACC__) && (defined(__x86_64__) || defined(_M_X64)) && defined(__GNUC__)
#define GPURT_SIMD_X86 1
#include <immintrin.h>
#else
#define GPURT_SIMD_X86 0
#endif

namespace gpurt {

/// The instruction sets of the wide traversal, in order of preference.
enum class SimdIsa : int {
    scalar = 0,  ///< portable C++, one lane at a time (any CPU; the reference of the others)
    sse = 1,     ///< SSE2 (every x86-64 CPU): 4 lanes, two steps per 8-wide node
    avx2 = 2,    ///< AVX2: one 8-lane step per node
};

inline const char* simd_isa_name(SimdIsa isa) {
    switch (isa) {
        case SimdIsa::avx2: return "avx2";
        case SimdIsa::sse: return "sse";
        default: return "scalar";
    }
}

/// Whether the running CPU (and this build) can execute `isa`.
inline bool simd_isa_supported(SimdIsa isa) {
    switch (isa) {
        case SimdIsa::scalar: return true;
#if GPURT_SIMD_X86
        case SimdIsa::sse: return true;  // part of x86-64
        case SimdIsa::avx2: return __builtin_cpu_supports("avx2") != 0;
#endif
        default: return false;
    }
}

/// The best instruction set the running CPU supports.
inline SimdIsa best_simd_isa() {
    if (simd_isa_supported(SimdIsa::avx2)) return SimdIsa::avx2;
    if (simd_isa_supported(SimdIsa::sse)) return SimdIsa::sse;
    return SimdIsa::scalar;
}

/// Index of the lowest set bit of a non-zero mask.
inline int lowest_bit(std::uint32_t m) { return __builtin_ctz(m); }

}  // namespace gpurt
