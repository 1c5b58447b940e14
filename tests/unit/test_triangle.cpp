// Unit tests of the watertight triangle test (include/gpurt/triangle.hpp), against the
// plane-and-edges reading of thesis §2.2.3 computed here in double.
#include "gpurt/triangle.hpp"

#include "random_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace gpurt;

namespace {

constexpr float k_sentinel = -12345.0f;

bool hit_tri(const Ray& r, const Vec3& a, const Vec3& b, const Vec3& c, float& t) {
    return intersect_triangle(r, make_watertight_ray(r.dir), a, b, c, t);
}

Ray ray(Vec3 o, Vec3 d, float t_min = 0.0f, float t_max = infinity_f()) {
    return Ray{o, t_min, glm::normalize(d), t_max};
}

const Vec3 A(0.0f, 0.0f, 0.0f), B(1.0f, 0.0f, 0.0f), C(0.0f, 1.0f, 0.0f);

struct D3 {
    double x, y, z;
};
D3 d3(const Vec3& v) { return {v.x, v.y, v.z}; }
D3 sub(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 cross(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

/// Thesis §2.2.3 in double: plane t, then the point on the inner side of all three edges.
/// Returns t, or −1 for a miss; `margin` is the smallest signed edge distance ratio (how far
/// inside the triangle the point is, relative to its size), so callers can skip knife edges.
double plane_and_edges(const Ray& r, const Vec3& a, const Vec3& b, const Vec3& c, double& margin) {
    const D3 A3 = d3(a), B3 = d3(b), C3 = d3(c), O = d3(r.origin), D = d3(r.dir);
    const D3 N = cross(sub(B3, A3), sub(C3, A3));
    const double nd = dot(N, D);
    margin = 0.0;
    if (nd == 0.0) return -1.0;
    const double t = dot(N, sub(A3, O)) / nd;
    const D3 P{O.x + t * D.x, O.y + t * D.y, O.z + t * D.z};
    const double nn = dot(N, N);
    const double e0 = dot(cross(sub(B3, A3), sub(P, A3)), N) / nn;
    const double e1 = dot(cross(sub(C3, B3), sub(P, B3)), N) / nn;
    const double e2 = dot(cross(sub(A3, C3), sub(P, C3)), N) / nn;
    margin = std::min(std::fabs(e0), std::min(std::fabs(e1), std::fabs(e2)));
    if (t <= 0.0) return -1.0;
    return (e0 >= 0 && e1 >= 0 && e2 >= 0) ? t : -1.0;
}

}  // namespace

TEST(Triangle, InteriorHitFrontAndBack) {
    float t = k_sentinel;
    ASSERT_TRUE(hit_tri(ray({0.25f, 0.25f, -2.0f}, {0, 0, 1}), A, B, C, t));
    EXPECT_FLOAT_EQ(t, 2.0f);
    // Back face (N = +z, ray travelling −z... and +z): two-sided.
    t = k_sentinel;
    ASSERT_TRUE(hit_tri(ray({0.25f, 0.25f, 3.0f}, {0, 0, -1}), A, B, C, t));
    EXPECT_FLOAT_EQ(t, 3.0f);
    // Reversed winding is the same surface.
    ASSERT_TRUE(hit_tri(ray({0.25f, 0.25f, -2.0f}, {0, 0, 1}), A, C, B, t));
    EXPECT_FLOAT_EQ(t, 2.0f);
}

TEST(Triangle, ObliqueHitHasPlaneDistance) {
    // From (−1, −1, 2) toward the point (0.2, 0.3, 0): t is the distance to that point.
    const Vec3 o(-1.0f, -1.0f, 2.0f), p(0.2f, 0.3f, 0.0f);
    float t = k_sentinel;
    ASSERT_TRUE(hit_tri(ray(o, p - o), A, B, C, t));
    EXPECT_NEAR(t, std::sqrt(1.2 * 1.2 + 1.3 * 1.3 + 4.0), 1e-5);
}

TEST(Triangle, NonUnitDirectionGivesTInUnitsOfDir) {
    float t = k_sentinel;
    const Ray r{Vec3(0.25f, 0.25f, -2.0f), 0.0f, Vec3(0.0f, 0.0f, 4.0f), infinity_f()};
    ASSERT_TRUE(hit_tri(r, A, B, C, t));
    EXPECT_FLOAT_EQ(t, 0.5f);
}

TEST(Triangle, RayOutsideTheEdgesMisses) {
    float t = k_sentinel;
    EXPECT_FALSE(hit_tri(ray({0.6f, 0.6f, -2.0f}, {0, 0, 1}), A, B, C, t));   // beyond BC
    EXPECT_FALSE(hit_tri(ray({-0.1f, 0.5f, -2.0f}, {0, 0, 1}), A, B, C, t));  // beyond CA
    EXPECT_FALSE(hit_tri(ray({0.5f, -0.1f, -2.0f}, {0, 0, 1}), A, B, C, t));  // beyond AB
    EXPECT_EQ(t, k_sentinel);
}

TEST(Triangle, EdgesAndVerticesOfALoneTriangleHit) {
    // Points exactly on an edge or a vertex (all representable): the edge function is
    // exactly zero there, and such a point belongs to the triangle.
    const Vec3 on_edges[] = {{0.5f, 0.0f, 0.0f}, {0.0f, 0.5f, 0.0f}, {0.5f, 0.5f, 0.0f},
                             {0.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}};
    for (const Vec3& p : on_edges) {
        float t = k_sentinel;
        EXPECT_TRUE(hit_tri(ray(p + Vec3(0.0f, 0.0f, -2.0f), {0, 0, 1}), A, B, C, t)) << p.x << "," << p.y;
        EXPECT_FLOAT_EQ(t, 2.0f);
        EXPECT_TRUE(hit_tri(ray(p + Vec3(0.0f, 0.0f, 2.0f), {0, 0, -1}), A, B, C, t)) << p.x << "," << p.y;
    }
}

TEST(Triangle, SharedEdgeIsWatertight) {
    // Quad (0,0)-(1,0)-(1,1)-(0,1) in the plane z = 0.3, split along the diagonal B–C into
    // two triangles. Any ray through the quad's interior must hit at least one of them, in
    // particular those aimed at points on or a hair beside the shared diagonal.
    const float z = 0.3f;
    const Vec3 a(0, 0, z), b(1, 0, z), c(0, 1, z), d(1, 1, z);
    test::Rng rng(11);
    int both = 0;
    for (int i = 0; i < 20000; ++i) {
        const float s = rng.uniform(0.05f, 0.95f);
        const float off = (i % 3 == 0) ? 0.0f : rng.uniform(-1e-6f, 1e-6f);
        const Vec3 target(s + off, 1.0f - s, z);
        Vec3 dir = rng.unit_vector();
        if (std::fabs(dir.z) < 0.05f) continue;
        const Vec3 origin = target - rng.uniform(0.5f, 20.0f) * dir;
        const Ray r{origin, 0.0f, dir, infinity_f()};
        float t1 = k_sentinel, t2 = k_sentinel;
        const bool h1 = hit_tri(r, a, b, c, t1);
        const bool h2 = hit_tri(r, b, d, c, t2);
        ASSERT_TRUE(h1 || h2) << "ray " << i << " slipped through the shared edge";
        both += (h1 && h2);
    }
    RecordProperty("rays_hitting_both", both);
}

TEST(Triangle, SharedVertexFanIsWatertight) {
    // Eight triangles around the vertex (0.1, −0.2, 0.7) form a closed fan (an octagon,
    // slightly non-planar so the rounding is not trivial). Rays aimed at the shared
    // vertex must hit at least one.
    const Vec3 center(0.1f, -0.2f, 0.7f);
    Vec3 rim[8];
    for (int k = 0; k < 8; ++k) {
        const double ang = 2.0 * 3.14159265358979323846 * k / 8.0;
        rim[k] = center +
                 Vec3(static_cast<float>(std::cos(ang)), static_cast<float>(std::sin(ang)), (k % 2 ? 0.05f : -0.05f));
    }
    test::Rng rng(12);
    for (int i = 0; i < 20000; ++i) {
        Vec3 dir = rng.unit_vector();
        if (std::fabs(dir.z) < 0.2f) continue;
        const Vec3 origin = center - rng.uniform(0.5f, 20.0f) * dir;
        const Ray r{origin, 0.0f, dir, infinity_f()};
        const WatertightRay w = make_watertight_ray(dir);
        int hits = 0;
        for (int k = 0; k < 8; ++k) {
            float t;
            hits += intersect_triangle(r, w, center, rim[k], rim[(k + 1) % 8], t);
        }
        ASSERT_GE(hits, 1) << "ray " << i << " slipped through the shared vertex";
    }
}

TEST(Triangle, ClosedBoxSeenFromInsideAlwaysHit) {
    // A closed box of 12 triangles: every ray from inside meets its surface, whatever
    // edge or corner it heads for.
    const Vec3 lo(-1.0f, -2.0f, -0.5f), hi(1.5f, 1.0f, 3.0f);
    const Vec3 v[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                       {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    const int f[12][3] = {{0, 1, 2}, {0, 2, 3}, {4, 6, 5}, {4, 7, 6}, {0, 4, 5}, {0, 5, 1},
                          {1, 5, 6}, {1, 6, 2}, {2, 6, 7}, {2, 7, 3}, {3, 7, 4}, {3, 4, 0}};
    test::Rng rng(13);
    for (int i = 0; i < 20000; ++i) {
        const Vec3 o(rng.uniform(lo.x + 0.1f, hi.x - 0.1f), rng.uniform(lo.y + 0.1f, hi.y - 0.1f),
                     rng.uniform(lo.z + 0.1f, hi.z - 0.1f));
        // Half the rays head for a box corner or an edge midpoint.
        Vec3 dir;
        if (i % 2 == 0) {
            const Vec3 corner = v[rng.int_in(0, 7)];
            const Vec3 target = (i % 4 == 0) ? corner : 0.5f * (corner + v[rng.int_in(0, 7)]);
            if (glm::length(target - o) < 1e-3f) continue;
            dir = glm::normalize(target - o);
        } else {
            dir = rng.unit_vector();
        }
        const Ray r{o, 0.0f, dir, infinity_f()};
        const WatertightRay w = make_watertight_ray(dir);
        bool any = false;
        for (const auto& tri : f) {
            float t;
            any = any || intersect_triangle(r, w, v[tri[0]], v[tri[1]], v[tri[2]], t);
        }
        ASSERT_TRUE(any) << "ray " << i << " escaped the closed box";
    }
}

TEST(Triangle, RayParallelToThePlaneMisses) {
    float t = k_sentinel;
    EXPECT_FALSE(hit_tri(ray({-1.0f, 0.25f, 1.0f}, {1, 0, 0}), A, B, C, t));  // above the plane
    EXPECT_FALSE(hit_tri(ray({-1.0f, 0.25f, 0.0f}, {1, 0, 0}), A, B, C, t));  // in the plane
    EXPECT_FALSE(hit_tri(ray({-1.0f, -1.0f, 0.0f}, {1, 1, 0}), A, B, C, t));  // in the plane, diagonal
    EXPECT_EQ(t, k_sentinel);
}

TEST(Triangle, DegenerateTriangleMisses) {
    float t = k_sentinel;
    // Collinear vertices and a repeated vertex: zero area.
    EXPECT_FALSE(hit_tri(ray({0.5f, 0.0f, -1.0f}, {0, 0, 1}), Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), t));
    EXPECT_FALSE(hit_tri(ray({0.5f, 0.0f, -1.0f}, {0, 0, 1}), Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 0, 0), t));
    EXPECT_FALSE(hit_tri(ray({0.0f, 0.0f, -1.0f}, {0, 0, 1}), Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0), t));
    EXPECT_EQ(t, k_sentinel);
}

TEST(Triangle, TWindow) {
    float t = k_sentinel;
    const Vec3 o(0.25f, 0.25f, -2.0f), d(0, 0, 1);
    EXPECT_FALSE(hit_tri(ray(o, d, 0.0f, 1.5f), A, B, C, t));
    EXPECT_FALSE(hit_tri(ray(o, d, 0.0f, 2.0f), A, B, C, t));  // open at t_max
    EXPECT_FALSE(hit_tri(ray(o, d, 2.0f), A, B, C, t));        // open at t_min
    EXPECT_FALSE(hit_tri(ray(o, d, 2.5f), A, B, C, t));
    EXPECT_FALSE(hit_tri(ray(o, -d), A, B, C, t));  // triangle behind the ray
    EXPECT_EQ(t, k_sentinel);
    ASSERT_TRUE(hit_tri(ray(o, d, 1.9f, 2.1f), A, B, C, t));
    EXPECT_FLOAT_EQ(t, 2.0f);
}

TEST(Triangle, NaNInputIsAMiss) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    float t = k_sentinel;
    EXPECT_FALSE(hit_tri(Ray{Vec3(nan, 0.25f, -2.0f), 0.0f, Vec3(0, 0, 1), infinity_f()}, A, B, C, t));
    EXPECT_FALSE(hit_tri(ray({0.25f, 0.25f, -2.0f}, {0, 0, 1}), Vec3(nan, 0, 0), B, C, t));
    EXPECT_FALSE(hit_tri(ray({0.25f, 0.25f, -2.0f}, {0, 0, 1}, nan), A, B, C, t));
    EXPECT_EQ(t, k_sentinel);
}

