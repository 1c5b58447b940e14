#pragma once
/// \file material.hpp
/// Surface material of the scene format (SPEC §1, thesis appendix B).
#include "gpurt/math.hpp"

namespace gpurt {

/// Coefficients of the shading of §2.3 and the ray tree of §5.
struct Material {
    float shininess;     ///< specular exponent
    float specular;      ///< specular weight k_s
    float reflection;    ///< weight of the mirror branch, [0, 1]
    float refraction;    ///< index of refraction of the object's inside, > 0
    float transparency;  ///< weight of the refracted branch, [0, 1]
};
static_assert(sizeof(Material) == 20, "Material crosses to the device as 20 bytes");

}  // namespace gpurt
