#pragma once
/// \file primitives_workload.hpp
/// The workload of issue 15's performance item: a seeded scene of N mixed format 1.3 primitives
/// (boxes, capped cylinders and cones, discs, tori, in random placements) and the same scene
/// tessellated to triangles (each primitive's surface at `segments` steps around), and rays
/// through both: primary-like rays from the six sides of the scene's box towards random points
/// inside it. Host-only; bench/primitive_rays.cu times it on the GPU, primitive_rays_cpu.cpp on
/// the CPU.
#include "gpurt/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace gpurt::bench {

/// The mixed kinds of the workload, in turn.
inline std::vector<std::uint32_t> default_primitive_kinds() {
    return {k_shape_kind_box, k_shape_kind_cylinder, k_shape_kind_cone, k_shape_kind_disc, k_shape_kind_torus};
}

/// Kinds from a comma-separated list of nouns ("box,torus"; shape_kind_info's nouns); empty
/// on a name that is no kind of the workload.
inline std::vector<std::uint32_t> parse_primitive_kinds(const std::string& list) {
    std::vector<std::uint32_t> out;
    std::size_t at = 0;
    while (at <= list.size()) {
        const std::size_t end = std::min(list.find(',', at), list.size());
        const std::string name = list.substr(at, end - at);
        bool known = false;
        for (std::uint32_t k : default_primitive_kinds())
            if (name == shape_kind_info(k).noun) {
                out.push_back(k);
                known = true;
            }
        if (!known) return {};
        at = end + 1;
    }
    return out;
}

/// The analytic scene: `count` primitives in a cube of side ~ count^(1/3), of `kinds` in turn
/// (default: the five of default_primitive_kinds).
inline Scene primitives_scene(std::size_t count, std::uint32_t seed = 15, std::vector<std::uint32_t> kinds = {}) {
    if (kinds.empty()) kinds = default_primitive_kinds();
    Scene s;
    Material m{};
    m.refraction = 1.0f;
    s.materials.push_back(m);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const float side = 2.0f * std::cbrt(static_cast<float>(count));
    for (std::size_t i = 0; i < count; ++i) {
        ShapeDesc d;
        d.kind = kinds[i % kinds.size()];
        const float a = 0.2f + 0.3f * u(rng), b = 0.2f + 0.3f * u(rng);
        d.v[0] = Vec3(-a, -b, -0.3f);
        d.v[1] = Vec3(a, b, 0.3f);
        d.n[0] = a;
        d.n[1] = d.kind == k_shape_kind_torus ? 0.3f * a : (d.kind == k_shape_kind_disc ? 0.0f : 0.5f * b);
        d.n[2] = 2.0f * b;
        d.on_off = 1;
        d.position = Vec3(side * u(rng), side * u(rng), side * u(rng));
        d.rotation_deg = Vec3(360.0f * u(rng), 360.0f * u(rng), 360.0f * u(rng));
        d.color = Vec3(u(rng), u(rng), u(rng));
        add_shape(s, d);
    }
    s.epsilon = scene_epsilon(s);
    return s;
}

/// The triangles of shape `s` (one of the kinds above) at `n` segments around.
inline void tessellate_shape(const Shape& s, int n, std::vector<Triangle>& out) {
    const auto emit = [&](Vec3 a, Vec3 b, Vec3 c) {
        Triangle t{};
        t.a = shape_to_world_point(s, a);
        t.b = shape_to_world_point(s, b);
        t.c = shape_to_world_point(s, c);
        t.color = s.color;
        t.material = s.material;
        const Vec3 nn = glm::cross(t.b - t.a, t.c - t.a);
        if (glm::dot(nn, nn) > 0.0f) out.push_back(t);
    };
    const auto quad = [&](Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
        emit(a, b, c);
        emit(a, c, d);
    };
    const float two_pi = 6.28318530718f;
    switch (s.kind) {
        case k_shape_kind_box: {
            const Vec3 lo(s.param[0]), hi(s.param[1]);
            const Vec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                               {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
            quad(p[0], p[3], p[2], p[1]);
            quad(p[4], p[5], p[6], p[7]);
            quad(p[0], p[1], p[5], p[4]);
            quad(p[3], p[7], p[6], p[2]);
            quad(p[0], p[4], p[7], p[3]);
            quad(p[1], p[2], p[6], p[5]);
            break;
        }
        case k_shape_kind_cylinder:
        case k_shape_kind_cone: {
            const float r0 = s.param[0].x, r1 = s.param[0].y, h = s.param[0].z;
            for (int i = 0; i < n; ++i) {
                const float a0 = two_pi * i / n, a1 = two_pi * (i + 1) / n;
                const Vec3 c0(std::cos(a0), 0, std::sin(a0)), c1(std::cos(a1), 0, std::sin(a1));
                quad(r0 * c0, r0 * c1, r1 * c1 + Vec3(0, h, 0), r1 * c0 + Vec3(0, h, 0));
                if (s.flags & k_shape_capped) {
                    emit(Vec3(0), r0 * c1, r0 * c0);
                    if (r1 > 0.0f) emit(Vec3(0, h, 0), r1 * c0 + Vec3(0, h, 0), r1 * c1 + Vec3(0, h, 0));
                }
            }
            break;
        }
        case k_shape_kind_disc: {
            const float r = s.param[0].z, ri = s.param[0].w;
            for (int i = 0; i < n; ++i) {
                const float a0 = two_pi * i / n, a1 = two_pi * (i + 1) / n;
                const Vec3 c0(std::cos(a0), 0, std::sin(a0)), c1(std::cos(a1), 0, std::sin(a1));
                if (ri > 0.0f) quad(ri * c0, r * c0, r * c1, ri * c1);
                else emit(Vec3(0), r * c0, r * c1);
            }
            break;
        }
        case k_shape_kind_torus: {
            const float R = s.param[0].x, r = s.param[0].y;
            const int m = n / 2 > 3 ? n / 2 : 4;  // around the tube
            const auto at = [&](int i, int j) {
                const float a = two_pi * i / n, b = two_pi * j / m;
                const float rho = R + r * std::cos(b);
                return Vec3(rho * std::cos(a), r * std::sin(b), rho * std::sin(a));
            };
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < m; ++j) quad(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            break;
        }
        default: break;
    }
}

/// The same scene as triangles.
inline Scene tessellated_scene(const Scene& analytic, int segments) {
    Scene s;
    s.materials = analytic.materials;
    for (std::uint32_t i : analytic.top_shapes) tessellate_shape(analytic.shapes[i], segments, s.triangles);
    s.epsilon = scene_epsilon(s.spheres, s.triangles);
    return s;
}

/// `count` rays from outside the scene's box towards random points inside it.
inline std::vector<Ray> primitives_rays(const Scene& analytic, std::size_t count, std::uint32_t seed = 7) {
    Aabb box = Aabb::empty();
    for (std::uint32_t i : analytic.top_shapes)
        box.extend(shape_world_box(analytic.shapes.data(), analytic.csg_ops.data(), i));
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const Vec3 c = box.center(), e = box.extent();
    const float reach = glm::length(e);
    std::vector<Ray> rays(count);
    for (Ray& r : rays) {
        const Vec3 target = box.lo + Vec3(u(rng) * e.x, u(rng) * e.y, u(rng) * e.z);
        Vec3 dir(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f);
        if (glm::dot(dir, dir) < 1e-6f) dir = Vec3(0, 0, 1);
        dir = glm::normalize(dir);
        r = Ray{target - reach * dir, 0.0f, dir, infinity_f()};
        (void)c;
    }
    return rays;
}

}  // namespace gpurt::bench
