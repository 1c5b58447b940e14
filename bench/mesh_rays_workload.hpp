#pragma once
/// \file bench/mesh_rays_workload.hpp
/// The "mesh-rays" workload of shared/bench/PEERS.md, made on the host: the camera that
/// frames a mesh, its primary rays, and the shadow and reflection rays derived from the
/// primary hits. Every peer (our GPU and CPU paths, Embree) traces these same rays.
#include "gpurt/aabb.hpp"
#include "gpurt/intersect.hpp"
#include "gpurt/refraction.hpp"
#include "gpurt/triangle.hpp"

#include <cmath>
#include <vector>

namespace gpurt::bench {

/// Whether a traced answer differs from the reference one: hit or miss, or t beyond 1e-5 of
/// the reference's (the benchmarks' `mismatch` columns).
inline bool hit_differs(const Hit& h, const Hit& ref) {
    return h.found() != ref.found() || (h.found() && std::fabs(h.t - ref.t) > 1e-5f * ref.t);
}

struct MeshRaysSetup {
    Aabb box;
    Vec3 eye;
    Vec3 light;
    float radius = 0.0f;   ///< R = |h|, the box's half-diagonal
    float epsilon = 0.0f;  ///< 1e-4 R
    int width = 1920, height = 1080;
};

inline MeshRaysSetup mesh_rays_setup(const std::vector<Triangle>& tris, int width = 1920, int height = 1080) {
    MeshRaysSetup s;
    s.width = width;
    s.height = height;
    s.box = Aabb::empty();
    for (const Triangle& t : tris) {
        s.box.extend(t.a);
        s.box.extend(t.b);
        s.box.extend(t.c);
    }
    const Vec3 c = s.box.center(), h = 0.5f * s.box.extent();
    s.radius = glm::length(h);
    const float aspect = static_cast<float>(width) / static_cast<float>(height);
    const float tau = std::tan(20.0f * 3.14159265358979f / 180.0f);
    const float need = std::max(h.y, h.x / aspect);
    s.eye = c + Vec3(0.0f, 0.0f, h.z + need / tau);
    s.light = c + s.radius * Vec3(0.5f, 2.0f, 1.5f);
    s.epsilon = 1e-4f * s.radius;
    return s;
}

/// One ray per pixel centre, row order, row 0 at the top (PEERS.md).
inline std::vector<Ray> primary_rays(const MeshRaysSetup& s) {
    std::vector<Ray> rays(static_cast<std::size_t>(s.width) * s.height);
    const float aspect = static_cast<float>(s.width) / static_cast<float>(s.height);
    const float tau = std::tan(20.0f * 3.14159265358979f / 180.0f);
    for (int y = 0; y < s.height; ++y) {
        for (int x = 0; x < s.width; ++x) {
            const float sx = 2.0f * (static_cast<float>(x) + 0.5f) / static_cast<float>(s.width) - 1.0f;
            const float sy = 1.0f - 2.0f * (static_cast<float>(y) + 0.5f) / static_cast<float>(s.height);
            const Vec3 d = glm::normalize(Vec3(sx * tau * aspect, sy * tau, -1.0f));
            rays[static_cast<std::size_t>(y) * s.width + x] = Ray{s.eye, 0.0f, d, infinity_f()};
        }
    }
    return rays;
}

/// Shadow and reflection rays of every primary hit, in primary order: from
/// p = hit + ε·n (n the geometric normal facing the incoming ray), towards the light with
/// t_max = distance·(1 − 1e-4), and along the mirror direction.
inline void secondary_rays(const MeshRaysSetup& s, const std::vector<Triangle>& tris, const std::vector<Ray>& primary,
                           const std::vector<Hit>& hits, std::vector<Ray>& shadow, std::vector<Ray>& reflection) {
    shadow.clear();
    reflection.clear();
    for (std::size_t i = 0; i < primary.size(); ++i) {
        if (!hits[i].found()) continue;
        const Triangle& t = tris[hits[i].prim];
        const Vec3 n = facing_normal(triangle_normal(t.a, t.b, t.c), primary[i].dir);
        const Vec3 p = point_at(primary[i], hits[i].t) + s.epsilon * n;
        const Vec3 to_light = s.light - p;
        const float dist = glm::length(to_light);
        shadow.push_back(Ray{p, 0.0f, to_light / dist, dist * (1.0f - 1e-4f)});
        reflection.push_back(Ray{p, 0.0f, reflect_dir(primary[i].dir, n), infinity_f()});
    }
}

}  // namespace gpurt::bench
