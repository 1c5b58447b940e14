#pragma once
/// \file shading.hpp
/// Local illumination at a hit: diffuse (§2.3.3) and specular (§2.3.4) terms of every
/// point light that a shadow ray reaches (SPEC §4), area lights as grids of point lights
/// (SPEC §8.3), spot and directional lights (spot_light.hpp), hard or filtered shadows
/// (SPEC §8.6). No ambient term.
#include "gpurt/intersect.hpp"
#include "gpurt/refraction.hpp"
#include "gpurt/render_settings.hpp"

namespace gpurt {

/// Rays traced, by kind (SPEC: rays/second counts every ray).
struct RayCounts {
    std::uint64_t primary;
    std::uint64_t shadow;
    std::uint64_t reflection;
    std::uint64_t refraction;
    GPURT_HD std::uint64_t total() const { return primary + shadow + reflection + refraction; }
    GPURT_HD RayCounts& operator+=(const RayCounts& o) {
        primary += o.primary;
        shadow += o.shadow;
        reflection += o.reflection;
        refraction += o.refraction;
        return *this;
    }
};

/// Diffuse and specular light of a light seen from hit point p in unit direction `l`, its
/// shadow ray from `origin` along `shadow_dir` (unit) up to `shadow_len` (infinity for a light
/// at infinity) (SPEC §4, §8.6): 0 when n·L ≤ 0 (no shadow ray then), else visible ·
/// [C_o ⊙ C_L · n·L + k_s · C_L · max(0, R·L)^shininess] where visible is 1 or 0 (hard
/// shadows) or the transmittance of the shadow ray (filtered).
GPURT_HD GPURT_INLINE Vec3 light_term_toward(const SceneView& scene, bool filtered, const Vec3& l, const Vec3& origin,
                                             const Vec3& shadow_dir, float shadow_len, const Vec3& n, const Vec3& r,
                                             const Vec3& color, const Material& m, const Vec3& light_color,
                                             std::uint64_t& shadow_rays) {
    const float n_dot_l = glm::dot(n, l);
    if (!(n_dot_l > 0.0f)) return Vec3(0.0f);
    ++shadow_rays;
    const Ray shadow{origin, 0.0f, shadow_dir, shadow_len};
    float visible = 1.0f;
    if (filtered) {
        visible = transmittance(scene, shadow);
        if (!(visible > 0.0f)) return Vec3(0.0f);
    } else if (occluded(scene, shadow)) {
        return Vec3(0.0f);
    }
    const float r_dot_l = max_f(0.0f, glm::dot(r, l));
    const Vec3 lit = color * light_color * n_dot_l + (m.specular * pow_f(r_dot_l, m.shininess)) * light_color;
    return filtered ? visible * lit : lit;
}

/// light_term_toward of one point light source at `light_pos` with color `light_color`; the
/// shadow ray goes from the offset origin to the light itself: objects beyond it cast no shadow.
GPURT_HD GPURT_INLINE Vec3 light_term(const SceneView& scene, bool filtered, const Vec3& p, const Vec3& origin,
                                      const Vec3& n, const Vec3& r, const Vec3& color, const Material& m,
                                      const Vec3& light_pos, const Vec3& light_color, std::uint64_t& shadow_rays) {
    const Vec3 to_light = light_pos - p;
    const float dist = glm::length(to_light);
    if (!(dist > 0.0f)) return Vec3(0.0f);
    const Vec3 l = to_light * (1.0f / dist);
    if (!(glm::dot(n, l) > 0.0f)) return Vec3(0.0f);
    const Vec3 origin_to_light = light_pos - origin;
    const float shadow_len = glm::length(origin_to_light);
    return light_term_toward(scene, filtered, l, origin, origin_to_light * (1.0f / shadow_len), shadow_len, n, r, color,
                             m, light_color, shadow_rays);
}

/// A spot light (spot_light.hpp) is a point light whose color is scaled by spot_factor of the
/// direction from the light to p; a point outside its cone costs no shadow ray.
GPURT_HD GPURT_INLINE Vec3 spot_light_term(const SceneView& scene, bool filtered, const Vec3& p, const Vec3& origin,
                                           const Vec3& n, const Vec3& r, const Vec3& color, const Material& m,
                                           const SpotLight& light, std::uint64_t& shadow_rays) {
    const Vec3 from_light = p - light.position;
    const float dist = glm::length(from_light);
    if (!(dist > 0.0f)) return Vec3(0.0f);
    const float f = spot_factor(light, from_light * (1.0f / dist));
    if (!(f > 0.0f)) return Vec3(0.0f);
    return light_term(scene, filtered, p, origin, n, r, color, m, light.position, f * light.color, shadow_rays);
}

/// A directional light (spot_light.hpp): L = −direction everywhere, and the shadow ray runs
/// to infinity (anything along it casts a shadow).
GPURT_HD GPURT_INLINE Vec3 directional_light_term(const SceneView& scene, bool filtered, const Vec3& origin,
                                                  const Vec3& n, const Vec3& r, const Vec3& color, const Material& m,
                                                  const DirectionalLight& light, std::uint64_t& shadow_rays) {
    const Vec3 l = -light.direction;
    return light_term_toward(scene, filtered, l, origin, l, infinity_f(), n, r, color, m, light.color, shadow_rays);
}

/// local = Σ_lights visible · [C_o ⊙ C_L · max(0, n·L) + k_s · C_L · max(0, R·L)^shininess]
/// over the point lights, then every area light as its n1 × n2 point lights of color / (n1·n2)
/// (SPEC §8.3, points from area_light.hpp for the ray tree of `id`); an emissive triangle
/// (k_area_triangle) as its n1 × n2 points of triangle_sample_color, one-sided; then the spot
/// and the directional lights (spot_light.hpp). `p` is the hit point, `n`
/// the facing (shading) unit normal, `r` the mirror direction of the view ray, `origin` the
/// offset point P + ε·n where shadow rays start. A light with n·L ≤ 0 adds nothing and costs
/// no shadow ray. `shadow_rays` is incremented per shadow ray.
GPURT_HD GPURT_INLINE Vec3 local_color(const SceneView& scene, const RenderSettings& settings, const SampleId& id,
                                       const Vec3& p, const Vec3& origin, const Vec3& n, const Vec3& r,
                                       const Vec3& color, const Material& m, std::uint64_t& shadow_rays) {
    Vec3 sum(0.0f);
    const bool filtered = settings.filtered_shadows;
    for (std::uint32_t i = 0; i < scene.light_count; ++i) {
        const PointLight light = scene.lights[i];
        sum += light_term(scene, filtered, p, origin, n, r, color, m, light.position, light.color, shadow_rays);
    }
    for (std::uint32_t k = 0; k < scene.area_light_count; ++k) {
        const AreaLight light = scene.area_lights[k];
        if (light.shape == k_area_triangle) {
            // An emissive triangle (docs/rendering.md): each sample's color follows cos θ_e / r²,
            // and the point is lifted by ε off the emitter's front, so that the shadow ray ends
            // before the emitter's own triangle (which is geometry) and never hits it.
            const Vec3 front = glm::normalize(glm::cross(light.edge1, light.edge2));
            // A point within ε of the emitter's plane (the emitter itself, a coplanar face of the
            // same lamp) gets nothing from it: there cos θ_e is 0 up to rounding, and the sign
            // that rounding gave (fused on the GPU, not on the CPU) decided whether 16 shadow rays
            // were traced, for a color of about 0.
            if (!(glm::dot(front, p - light.corner) > scene.epsilon)) continue;
            const Vec3 lift = scene.epsilon * front;
            for (std::uint32_t u = 0; u < light.n1; ++u) {
                for (std::uint32_t v = 0; v < light.n2; ++v) {
                    const Vec3 q = area_light_point(light, settings.seed, id, u, v);
                    const Vec3 c = triangle_sample_color(light, p, q);
                    if (!(c.x > 0.0f || c.y > 0.0f || c.z > 0.0f)) continue;  // behind it: no shadow ray
                    sum += light_term(scene, filtered, p, origin, n, r, color, m, q + lift, c, shadow_rays);
                }
            }
            continue;
        }
        const Vec3 c = light.color / static_cast<float>(light.n1 * light.n2);
        for (std::uint32_t u = 0; u < light.n1; ++u) {
            for (std::uint32_t v = 0; v < light.n2; ++v) {
                const Vec3 q = area_light_point(light, settings.seed, id, u, v);
                sum += light_term(scene, filtered, p, origin, n, r, color, m, q, c, shadow_rays);
            }
        }
    }
    for (std::uint32_t k = 0; k < scene.spot_light_count; ++k)
        sum += spot_light_term(scene, filtered, p, origin, n, r, color, m, scene.spot_lights[k], shadow_rays);
    for (std::uint32_t k = 0; k < scene.directional_light_count; ++k)
        sum +=
            directional_light_term(scene, filtered, origin, n, r, color, m, scene.directional_lights[k], shadow_rays);
    return sum;
}

/// local_color of a version 1.0/1.1 scene (point lights, hard shadows): the tests' shorthand.
GPURT_HD GPURT_INLINE Vec3 local_color(const SceneView& scene, const Vec3& p, const Vec3& origin, const Vec3& n,
                                       const Vec3& r, const Vec3& color, const Material& m,
                                       std::uint64_t& shadow_rays) {
    return local_color(scene, RenderSettings{}, SampleId{}, p, origin, n, r, color, m, shadow_rays);
}

}  // namespace gpurt
