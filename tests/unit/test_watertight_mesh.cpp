// Watertightness (issue 4, Woop et al. 2013): rays exactly through shared edges and vertices
// of closed meshes never slip through, by brute force and through the BVH.
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/intersect.hpp"
#include "gpurt/io/obj.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace {

using gpurt::Ray;
using gpurt::Triangle;
using gpurt::Vec3;

Triangle tri(const Vec3& a, const Vec3& b, const Vec3& c) {
    Triangle t{};
    t.a = a;
    t.b = b;
    t.c = c;
    return t;
}

/// A scene over `tris`, with a BVH when `bvh` is non-null.
gpurt::SceneView view_of(const std::vector<Triangle>& tris, const gpurt::Bvh* bvh) {
    gpurt::SceneView v{};
    v.triangles = tris.data();
    v.triangle_count = static_cast<std::uint32_t>(tris.size());
    if (bvh) v.bvh = bvh->view();
    return v;
}

/// The surface of the cube [0, n]^3 split into unit squares, two triangles each, with
/// integer vertices: every vertex, edge and diagonal point is exactly representable.
std::vector<Triangle> grid_cube(int n) {
    std::vector<Triangle> out;
    for (int axis = 0; axis < 3; ++axis) {
        for (int side = 0; side < 2; ++side) {
            for (int i = 0; i < n; ++i) {
                for (int j = 0; j < n; ++j) {
                    auto p = [&](int u, int v) {
                        Vec3 q(0.0f);
                        q[axis] = static_cast<float>(side * n);
                        q[(axis + 1) % 3] = static_cast<float>(u);
                        q[(axis + 2) % 3] = static_cast<float>(v);
                        return q;
                    };
                    out.push_back(tri(p(i, j), p(i + 1, j), p(i + 1, j + 1)));
                    out.push_back(tri(p(i, j), p(i + 1, j + 1), p(i, j + 1)));
                }
            }
        }
    }
    return out;
}

