#pragma once
/// \file load.hpp
/// Loads of trivially copyable records from arrays the kernels only read (scene, BVH, rays).
#include "gpurt/config.hpp"

namespace gpurt {

/// Copies a 16-byte-aligned POD of whole 16-byte words from read-only memory. On the GPU
/// each word is one read-only-cache load (LDG.128 through the texture path): nvcc cannot
/// prove the scene's arrays read-only by itself, and otherwise splits the copy into scalar
/// loads. On the host, a plain copy.
template <class T>
GPURT_HD GPURT_INLINE T load_readonly(const T* p) {
    static_assert(sizeof(T) % 16 == 0 && alignof(T) == 16, "whole 16-byte words");
#if GPURT_DEVICE_CODE
    T out;
    const float4* src = reinterpret_cast<const float4*>(p);
    float4* dst = reinterpret_cast<float4*>(&out);
#pragma unroll
    for (int i = 0; i < static_cast<int>(sizeof(T) / 16); ++i) dst[i] = __ldg(src + i);
    return out;
#else
    return *p;
#endif
}

}  // namespace gpurt
