#pragma once
/// \file config.hpp
/// The one place that decides how core code is compiled for host and device.
/// Every core header includes this first; no other header spells
/// `__host__ __device__` itself (STYLE.md: one macro, one implementation).

#if defined(__CUDACC__)
#define GPURT_HD __host__ __device__
#define GPURT_DEVICE __device__
#define GPURT_INLINE __forceinline__
#else
#define GPURT_HD
#define GPURT_DEVICE
#define GPURT_INLINE inline
#endif

/// True while compiling the device side of a CUDA translation unit.
#if defined(__CUDA_ARCH__)
#define GPURT_DEVICE_CODE 1
#else
#define GPURT_DEVICE_CODE 0
#endif

// GLM 0.9.9.8 detects nvcc by itself (it includes <cuda.h> for CUDA_VERSION) and
// marks its functions __host__ __device__. Do not define GLM_FORCE_CUDA: that path
// skips the include and its version check then rejects CUDA 13.
#if !defined(GLM_FORCE_XYZW_ONLY)
#define GLM_FORCE_XYZW_ONLY
#endif

#define GPURT_VERSION_MAJOR 0
#define GPURT_VERSION_MINOR 1
#define GPURT_VERSION_PATCH 0
#define GPURT_VERSION_STRING "0.1.0"
