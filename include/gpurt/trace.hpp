#pragma once
/// \file trace.hpp
/// The Whitted ray tree of SPEC §5 (thesis §2.1.1, §4.3, §5.4), walked depth-first with an
/// explicit, fixed-capacity stack of pending rays: no recursion, on the host or the GPU.
///
/// color(ray) is linear in the local colors of the tree's nodes: each node adds
/// (product of the branch weights on its path) × local. So a pending ray carries its path
/// weight, and its color is added into one accumulator when it is shaded; no color stack is
/// needed, and a depth-first walk holds at most depth + 1 pending rays.
#include "gpurt/color.hpp"
#include "gpurt/refraction.hpp"
#include "gpurt/render_settings.hpp"
#include "gpurt/shading.hpp"

namespace gpurt {

/// What kind of ray a tree node is; selects the counter in RayCounts.
enum class RayKind : std::uint8_t { primary, reflection, refraction };

/// A ray waiting to be traced, with the product of the weights on its path from the root
/// (per channel: absorption, SPEC §8.6, tints a path).
struct PendingRay {
    Ray ray;
    Vec3 weight;
    int level;
    RayKind kind;
};

/// Schlick's Fresnel reflectance F of SPEC §8.6 for a ray crossing from index n1 into n2, with
/// c = clamp(−(n·D), 0, 1) for the facing shading normal n: R0 = ((n1 − n2)/(n1 + n2))²,
/// c' = c when n1 ≤ n2, else sqrt(1 − (n1/n2)²(1 − c²)) (1 under total internal reflection),
/// F = R0 + (1 − R0)(1 − c')⁵.
GPURT_HD GPURT_INLINE float fresnel_schlick(float n1, float n2, float c) {
    c = clamp_f(c, 0.0f, 1.0f);
    const float r = (n1 - n2) / (n1 + n2);
    const float r0 = r * r;
    float cc = c;
    if (n1 > n2) {
        const float eta = n1 / n2;
        const float k = 1.0f - eta * eta * (1.0f - c * c);
        if (k < 0.0f) return 1.0f;  // total internal reflection
        cc = sqrt_f(k);
    }
    const float x = 1.0f - cc;
    const float x2 = x * x;
    return r0 + (1.0f - r0) * (x2 * x2 * x);
}

/// Color of the ray tree rooted at primary ray `primary` (SPEC §5), in linear RGB,
/// unclamped. Branches of weight exactly 0 are not traced. Counts every ray traced into
/// `counts` (primary, shadow, reflection, refraction). `settings.depth` must be in
/// [0, k_max_depth]; a ray that hits nothing adds settings.background (SPEC §8.2). `id` is
/// the pixel and sample the tree belongs to (jittered area lights draw from it, SPEC §8.3).
///
/// Version 1.2 (SPEC §8.5, §8.6): the shading normal n_s (vertex normals, turned to the side
/// of the facing geometric normal n) replaces n in the shading and in the mirror and refracted
/// directions, while offsets and "inside" keep n; a Fresnel material moves F of its
/// transparency to the mirror branch; an absorbing material dims a ray that reaches its inside
/// surface by exp(−σ·t) per channel. An emitting material (MTL Ke) adds its emission to the
/// local color where a ray meets its front (docs/rendering.md).
///
/// `Capacity` is the size of the pending-ray stack; a depth-first walk of depth d needs
/// d + 1. The default fits every legal depth; the CUDA renderer instantiates it per depth
/// so each GPU thread's stack frame is only as large as the render needs. A settings.depth
/// above Capacity − 1 is walked as Capacity − 1 (never a stack overflow).
template <int Capacity = k_max_depth + 1>
GPURT_HD GPURT_INLINE Vec3 trace_tree(const SceneView& scene, const RenderSettings& settings, const Ray& primary,
                                      RayCounts& counts, const SampleId& id = SampleId{}) {
    static_assert(Capacity >= 1, "the stack holds at least the primary ray");
    PendingRay stack[Capacity];
    const int depth = settings.depth < Capacity - 1 ? settings.depth : Capacity - 1;
    int top = 0;
    stack[top++] = PendingRay{primary, Vec3(1.0f), 0, RayKind::primary};
    Vec3 color(0.0f);
    while (top > 0) {
        const PendingRay node = stack[--top];
        switch (node.kind) {
            case RayKind::primary: ++counts.primary; break;
            case RayKind::reflection: ++counts.reflection; break;
            case RayKind::refraction: ++counts.refraction; break;
        }
        const Hit hit = closest_hit(scene, node.ray);
        if (!hit.found()) {
            color += node.weight * settings.background;  // black before version 1.2
            continue;
        }

        const SurfacePoint s = surface_at(scene, node.ray, hit);
        const Material m = load_readonly(scene.materials + s.material);
        const Vec3 d = node.ray.dir;
        const bool inside = glm::dot(s.normal, d) > 0.0f;
        const Vec3 n = inside ? -s.normal : s.normal;  // facing geometric normal: offsets
        // Shading normal on the side of n (SPEC §8.5); n itself for spheres and flat triangles.
        const Vec3 ns = glm::dot(s.shading_normal, n) >= 0.0f ? s.shading_normal : -s.shading_normal;
        const Vec3 r = reflect_dir(d, ns);
        const Vec3 above = s.position + scene.epsilon * n;
        const Vec3 c_o = s.textured ? s.color : checker_color(m, s.color, s.position);

        Vec3 weight = node.weight;
        if (inside && absorbs(m)) {  // Beer–Lambert over the path inside (SPEC §8.6)
            const float t = hit.t;
            weight = weight * Vec3(exp_f(-m.absorption.x * t), exp_f(-m.absorption.y * t), exp_f(-m.absorption.z * t));
        }

        // An emitter's front shows its emission, lit or not (MTL Ke; docs/rendering.md).
        const Vec3 emitted = !inside && emits(m) ? m.emission : Vec3(0.0f);
        color += weight * (emitted + local_color(scene, settings, id, s.position, above, ns, r, c_o, m, counts.shadow));

        if (node.level >= depth) continue;
        const int next = node.level + 1;
        float w_reflect = m.reflection, w_refract = m.transparency;
        if (w_refract > 0.0f && (m.flags & k_material_fresnel)) {
            const float n1 = inside ? m.refraction : 1.0f, n2 = inside ? 1.0f : m.refraction;
            const float f = fresnel_schlick(n1, n2, -glm::dot(ns, d));
            w_reflect = m.reflection + m.transparency * f;
            w_refract = m.transparency * (1.0f - f);
        }
        // Push refraction first so the mirror branch is walked first; the order does not
        // change the sum beyond float rounding.
        if (w_refract > 0.0f) {
            const float eta = inside ? m.refraction : 1.0f / m.refraction;
            Vec3 t_dir;
            Ray t_ray;
            if (refract_dir(d, ns, eta, t_dir)) {
                t_ray = Ray{s.position - scene.epsilon * n, 0.0f, glm::normalize(t_dir), infinity_f()};
            } else {  // total internal reflection: the refracted branch follows R (SPEC §5)
                t_ray = Ray{above, 0.0f, r, infinity_f()};
            }
            stack[top++] = PendingRay{t_ray, weight * w_refract, next, RayKind::refraction};
        }
        if (w_reflect > 0.0f) {
            stack[top++] = PendingRay{Ray{above, 0.0f, r, infinity_f()}, weight * w_reflect, next, RayKind::reflection};
        }
    }
    return color;
}

}  // namespace gpurt
