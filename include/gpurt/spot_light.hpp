#pragma once
/// \file spot_light.hpp
/// The two light kinds that glTF's KHR_lights_punctual adds to the point light (scene format
/// 1.2 tags <SpotLight> and <DirectionalLight>, docs/scene-format.md): a spot light, a point
/// light whose color fades from its axis out to a cone, and a directional light, a light at
/// infinity that lights every point from one direction. Like the point light of §2.3 neither
/// falls off with distance. Shading itself (diffuse, specular, the shadow ray) is shading.hpp's
/// light_term for both.
#include "gpurt/math.hpp"

namespace gpurt {

/// A spot light at `position` pointing along unit `direction`: full `color` within the inner
/// cone (angle to the axis ≤ inner angle), nothing outside the outer cone, and between them
/// the smooth falloff of spot_factor.
struct alignas(16) SpotLight {
    Vec3 position;
    float cos_outer;  ///< cosine of the outer cone's half angle, in [-1, 1]
    Vec3 direction;   ///< unit axis of the cone, from the light outwards
    float cos_inner;  ///< cosine of the inner cone's half angle, >= cos_outer
    Vec3 color;       ///< linear RGB on the axis
    float pad;
};
static_assert(sizeof(SpotLight) == 48, "SpotLight crosses to the device as 48 bytes");

/// A light at infinity whose parallel rays travel along unit `direction` (the sun).
struct alignas(16) DirectionalLight {
    Vec3 direction;  ///< unit direction the light travels (from the light towards the scene)
    float pad;
    Vec3 color;  ///< linear RGB
    float pad1;
};
static_assert(sizeof(DirectionalLight) == 32, "DirectionalLight crosses to the device as 32 bytes");

/// Fraction of a spot light's color that reaches a point seen from the light at unit direction
/// `to_point`: with c = cos of the angle between `to_point` and the axis,
/// t = clamp((c − cos_outer) / (cos_inner − cos_outer), 0, 1) and the factor is t² (the falloff
/// glTF's KHR_lights_punctual suggests). Equal cones make a hard edge: 1 where c ≥ cos_outer,
/// else 0. NaN in, 0 out.
GPURT_HD GPURT_INLINE float spot_factor(const SpotLight& light, const Vec3& to_point) {
    const float c = glm::dot(to_point, light.direction);
    const float span = light.cos_inner - light.cos_outer;
    if (!(span > 0.0f)) return c >= light.cos_outer ? 1.0f : 0.0f;
    const float t = clamp_f((c - light.cos_outer) / span, 0.0f, 1.0f);
    return t == t ? t * t : 0.0f;
}

}  // namespace gpurt