/// An icosphere: a closed, indexed triangle mesh (vertices shared exactly between faces).
std::vector<Triangle> icosphere(int subdivisions, float radius) {
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    std::vector<Vec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                           {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
    std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                         {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                         {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                         {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    for (Vec3& p : v) p = glm::normalize(p);
    for (int s = 0; s < subdivisions; ++s) {
        std::map<std::pair<int, int>, int> mid;
        auto midpoint = [&](int a, int b) {
            const auto key = std::make_pair(std::min(a, b), std::max(a, b));
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            v.push_back(glm::normalize(v[a] + v[b]));
            mid[key] = static_cast<int>(v.size()) - 1;
            return static_cast<int>(v.size()) - 1;
        };
        std::vector<std::array<int, 3>> g;
        for (const auto& q : f) {
            const int a = midpoint(q[0], q[1]), b = midpoint(q[1], q[2]), c = midpoint(q[2], q[0]);
            g.push_back({q[0], a, c});
            g.push_back({q[1], b, a});
            g.push_back({q[2], c, b});
            g.push_back({a, b, c});
        }
        f = g;
    }
    std::vector<Triangle> out;
    for (const auto& q : f) out.push_back(tri(radius * v[q[0]], radius * v[q[1]], radius * v[q[2]]));
    return out;
}

Ray ray(const Vec3& o, const Vec3& d) { return Ray{o, 0.0f, glm::normalize(d), gpurt::infinity_f()}; }

/// The traversals every test runs on: the binary BVH, and the host's wide BVH with each
/// instruction set (those the CPU lacks are skipped).
enum class Traversal { binary, wide_scalar, wide_sse, wide_avx2 };

std::string traversal_name(const ::testing::TestParamInfo<Traversal>& i) {
    switch (i.param) {
        case Traversal::binary: return "Binary";
        case Traversal::wide_scalar: return "WideScalar";
        case Traversal::wide_sse: return "WideSse";
        default: return "WideAvx2";
    }
}

}  // namespace

class Watertight : public ::testing::TestWithParam<Traversal> {
protected:
    void SetUp() override {
        if (isa() && !gpurt::simd_isa_supported(*isa())) GTEST_SKIP() << "this CPU lacks the instruction set";
    }
    const gpurt::SimdIsa* isa() const {
        static const gpurt::SimdIsa isas[] = {gpurt::SimdIsa::scalar, gpurt::SimdIsa::sse, gpurt::SimdIsa::avx2};
        return GetParam() == Traversal::binary ? nullptr : &isas[static_cast<int>(GetParam()) - 1];
    }
    /// The BVH over `tris`, with the wide tree attached unless the parameter is binary.
    gpurt::Bvh make_bvh(const std::vector<Triangle>& tris) const {
        gpurt::Bvh bvh = gpurt::build_bvh(view_of(tris, nullptr));
        if (isa()) gpurt::attach_wide_bvh(bvh, *isa());
        EXPECT_EQ(bvh.host != nullptr, isa() != nullptr);
        return bvh;
    }
};

TEST_P(Watertight, AxisRaysExactlyThroughCubeEdgesAndVerticesAllHit) {
    const int n = 8;
    const std::vector<Triangle> tris = grid_cube(n);
    const gpurt::Bvh bvh = make_bvh(tris);
    const gpurt::SceneView brute = view_of(tris, nullptr), fast = view_of(tris, &bvh);
    int rays = 0, misses_brute = 0, misses_bvh = 0;
    // From outside along ±axis, aimed at every vertex, edge midpoint and square centre of
    // each face grid (half-integer steps): many pass exactly through a shared edge or vertex.
    for (int axis = 0; axis < 3; ++axis) {
        for (int side = 0; side < 2; ++side) {
            for (int i = 0; i <= 2 * n; ++i) {
                for (int j = 0; j <= 2 * n; ++j) {
                    Vec3 o(0.0f), d(0.0f);
                    o[axis] = side ? n + 3.0f : -3.0f;
                    o[(axis + 1) % 3] = 0.5f * static_cast<float>(i);
                    o[(axis + 2) % 3] = 0.5f * static_cast<float>(j);
                    d[axis] = side ? -1.0f : 1.0f;
                    const Ray r = ray(o, d);
                    ++rays;
                    misses_brute += !gpurt::closest_hit(brute, r).found();
                    misses_bvh += !gpurt::closest_hit(fast, r).found();
                }
            }
        }
    }
    EXPECT_EQ(rays, 6 * 17 * 17);
    EXPECT_EQ(misses_brute, 0);
    EXPECT_EQ(misses_bvh, 0);
}

TEST_P(Watertight, RaysFromInsideTheCubeThroughEdgesAndVerticesNeverEscape) {
    const int n = 8;
    const std::vector<Triangle> tris = grid_cube(n);
    const gpurt::Bvh bvh = make_bvh(tris);
    const gpurt::SceneView brute = view_of(tris, nullptr), fast = view_of(tris, &bvh);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.5f, n - 0.5f);
    int rays = 0, escaped_brute = 0, escaped_bvh = 0, occluded_misses = 0;
    for (int k = 0; k < 400; ++k) {
        const Vec3 o(u(rng), u(rng), u(rng));
        // Aim at integer lattice points on the surface: vertices shared by up to 6 triangles.
        for (int axis = 0; axis < 3; ++axis) {
            for (int side = 0; side < 2; ++side) {
                Vec3 target(0.0f);
                target[axis] = static_cast<float>(side * n);
                target[(axis + 1) % 3] = static_cast<float>(k % (n + 1));
                target[(axis + 2) % 3] = static_cast<float>((k / 3) % (n + 1));
                const Ray r = ray(o, target - o);
                ++rays;
                escaped_brute += !gpurt::closest_hit(brute, r).found();
                escaped_bvh += !gpurt::closest_hit(fast, r).found();
                occluded_misses += !gpurt::occluded(fast, r);
            }
        }
    }
    EXPECT_EQ(rays, 2400);
    EXPECT_EQ(escaped_brute, 0);
    EXPECT_EQ(escaped_bvh, 0);
    EXPECT_EQ(occluded_misses, 0);
}

TEST_P(Watertight, RaysFromInsideAnIcosphereNeverEscape) {
    const std::vector<Triangle> tris = icosphere(4, 1.0f);  // 5120 triangles
    ASSERT_EQ(tris.size(), 5120u);
    const gpurt::Bvh bvh = make_bvh(tris);
    const gpurt::SceneView brute = view_of(tris, nullptr), fast = view_of(tris, &bvh);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    int escaped_brute = 0, escaped_bvh = 0;
    int rays = 0;
    for (int k = 0; k < 20000; ++k) {
        Vec3 o(u(rng), u(rng), u(rng));
        o *= 0.5f;
        // Half the rays aim at a mesh vertex (shared by 5 or 6 triangles), half at an edge
        // midpoint (shared by 2).
        const Triangle& t = tris[static_cast<std::size_t>(k) % tris.size()];
        const Vec3 target = (k % 2) ? t.a : 0.5f * (t.b + t.c);
        const Ray r = ray(o, target - o);
        ++rays;
        escaped_brute += !gpurt::closest_hit(brute, r).found();
        escaped_bvh += !gpurt::closest_hit(fast, r).found();
    }
    EXPECT_EQ(rays, 20000);
    EXPECT_EQ(escaped_brute, 0);
    EXPECT_EQ(escaped_bvh, 0);
}

TEST_P(Watertight, BvhFindsTheBruteForceHitOnEveryRay) {
    const std::vector<Triangle> tris = icosphere(3, 2.0f);
    const gpurt::Bvh bvh = make_bvh(tris);
    const gpurt::SceneView brute = view_of(tris, nullptr), fast = view_of(tris, &bvh);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-4.0f, 4.0f);
    int differ = 0;
    for (int k = 0; k < 20000; ++k) {
        const Ray r = ray(Vec3(u(rng), u(rng), u(rng)), Vec3(u(rng), u(rng), u(rng)));
        const gpurt::Hit a = gpurt::closest_hit(brute, r), b = gpurt::closest_hit(fast, r);
        differ += a.prim != b.prim || a.t != b.t;
    }
    EXPECT_EQ(differ, 0);
}

INSTANTIATE_TEST_SUITE_P(Traversal, Watertight,
                         ::testing::Values(Traversal::binary, Traversal::wide_scalar, Traversal::wide_sse,
                                           Traversal::wide_avx2),
                         traversal_name);