TEST(Triangle, NormalIsNormalizedCrossProduct) {
    EXPECT_EQ(triangle_normal(A, B, C), Vec3(0.0f, 0.0f, 1.0f));
    EXPECT_EQ(triangle_normal(A, C, B), Vec3(0.0f, 0.0f, -1.0f));
    const Vec3 n = triangle_normal(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 0, 3));  // (B−A)×(C−A) = (0,−6,0)
    EXPECT_NEAR(n.x, 0.0f, 1e-7f);
    EXPECT_NEAR(n.y, -1.0f, 1e-7f);
    EXPECT_NEAR(n.z, 0.0f, 1e-7f);
}

TEST(Triangle, RandomRaysMatchPlaneAndEdgesInDouble) {
    test::Rng rng(21);
    int hits = 0, checked = 0;
    for (int i = 0; i < 30000; ++i) {
        const Triangle tri = test::random_triangle(rng, rng.in_box(-3.0f, 3.0f), rng.uniform(0.5f, 3.0f), 0);
        const Vec3 o = rng.in_box(-8.0f, 8.0f);
        // Aim half the rays near the triangle so that there are many hits.
        const float u = rng.uniform(-0.2f, 1.2f), v = rng.uniform(-0.2f, 1.2f - u);
        const Vec3 aim = (i % 2) ? tri.a + u * (tri.b - tri.a) + v * (tri.c - tri.a) : o + rng.unit_vector();
        if (glm::length(aim - o) < 1e-3f) continue;
        const Ray r{o, 0.0f, glm::normalize(aim - o), infinity_f()};
        double margin;
        const double expect = plane_and_edges(r, tri.a, tri.b, tri.c, margin);
        if (margin < 1e-4) continue;  // knife edge: either answer is right within rounding
        float t = k_sentinel;
        const bool hit = hit_tri(r, tri.a, tri.b, tri.c, t);
        const double nd = std::fabs(glm::dot(triangle_normal(tri.a, tri.b, tri.c), r.dir));
        if (nd < 1e-3) continue;  // nearly parallel: t is ill-conditioned
        ++checked;
        ASSERT_EQ(hit, expect > 0.0) << "ray " << i;
        if (hit) {
            ++hits;
            EXPECT_NEAR(t, expect, 1e-4 * std::max(1.0, expect)) << "ray " << i;
        }
    }
    EXPECT_GT(checked, 25000);
    EXPECT_GT(hits, 4000);
}
