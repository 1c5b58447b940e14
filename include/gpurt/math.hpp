#pragma once
/// \file math.hpp
/// Vector types (GLM) and the few scalar helpers the core needs on both sides.
#include "gpurt/config.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstdint>

namespace gpurt {

using Vec3 = glm::vec3;
using Vec4 = glm::vec4;

/// +infinity as a float, without <limits> (which nvcc does not mark __device__).
GPURT_HD GPURT_INLINE float infinity_f() { return __builtin_huge_valf(); }

/// The set bits of v (one instruction on the device).
GPURT_HD GPURT_INLINE int popcount_u32(std::uint32_t v) {
#if GPURT_DEVICE_CODE
    return __popc(v);
#else
    return __builtin_popcount(v);
#endif
}

GPURT_HD GPURT_INLINE float min_f(float a, float b) { return a < b ? a : b; }
GPURT_HD GPURT_INLINE float max_f(float a, float b) { return a > b ? a : b; }
GPURT_HD GPURT_INLINE float clamp_f(float x, float lo, float hi) { return min_f(max_f(x, lo), hi); }

GPURT_HD GPURT_INLINE Vec3 min_v(const Vec3& a, const Vec3& b) {
    return Vec3(min_f(a.x, b.x), min_f(a.y, b.y), min_f(a.z, b.z));
}
GPURT_HD GPURT_INLINE Vec3 max_v(const Vec3& a, const Vec3& b) {
    return Vec3(max_f(a.x, b.x), max_f(a.y, b.y), max_f(a.z, b.z));
}

/// Component `axis` (0, 1, 2) of v, with a run-time index that stays in registers.
GPURT_HD GPURT_INLINE float component(const Vec3& v, int axis) { return axis == 0 ? v.x : (axis == 1 ? v.y : v.z); }

/// Index (0, 1, 2) of the component of largest magnitude; ties go to the lower axis.
GPURT_HD GPURT_INLINE int max_abs_axis(const Vec3& v) {
    const float ax = v.x < 0.0f ? -v.x : v.x;
    const float ay = v.y < 0.0f ? -v.y : v.y;
    const float az = v.z < 0.0f ? -v.z : v.z;
    if (ax >= ay && ax >= az) return 0;
    return ay >= az ? 1 : 2;
}

/// x^y for the specular exponent; one spelling for host and device.
GPURT_HD GPURT_INLINE float pow_f(float x, float y) {
#if GPURT_DEVICE_CODE
    return ::powf(x, y);
#else
    return __builtin_powf(x, y);
#endif
}

GPURT_HD GPURT_INLINE float floor_f(float x) {
#if GPURT_DEVICE_CODE
    return ::floorf(x);
#else
    return __builtin_floorf(x);
#endif
}

/// Remainder of x / y with the sign of x (C's fmod).
GPURT_HD GPURT_INLINE float fmod_f(float x, float y) {
#if GPURT_DEVICE_CODE
    return ::fmodf(x, y);
#else
    return __builtin_fmodf(x, y);
#endif
}

/// e^x (Beer–Lambert absorption).
GPURT_HD GPURT_INLINE float exp_f(float x) {
#if GPURT_DEVICE_CODE
    return ::expf(x);
#else
    return __builtin_expf(x);
#endif
}

GPURT_HD GPURT_INLINE float sqrt_f(float x) {
#if GPURT_DEVICE_CODE
    return ::sqrtf(x);
#else
    return __builtin_sqrtf(x);
#endif
}

}  // namespace gpurt
