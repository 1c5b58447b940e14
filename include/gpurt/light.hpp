#pragma once
/// \file light.hpp
/// Point light source of the scene format (SPEC §1, thesis §2.3).
#include "gpurt/math.hpp"

namespace gpurt {

/// A point light (no falloff with distance; §2.3).
struct PointLight {
    Vec3 position;
    Vec3 color;  ///< linear RGB; components above 1 make a brighter light
};
static_assert(sizeof(PointLight) == 24, "PointLight crosses to the device as 24 bytes");

}  // namespace gpurt
