#pragma once
/// \file random_prims.hpp
/// Test-only: seeded random spheres and triangles in the unit cube as a SceneView, and random
/// rays through that cube, for the BVH builders' tests on the host and the device
/// (tests/unit/test_ploc.cpp, test_cwbvh.cpp, tests/gpu/test_gpu_bvh_build.cu).
#include "gpurt/scene_view.hpp"

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace gpurt::testing {

struct Prims {
    std::vector<Sphere> spheres;
    std::vector<Triangle> triangles;
    std::vector<Material> materials{Material{}};
    SceneView view() const {
        SceneView v{};
        v.spheres = spheres.data();
        v.sphere_count = static_cast<std::uint32_t>(spheres.size());
        v.triangles = triangles.data();
        v.triangle_count = static_cast<std::uint32_t>(triangles.size());
        v.materials = materials.data();
        v.material_count = static_cast<std::uint32_t>(materials.size());
        v.epsilon = 1e-4f;
        return v;
    }
};

struct RandomPrimsOptions {
    /// Triangle i with i % copy_every == 7 is a copy of the one before (equal Morton codes and
    /// boxes: the ties of a sort and of a search); 0: none.
    int copy_every = 53;
    bool flat = false;  ///< every triangle in the plane z = 0.5 (a zero extent on one axis)
};

/// `spheres` small spheres, then `triangles` small triangles, in the unit cube.
inline Prims random_prims(std::size_t spheres, std::size_t triangles, unsigned seed,
                          const RandomPrimsOptions& opt = {}) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f), d(-0.02f, 0.02f), r(0.002f, 0.02f);
    Prims p;
    for (std::size_t i = 0; i < spheres; ++i)
        p.spheres.push_back(Sphere{Vec3(u(rng), u(rng), u(rng)), r(rng), Vec3(1), 0});
    for (std::size_t i = 0; i < triangles; ++i) {
        Triangle t{};
        if (opt.copy_every > 0 && i % static_cast<std::size_t>(opt.copy_every) == 7) {
            t = p.triangles.back();
        } else {
            const Vec3 c(u(rng), u(rng), opt.flat ? 0.5f : u(rng));
            t.a = c + Vec3(d(rng), d(rng), opt.flat ? 0.0f : d(rng));
            t.b = c + Vec3(d(rng), d(rng), opt.flat ? 0.0f : d(rng));
            t.c = c + Vec3(d(rng), d(rng), opt.flat ? 0.0f : d(rng));
        }
        p.triangles.push_back(t);
    }
    return p;
}

/// `count` unit-direction rays between random points of [-0.2, 1.2]³, t in (0, 10).
inline std::vector<Ray> random_rays(std::size_t count, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-0.2f, 1.2f);
    std::vector<Ray> rays;
    while (rays.size() < count) {
        const Vec3 o(u(rng), u(rng), u(rng)), to(u(rng), u(rng), u(rng));
        if (glm::length(to - o) < 1e-3f) continue;
        rays.push_back(Ray{o, 0.0f, glm::normalize(to - o), 10.0f});
    }
    return rays;
}

}  // namespace gpurt::testing
