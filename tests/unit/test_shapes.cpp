// Unit tests of the format 1.3 primitives (include/gpurt/shapes/) and CSG (csg.hpp): each kind
// against the independent double-precision reference of tests/support/shape_oracle.hpp on random
// rays and random placements, rays through edges and tangents, rays from inside, the torus near
// grazing and from far away, the CSG identities, shadows through shapes and CSG objects, the
// BVH against brute force on a mixed scene.
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/intersect.hpp"
#include "gpurt/scene.hpp"
#include "gpurt/trace.hpp"
#include "shape_oracle.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace gpurt;
using gpurt_test::D3;

namespace {

Ray ray(const Vec3& o, const Vec3& d, float t_min = 0.0f) { return Ray{o, t_min, glm::normalize(d), infinity_f()}; }

Scene one_material_scene(float transparency = 0.0f) {
    Scene s;
    Material m{};
    m.transparency = transparency;
    m.refraction = 1.0f;
    s.materials.push_back(m);
    return s;
}

ShapeDesc desc(std::uint32_t kind) {
    ShapeDesc d;
    d.kind = kind;
    return d;
}
ShapeDesc box(Vec3 lo, Vec3 hi) {
    ShapeDesc d = desc(k_shape_kind_box);
    d.v[0] = lo;
    d.v[1] = hi;
    return d;
}
ShapeDesc ball(Vec3 c, float r) {
    ShapeDesc d = desc(k_shape_kind_ball);
    d.v[0] = c;
    d.n[0] = r;
    return d;
}
ShapeDesc cylinder(float r, float h, bool capped = true) {
    ShapeDesc d = desc(k_shape_kind_cylinder);
    d.n[0] = r;
    d.n[2] = h;
    d.on_off = capped ? 1u : 0u;
    return d;
}
ShapeDesc cone(float r0, float r1, float h, bool capped = true) {
    ShapeDesc d = desc(k_shape_kind_cone);
    d.n[0] = r0;
    d.n[1] = r1;
    d.n[2] = h;
    d.on_off = capped ? 1u : 0u;
    return d;
}
ShapeDesc torus(float R, float r) {
    ShapeDesc d = desc(k_shape_kind_torus);
    d.n[0] = R;
    d.n[1] = r;
    return d;
}
ShapeDesc disc(float r, float ri) {
    ShapeDesc d = desc(k_shape_kind_disc);
    d.n[0] = r;
    d.n[1] = ri;
    return d;
}
ShapeDesc plane(Vec3 n, Vec3 p) {
    ShapeDesc d = desc(k_shape_kind_plane);
    d.v[0] = n;
    d.v[1] = p;
    return d;
}

/// Nearest hit t of one shape alone (-1 on a miss).
float hit_t(const ShapeDesc& d, const Ray& r) {
    Shape s;
    EXPECT_EQ(make_shape(d, s), nullptr);
    const float t = shape_leaf_hit(s, shape_object_ray(s, r), r.t_min, r.t_max);
    return t < infinity_f() ? t : -1.0f;
}

/// Random rays aimed at points near the shape's box, from outside it, against the oracle:
/// hit/miss or t (beyond 1e-4 of the distance) disagree on at most `allowed` rays — grazing
/// rays, whose hit moves by √ε for a change of ε in the ray.
void check_against_oracle(ShapeDesc d, std::uint32_t seed, int rays = 3000, int allowed = 3, int min_hits = 300) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    d.position = Vec3(u(rng), u(rng), u(rng));
    d.rotation_deg = Vec3(180.0f * u(rng), 180.0f * u(rng), 180.0f * u(rng));
    d.scale = Vec3(1.0f + 0.5f * u(rng), 1.0f + 0.5f * u(rng), 1.0f + 0.5f * u(rng));
    Shape s;
    ASSERT_EQ(make_shape(d, s), nullptr);
    Aabb b = shape_world_bounds(s);
    if (!std::isfinite(b.extent().x)) b = Aabb{Vec3(-2.0f), Vec3(2.0f)};  // a plane: aim near the origin
    const Vec3 c = b.center(), e = b.extent();
    int disagree = 0, hits = 0;
    for (int i = 0; i < rays; ++i) {
        const Vec3 target = c + 0.6f * Vec3(u(rng) * e.x, u(rng) * e.y, u(rng) * e.z);
        Vec3 dir(u(rng), u(rng), u(rng));
        if (glm::dot(dir, dir) < 1e-4f) dir = Vec3(1, 0, 0);
        dir = glm::normalize(dir);
        const Vec3 o = target - 3.0f * glm::length(e) * dir;
        const Ray r{o, 0.0f, dir, infinity_f()};
        const float t = hit_t(d, r);
        const double ref = gpurt_test::first_crossing(d, gpurt_test::d3(o), gpurt_test::d3(dir), 0.0, 1e30);
        if ((t >= 0.0f) != (ref >= 0.0)) {
            ++disagree;
            continue;
        }
        if (t < 0.0f) continue;
        ++hits;
        if (std::fabs(t - ref) > 1e-4 * ref + 1e-5) ++disagree;
    }
    EXPECT_LE(disagree, allowed) << "kind " << d.kind;
    EXPECT_GT(hits, min_hits) << "the rays must hit often enough to test anything";
}

}  // namespace

/// Points on the surface of `s` (object space), dense enough that their box is the surface's
/// within ~1e-4 of its size.
static std::vector<Vec3> surface_samples(const Shape& s) {
    std::vector<Vec3> pts;
    const float two_pi = 6.28318530718f;
    const int n = 720;
    const auto circle = [&](float y, float rho) {
        for (int i = 0; i < n; ++i)
            pts.push_back(Vec3(rho * std::cos(two_pi * i / n), y, rho * std::sin(two_pi * i / n)));
    };
    switch (s.kind) {
        case k_shape_kind_box:
            for (int k = 0; k < 8; ++k)
                pts.push_back(Vec3((k & 1) ? s.param[1].x : s.param[0].x, (k & 2) ? s.param[1].y : s.param[0].y,
                                   (k & 4) ? s.param[1].z : s.param[0].z));
            break;
        case k_shape_kind_cylinder:
        case k_shape_kind_cone:
            circle(0.0f, s.param[0].x);
            circle(s.param[0].z, s.param[0].y);
            break;
        case k_shape_kind_disc: circle(0.0f, s.param[0].z); break;
        case k_shape_kind_torus:
            for (int j = 0; j < n / 4; ++j) {
                const float b = two_pi * j / (n / 4);
                const float rho = s.param[0].x + s.param[0].y * std::cos(b), y = s.param[0].y * std::sin(b);
                for (int i = 0; i < n; ++i)
                    pts.push_back(Vec3(rho * std::cos(two_pi * i / n), y, rho * std::sin(two_pi * i / n)));
            }
            break;
        case k_shape_kind_ball:
            for (int j = 0; j <= n / 4; ++j) {
                const float b = 0.5f * two_pi * j / (n / 4);
                const float rho = s.param[0].w * std::sin(b), y = s.param[0].w * std::cos(b);
                for (int i = 0; i < n; ++i)
                    pts.push_back(Vec3(s.param[0]) +
                                  Vec3(rho * std::cos(two_pi * i / n), y, rho * std::sin(two_pi * i / n)));
            }
            break;
        default: break;
    }
    return pts;
}

// The world box of each kind, turned and scaled at random, holds its surface and is no larger
// than the surface's own box (the box of the object box's corners, which the first cut used,
// is up to 1.7 times wider for a turned disc or torus).
TEST(ShapeBounds, TightAndHoldingTheSurface) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    const ShapeDesc kinds[] = {box(Vec3(-1, -0.5f, -0.25f), Vec3(1, 0.5f, 0.75f)),
                               ball(Vec3(0.2f, 0, 0), 0.8f),
                               cylinder(0.5f, 1.5f),
                               cone(0.7f, 0.0f, 1.2f),
                               cone(0.7f, 0.3f, 1.2f),
                               torus(1.0f, 0.3f),
                               disc(1.0f, 0.4f)};
    for (const ShapeDesc& k : kinds) {
        for (int trial = 0; trial < 20; ++trial) {
            ShapeDesc d = k;
            d.position = Vec3(5.0f * u(rng), 5.0f * u(rng), 5.0f * u(rng));
            d.rotation_deg = Vec3(180.0f * u(rng), 180.0f * u(rng), 180.0f * u(rng));
            d.scale = Vec3(1.0f + 0.5f * u(rng), 1.0f + 0.5f * u(rng), 1.0f + 0.5f * u(rng));
            Shape s;
            ASSERT_EQ(make_shape(d, s), nullptr);
            const Aabb b = shape_world_bounds(s);
            Aabb sampled = Aabb::empty();
            for (const Vec3& q : surface_samples(s)) sampled.extend(shape_to_world_point(s, q));
            const float size = glm::length(sampled.extent());
            for (int a = 0; a < 3; ++a) {
                EXPECT_LE(b.lo[a], sampled.lo[a]) << "kind " << d.kind << " trial " << trial;
                EXPECT_GE(b.hi[a], sampled.hi[a]) << "kind " << d.kind << " trial " << trial;
                EXPECT_LT(sampled.lo[a] - b.lo[a], 1e-3f * size) << "kind " << d.kind << " trial " << trial;
                EXPECT_LT(b.hi[a] - sampled.hi[a], 1e-3f * size) << "kind " << d.kind << " trial " << trial;
            }
        }
    }
}

// The root isolation of shapes/quartic.hpp on quartics with known roots: all four, the first
// one only (the walk stops when the callback says so), a cut interval, a double root (touching:
// counted once) and a quartic that stays above 0; in double and in float.
template <class T>
std::vector<T> quartic_roots(const Quartic<T>& q, T lo, T hi, std::size_t stop_after = 4) {
    std::vector<T> r;
    quartic_roots_in(q, lo, hi, [&](T x) {
        r.push_back(x);
        return r.size() >= stop_after;
    });
    return r;
}

TEST(Quartic, KnownRoots) {
    // (x − 1)(x − 2)(x − 3)(x − 4) = x⁴ − 10x³ + 35x² − 50x + 24
    const Quartic<double> c{24.0, -50.0, 35.0, -10.0};
    std::vector<double> r = quartic_roots(c, 0.0, 10.0);
    ASSERT_EQ(r.size(), 4u);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(r[i], i + 1.0, 1e-12);
    r = quartic_roots(c, 0.0, 10.0, 1);
    ASSERT_EQ(r.size(), 1u);
    EXPECT_NEAR(r[0], 1.0, 1e-12);
    r = quartic_roots(c, 1.5, 3.5);
    ASSERT_EQ(r.size(), 2u);
    EXPECT_NEAR(r[0], 2.0, 1e-12);
    EXPECT_NEAR(r[1], 3.0, 1e-12);
    r = quartic_roots(c, 2.5, 3.5);
    ASSERT_EQ(r.size(), 1u);
    EXPECT_NEAR(r[0], 3.0, 1e-12);
    EXPECT_TRUE(quartic_roots(c, 4.5, 10.0).empty());
    // the interval's ends are roots: each reported once
    r = quartic_roots(c, 1.0, 2.0);
    ASSERT_EQ(r.size(), 2u);
    EXPECT_DOUBLE_EQ(r[0], 1.0);
    EXPECT_DOUBLE_EQ(r[1], 2.0);
    // (x − 1)²(x − 3)(x + 2) = x⁴ − 3x³ − 3x² + 11x − 6
    const Quartic<double> d{-6.0, 11.0, -3.0, -3.0};
    // the double root at 1 touches 0 from below: found when the extremum rounds to 0, else not
    r = quartic_roots(d, -5.0, 5.0);
    ASSERT_TRUE(r.size() == 2u || r.size() == 3u) << r.size();
    EXPECT_NEAR(r[0], -2.0, 1e-12);
    if (r.size() == 3u) {
        EXPECT_NEAR(r[1], 1.0, 1e-6);  // a double root is only found to √ε
    }
    EXPECT_NEAR(r.back(), 3.0, 1e-12);
    // (x² + 1)(x² + 2): no real root
    EXPECT_TRUE(quartic_roots(Quartic<double>{2.0, 0.0, 3.0, 0.0}, -10.0, 10.0).empty());
    // float: the same roots to float precision, the walk ending however close the bracket gets
    const std::vector<float> f = quartic_roots(Quartic<float>{24.0f, -50.0f, 35.0f, -10.0f}, 0.0f, 10.0f);
    ASSERT_EQ(f.size(), 4u);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(f[i], i + 1.0f, 1e-5f);
}

TEST(ShapeOracle, Box) { check_against_oracle(box(Vec3(-1, -0.5f, -0.25f), Vec3(1, 0.5f, 0.75f)), 1); }
TEST(ShapeOracle, Sphere) { check_against_oracle(ball(Vec3(0.2f, 0, 0), 0.8f), 2); }
TEST(ShapeOracle, CylinderCapped) { check_against_oracle(cylinder(0.5f, 1.5f), 3); }
TEST(ShapeOracle, ConeCapped) { check_against_oracle(cone(0.7f, 0.0f, 1.2f), 4); }
TEST(ShapeOracle, FrustumCapped) { check_against_oracle(cone(0.7f, 0.3f, 1.2f), 5); }
TEST(ShapeOracle, Torus) { check_against_oracle(torus(1.0f, 0.3f), 6); }
TEST(ShapeOracle, ThinTorus) { check_against_oracle(torus(1.0f, 0.05f), 7, 3000, 5, 100); }
TEST(ShapeOracle, Disc) { check_against_oracle(disc(1.0f, 0.4f), 8); }
TEST(ShapeOracle, Plane) { check_against_oracle(plane(Vec3(0.3f, 1, 0.2f), Vec3(0, 0.1f, 0)), 9); }

// The sides of a box, edges and corners: a ray along an edge's line hits it, a ray just past
// a corner misses, a ray exactly through a corner hits at the corner's distance.
TEST(ShapeEdges, BoxEdgesAndCorners) {
    const ShapeDesc b = box(Vec3(-1), Vec3(1));
    EXPECT_FLOAT_EQ(hit_t(b, ray(Vec3(-3, 1, 0), Vec3(1, 0, 0))), 2.0f);  // grazes the top face along x
    EXPECT_FLOAT_EQ(hit_t(b, ray(Vec3(-3, 1, 1), Vec3(1, 0, 0))), 2.0f);  // along an edge
    EXPECT_LT(hit_t(b, ray(Vec3(-3, 1.0001f, 1), Vec3(1, 0, 0))), 0.0f);
    EXPECT_NEAR(hit_t(b, ray(Vec3(-3, -3, -3), Vec3(1, 1, 1))), 2.0f * std::sqrt(3.0f), 1e-5);  // corner
    // a line that touches the box only at the corner (1, 1, 1) hits there; lifted, it misses
    EXPECT_NEAR(hit_t(b, ray(Vec3(0, 2, 1), Vec3(1, -1, 0))), std::sqrt(2.0f), 1e-6);
    EXPECT_LT(hit_t(b, ray(Vec3(0, 2, 1.0001f), Vec3(1, -1, 0))), 0.0f);
}

// A ray tangent to a cylinder's side hits once there; one a hair outside misses; the rim is
// part of the capped cylinder; an open cylinder is seen through its ends.
TEST(ShapeEdges, CylinderTangentAndRim) {
    const ShapeDesc c = cylinder(1.0f, 2.0f);
    EXPECT_NEAR(hit_t(c, ray(Vec3(1, 1, -5), Vec3(0, 0, 1))), 5.0f, 1e-3);
    EXPECT_LT(hit_t(c, ray(Vec3(1.001f, 1, -5), Vec3(0, 0, 1))), 0.0f);
    EXPECT_NEAR(hit_t(c, ray(Vec3(0, 5, 0), Vec3(0, -1, 0))), 3.0f, 1e-6);  // the top cap
    EXPECT_NEAR(hit_t(cylinder(1.0f, 2.0f, false), ray(Vec3(0, 5, 0), Vec3(0, -1, 0))), -1.0f, 0.0f);
    EXPECT_NEAR(hit_t(cylinder(1.0f, 2.0f, false), ray(Vec3(0, 1, 0), Vec3(1, 0, 0))), 1.0f, 1e-6);
    // through the rim of the top cap, at 45°
    EXPECT_NEAR(hit_t(c, ray(Vec3(-2, 3, 0), Vec3(1, -1, 0))), std::sqrt(2.0f), 1e-5);
}

// The window of quartic_roots_in changes no root: on random quartics with four real roots (half
// of them clustered within 3 × 10⁻³, where the quartic grazes 0), every root reported for a
// random window (or a window that starts exactly at a root found before, as a ray stepping
// through a surface asks) is bit for bit the root the whole interval gives, and every root
// strictly inside the window is reported; in float and double.
template <class T>
void check_window_independence(std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 4.0);
    int windows = 0, refound = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        double z[4];
        for (double& x : z) x = u(rng);
        if (trial % 2) {  // a cluster: the quartic grazes 0 between close roots
            for (int k = 1; k < 4; ++k) z[k] = z[0] + 1e-3 * k * u(rng);
        }
        // (x − z0)(x − z1)(x − z2)(x − z3)
        const double e1 = z[0] + z[1] + z[2] + z[3];
        const double e2 = z[0] * z[1] + z[0] * z[2] + z[0] * z[3] + z[1] * z[2] + z[1] * z[3] + z[2] * z[3];
        const double e3 = z[0] * z[1] * z[2] + z[0] * z[1] * z[3] + z[0] * z[2] * z[3] + z[1] * z[2] * z[3];
        const double e4 = z[0] * z[1] * z[2] * z[3];
        const Quartic<T> q{T(e4), T(-e3), T(e2), T(-e1)};
        const T lo = T(-0.5), hi = T(4.5);
        const std::vector<T> all = quartic_roots(q, lo, hi);
        std::vector<T> starts = all;
        for (int k = 0; k < 3; ++k) starts.push_back(T(u(rng)));
        for (const T wlo : starts) {
            const T whi = wlo + T(u(rng));
            ++windows;
            std::vector<T> got;
            quartic_roots_in(q, lo, hi, wlo, whi, [&](T x) {
                got.push_back(x);
                return false;
            });
            for (const T x : got) {
                bool same = false;
                for (const T y : all) same = same || x == y;
                EXPECT_TRUE(same) << "trial " << trial << ": root " << x << " of window [" << wlo << ", " << whi
                                  << "] is not one of the whole interval's";
                refound += x == wlo;
            }
            // every root strictly inside the window is reported (when the window's part of a
            // piece decided, float lost roots up to 9e-3 of the interval inside it)
            for (const T y : all) {
                if (y > wlo && y < whi) {
                    EXPECT_NE(std::find(got.begin(), got.end(), y), got.end())
                        << "trial " << trial << ": " << y << " in [" << wlo << ", " << whi << "], roots " << z[0] << " "
                        << z[1] << " " << z[2] << " " << z[3] << ", found " << all.size() << " got " << got.size();
                }
            }
        }
    }
    EXPECT_GT(windows, 8000);
    EXPECT_GT(refound, 100);  // windows that start at a root get it back
}

TEST(Quartic, WindowChangesNoRoot) {
    check_window_independence<double>(11);
    check_window_independence<float>(12);
    // a window over a piece without a root, where the float quartic near its graze rounds to
    // the wrong sign at the window's start: no root (it gave the interval's end, 4.4078, when
    // the window's part of the piece decided)
    const Quartic<float> q{20.3366394f, -39.5672646f, 28.2335663f, -8.76247501f};
    std::vector<float> got;
    quartic_roots_in(q, -0.00945155881f, 4.40777159f, 2.70522428f, 3.1051147f, [&](float x) {
        got.push_back(x);
        return false;
    });
    EXPECT_TRUE(got.empty()) << got.size() << " roots, the first " << (got.empty() ? 0.0f : got[0]);
}

// The torus's float root, polished by torus_refine (shape_leaf_refine, which surface_at calls),
// is the crossing rounded to float: on random tori and rays from near and far, the refined
// point is within half a float step of t (plus a hair) of the tube, where the float
// isolation's own root is often several steps off; every refined t stays within the refine's
// bound of the float one, and other kinds' t is returned as it is.
TEST(ShapeTorus, RefinedHitsLieOnTheSurface) {
    std::mt19937 rng(31);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    int hits = 0, raw_off = 0;
    for (int trial = 0; trial < 20; ++trial) {
        const float R = 0.6f + 0.3f * u(rng), r = 0.15f + 0.1f * u(rng);
        Shape s;
        ASSERT_EQ(make_shape(torus(R, r), s), nullptr);
        const auto tube_distance = [&](const ObjectRay& orr, float t) {
            const double px = double(orr.o.x) + double(t) * orr.d.x, py = double(orr.o.y) + double(t) * orr.d.y,
                         pz = double(orr.o.z) + double(t) * orr.d.z;
            const double q = std::sqrt(px * px + pz * pz) - R;
            return std::fabs(std::sqrt(q * q + py * py) - r);
        };
        for (int i = 0; i < 500; ++i) {
            const Vec3 target(1.2f * u(rng), 0.3f * u(rng), 1.2f * u(rng));
            const Vec3 dir = glm::normalize(Vec3(u(rng), u(rng), u(rng)) + Vec3(0.0f, 0.0f, 1e-3f));
            const float back = 2.0f + 40.0f * (1.0f + u(rng));  // from near and from far
            const ObjectRay orr{target - back * dir, dir};
            const float t = shape_leaf_hit(s, orr, 0.0f, infinity_f());
            if (!(t < infinity_f())) continue;
            ++hits;
            const float tr = shape_leaf_refine(s, orr, t);
            EXPECT_LE(std::fabs(tr - t), 1e-4f * (R + r)) << "trial " << trial << " ray " << i;
            const double half_step = 0.5 * (std::nextafter(tr, infinity_f()) - tr);
            EXPECT_LE(tube_distance(orr, tr), 1.01 * half_step + 1e-9) << "trial " << trial << " ray " << i;
            raw_off += tube_distance(orr, t) > 2.0 * half_step + 1e-9;
        }
    }
    EXPECT_GT(hits, 2000);
    EXPECT_GT(raw_off, hits / 100);  // the refine has work to do
    Shape b;
    ASSERT_EQ(make_shape(box(Vec3(-1), Vec3(1)), b), nullptr);
    EXPECT_EQ(shape_leaf_refine(b, ObjectRay{Vec3(0, 0, -5), Vec3(0, 0, 1)}, 4.0f), 4.0f);
}

// A ray stepping through a torus one crossing at a time (t_lo = the crossing before, as CSG
// objects and shadow rays do: shape_leaf_crossings) sees each crossing once: from outside to
// far away, an even number of crossings, strictly increasing; on random tori and rays aimed at
// them, with the isolation in float (the default) polished in double.
TEST(ShapeTorus, SteppingSeesEachCrossingOnce) {
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    int rays = 0, odd = 0, crossed = 0;
    for (int trial = 0; trial < 40; ++trial) {
        ShapeDesc d = torus(0.6f + 0.3f * u(rng), 0.15f + 0.1f * u(rng));
        d.position = Vec3(u(rng), u(rng), u(rng));
        d.rotation_deg = Vec3(180.0f * u(rng), 180.0f * u(rng), 180.0f * u(rng));
        d.scale = Vec3(1.0f + 0.5f * u(rng), 1.0f + 0.5f * u(rng), 1.0f + 0.5f * u(rng));
        Shape s;
        ASSERT_EQ(make_shape(d, s), nullptr);
        const Aabb b = shape_world_bounds(s);
        const Vec3 c = b.center(), e = b.extent();
        for (int i = 0; i < 500; ++i) {
            const Vec3 target = c + 0.5f * Vec3(u(rng) * e.x, u(rng) * e.y, u(rng) * e.z);
            const Vec3 dir = glm::normalize(Vec3(u(rng), u(rng), u(rng)) + Vec3(0.0f, 0.0f, 1e-3f));
            const Ray r{target - 3.0f * glm::length(e) * dir, 0.0f, dir, infinity_f()};
            const ObjectRay orr = shape_object_ray(s, r);
            float lo = 0.0f;
            int n = 0;
            for (; n < 8; ++n) {
                const float t = shape_leaf_hit(s, orr, lo, infinity_f());
                if (!(t < infinity_f())) break;
                EXPECT_GT(t, lo);
                lo = t;
            }
            ++rays;
            odd += n % 2;
            crossed += n > 0;
            EXPECT_LE(n, 4) << "trial " << trial << " ray " << i;
        }
    }
    EXPECT_GT(crossed, rays / 3);
    EXPECT_EQ(odd, 0) << "of " << rays << " rays";
    // from just inside the tube (as a ray refracted into glass starts: ε, 10⁻⁴ of the scene's
    // size and so more than 10⁻⁴ r, below the surface), in the torus's own frame: an odd
    // number of crossings. (From closer still the float isolation may lose the exit: 38 of 10⁵
    // rays started 0 to 2 × 10⁻³ r inside did; with the interval's hair at 10⁻⁵ instead of
    // 10⁻³, 6 of these did.)
    int even = 0, from_inside = 0;
    for (int trial = 0; trial < 100; ++trial) {
        const float R = 0.6f + 0.3f * u(rng), r = 0.15f + 0.1f * u(rng);
        Shape s;
        ASSERT_EQ(make_shape(torus(R, r), s), nullptr);
        for (int i = 0; i < 1000; ++i) {
            const float th = 3.14159265f * u(rng), ph = 3.14159265f * u(rng);
            const float depth = r * (1.0f - 1e-3f * (1.1f + u(rng)));  // 1e-4 r to 2.1e-3 r inside
            const Vec3 o((R + depth * std::cos(ph)) * std::cos(th), depth * std::sin(ph),
                         (R + depth * std::cos(ph)) * std::sin(th));
            const Vec3 dir = glm::normalize(Vec3(u(rng), u(rng), u(rng)) + Vec3(0.0f, 0.0f, 1e-3f));
            if (!shape_leaf_inside(s, o)) continue;
            ++from_inside;
            float lo = 0.0f;
            int n = 0;
            for (; n < 8; ++n) {
                const float t = shape_leaf_hit(s, ObjectRay{o, dir}, lo, infinity_f());
                if (!(t < infinity_f())) break;
                lo = t;
            }
            even += n % 2 == 0;
        }
    }
    EXPECT_GT(from_inside, 95000);  // with each window cut from the interval (the old way): 28126 even
    EXPECT_EQ(even, 0) << "of " << from_inside << " rays from inside";
}

// From inside each closed kind, the ray leaves through the far surface.
TEST(ShapeInside, RaysFromInside) {
    EXPECT_NEAR(hit_t(box(Vec3(-1), Vec3(1)), ray(Vec3(0), Vec3(0, 0, 1))), 1.0f, 1e-6);
    EXPECT_NEAR(hit_t(cylinder(1.0f, 2.0f), ray(Vec3(0, 1, 0), Vec3(1, 0, 0))), 1.0f, 1e-6);
    EXPECT_NEAR(hit_t(cylinder(1.0f, 2.0f), ray(Vec3(0, 1, 0), Vec3(0, 1, 0))), 1.0f, 1e-6);
    EXPECT_NEAR(hit_t(cone(1.0f, 0.0f, 1.0f), ray(Vec3(0, 0.25f, 0), Vec3(0, 1, 0))), 0.75f, 1e-5);
    EXPECT_NEAR(hit_t(cone(1.0f, 0.0f, 1.0f), ray(Vec3(0, 0.5f, 0), Vec3(1, 0, 0))), 0.5f, 1e-5);
    EXPECT_NEAR(hit_t(torus(1.0f, 0.25f), ray(Vec3(1, 0, 0), Vec3(1, 0, 0))), 0.25f, 1e-5);  // in the tube
    EXPECT_NEAR(hit_t(torus(1.0f, 0.25f), ray(Vec3(1, 0, 0), Vec3(0, 1, 0))), 0.25f, 1e-5);
    // along the tube's centre circle's tangent: leaves the tube at √(1.25² − 1) = 0.75
    EXPECT_NEAR(hit_t(torus(1.0f, 0.25f), ray(Vec3(1, 0, 0), Vec3(0, 0, 1))), 0.75f, 1e-5);
    EXPECT_TRUE(shape_leaf_inside(
        [] {
            Shape s;
            make_shape(torus(1.0f, 0.25f), s);
            return s;
        }(),
        Vec3(1, 0.1f, 0)));
}

// The torus quartic near grazing: a ray over the top of the tube (y = r) touches it, one
// slightly above misses, one slightly below hits near the top; through the hole along the axis
// misses; tangent to the inner equator; and from 10⁴ away the hit is as accurate as from near.
TEST(ShapeTorus, GrazingHoleAndFar) {
    const ShapeDesc t = torus(1.0f, 0.25f);
    EXPECT_LT(hit_t(t, ray(Vec3(-5, 0.2501f, 0), Vec3(1, 0, 0))), 0.0f);
    const float below = hit_t(t, ray(Vec3(-5, 0.2499f, 0), Vec3(1, 0, 0)));
    EXPECT_NEAR(below, 4.0f, 0.02f);                                         // x ≈ −1, the top of the left tube
    EXPECT_LT(hit_t(t, ray(Vec3(0, 5, 0), Vec3(0, -1, 0))), 0.0f);           // through the hole
    EXPECT_NEAR(hit_t(t, ray(Vec3(0, 5, 1), Vec3(0, -1, 0))), 4.75f, 1e-5);  // down onto the tube's top
    // tangent to the inner equator (ρ = 0.75) in the plane y = 0, just inside it: hits the tube
    EXPECT_GT(hit_t(t, ray(Vec3(-5, 0, 0.7499f), Vec3(1, 0, 0))), 0.0f);
    const float near = hit_t(t, ray(Vec3(-3, 0, 0), Vec3(1, 0, 0)));
    const float far = hit_t(t, ray(Vec3(-1e4f, 0, 0), Vec3(1, 0, 0)));
    EXPECT_NEAR(near, 1.75f, 1e-5);
    EXPECT_NEAR(far - (1e4f - 3.0f), 1.75f, 2e-3);  // float spacing at 1e4 is 1e-3
    // the four roots of a ray through both tubes, one by one
    const Ray r = ray(Vec3(-3, 0, 0), Vec3(1, 0, 0));
    Shape s;
    make_shape(t, s);
    const float expect[4] = {1.75f, 2.25f, 3.75f, 4.25f};
    float lo = 0.0f;
    for (float e : expect) {
        const float x = shape_leaf_hit(s, shape_object_ray(s, r), lo, infinity_f());
        ASSERT_LT(x, infinity_f());
        EXPECT_NEAR(x, e, 1e-5);
        lo = x;
    }
    EXPECT_EQ(shape_leaf_hit(s, shape_object_ray(s, r), lo, infinity_f()), infinity_f());
}

// Normals point out of the solid, through the placement (a scaled box keeps axis normals).
TEST(ShapeNormals, Outward) {
    Scene sc = one_material_scene();
    ShapeDesc b = box(Vec3(-1), Vec3(1));
    b.scale = Vec3(2, 1, 1);
    b.rotation_deg = Vec3(0, 0, 90);
    ASSERT_EQ(add_shape(sc, b), nullptr);
    ASSERT_EQ(add_shape(sc, torus(1.0f, 0.25f)), nullptr);
    sc.epsilon = scene_epsilon(sc);
    const SceneView v = make_view(sc);
    // rotated 90° about z: the long axis (2) is y
    const Ray r = ray(Vec3(0, 5, 0), Vec3(0, -1, 0));
    const Hit h = closest_hit(v, r);
    ASSERT_TRUE(h.found());
    EXPECT_NEAR(h.t, 3.0f, 1e-5);
    const SurfacePoint p = surface_at(v, r, h);
    EXPECT_NEAR(p.normal.y, 1.0f, 1e-5);
}

// CSG identities: A − A is empty; A ∩ A hits where A does; A ∪ B and B ∪ A hit alike.
TEST(Csg, Identities) {
    const ShapeDesc a = box(Vec3(-1), Vec3(1));
    const ShapeDesc b = ball(Vec3(1, 0, 0), 0.8f);
    Scene diff = one_material_scene(), inter = one_material_scene(), ab = one_material_scene(),
          ba = one_material_scene(), alone = one_material_scene();
    ASSERT_EQ(add_csg(diff, {a, a}, {k_csg_leaf, k_csg_leaf, k_csg_difference}), nullptr);
    ASSERT_EQ(add_csg(inter, {a, a}, {k_csg_leaf, k_csg_leaf, k_csg_intersection}), nullptr);
    ASSERT_EQ(add_csg(ab, {a, b}, {k_csg_leaf, k_csg_leaf, k_csg_union}), nullptr);
    ASSERT_EQ(add_csg(ba, {b, a}, {k_csg_leaf, k_csg_leaf, k_csg_union}), nullptr);
    ASSERT_EQ(add_shape(alone, a), nullptr);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    int hits = 0;
    for (int i = 0; i < 4000; ++i) {
        const Vec3 o(3.0f * u(rng), 3.0f * u(rng), 3.0f * u(rng));
        const Ray r = ray(o, Vec3(u(rng), u(rng), u(rng)) + Vec3(1e-3f));
        EXPECT_FALSE(closest_hit(make_view(diff), r).found());
        EXPECT_FALSE(occluded(make_view(diff), r));
        const Hit h1 = closest_hit(make_view(inter), r), h0 = closest_hit(make_view(alone), r);
        ASSERT_EQ(h1.found(), h0.found());
        if (h0.found()) { EXPECT_EQ(h1.t, h0.t); }
        const Hit h2 = closest_hit(make_view(ab), r), h3 = closest_hit(make_view(ba), r);
        ASSERT_EQ(h2.found(), h3.found());
        if (h2.found()) {
            ++hits;
            EXPECT_EQ(h2.t, h3.t);
            EXPECT_EQ(surface_at(make_view(ab), r, h2).normal, surface_at(make_view(ba), r, h3).normal);
        }
    }
    EXPECT_GT(hits, 500);
}

// A cube minus a sphere at its face's centre: a ray into the dimple meets the sphere's surface
// at the sphere's far side, with the normal turned towards the ray (out of the result); a ray
// that misses the dimple meets the face.
TEST(Csg, DifferenceDimple) {
    Scene s = one_material_scene();
    ASSERT_EQ(
        add_csg(s, {box(Vec3(-1), Vec3(1)), ball(Vec3(0, 0, 1), 0.5f)}, {k_csg_leaf, k_csg_leaf, k_csg_difference}),
        nullptr);
    s.epsilon = scene_epsilon(s);
    const SceneView v = make_view(s);
    const Ray r = ray(Vec3(0, 0, 5), Vec3(0, 0, -1));
    const Hit h = closest_hit(v, r);
    ASSERT_TRUE(h.found());
    EXPECT_NEAR(h.t, 4.5f, 1e-5);  // z = 0.5, the bottom of the dimple
    const SurfacePoint p = surface_at(v, r, h);
    EXPECT_NEAR(p.normal.z, 1.0f, 1e-5);  // faces the ray: the result's outside
    const Ray side = ray(Vec3(0.8f, 0.8f, 5), Vec3(0, 0, -1));
    const Hit hs = closest_hit(v, side);
    ASSERT_TRUE(hs.found());
    EXPECT_NEAR(hs.t, 4.0f, 1e-5);
    // from inside the dimple's wall (in the cube, outside the sphere), towards the sphere
    const Hit hi = closest_hit(v, ray(Vec3(0, 0, -0.5f), Vec3(0, 0, 1)));
    ASSERT_TRUE(hi.found());
    EXPECT_NEAR(hi.t, 1.0f, 1e-5);
}

// Filtered shadows (SPEC §8.6) through shapes: a glass box is crossed twice (τ²); a CSG
// glass cube with a hole bored through it is crossed four times on a ray through the solid
// part and twice through the hole... along the hole's axis, not at all.
TEST(Csg, TransmittanceThroughShapes) {
    Scene s = one_material_scene(0.5f);
    ASSERT_EQ(add_shape(s, box(Vec3(-1), Vec3(1))), nullptr);
    EXPECT_FLOAT_EQ(transmittance(make_view(s), ray(Vec3(0, 0, -5), Vec3(0, 0, 1))), 0.25f);
    Scene c = one_material_scene(0.5f);
    ShapeDesc hole = cylinder(0.3f, 4.0f);
    hole.position = Vec3(0, -2, 0);
    ASSERT_EQ(add_csg(c, {box(Vec3(-1), Vec3(1)), hole}, {k_csg_leaf, k_csg_leaf, k_csg_difference}), nullptr);
    const SceneView v = make_view(c);
    EXPECT_FLOAT_EQ(transmittance(v, ray(Vec3(0, -5, 0), Vec3(0, 1, 0))), 1.0f);      // down the hole
    EXPECT_FLOAT_EQ(transmittance(v, ray(Vec3(0, 0, -5), Vec3(0, 0, 1))), 0.0625f);   // across it: 4 walls
    EXPECT_FLOAT_EQ(transmittance(v, ray(Vec3(0.6f, 0, -5), Vec3(0, 0, 1))), 0.25f);  // beside it
    EXPECT_FALSE(occluded(v, ray(Vec3(0, -5, 0), Vec3(0, 1, 0))));
    EXPECT_TRUE(occluded(v, ray(Vec3(0.6f, 0, -5), Vec3(0, 0, 1))));
}

// Refraction through a CSG lens (sphere ∩ sphere) with index 1: the ray passes straight through,
// entering and leaving by the tree's inside/outside; the color is the background behind it.
TEST(Csg, RefractionThroughCsgIsStraight) {
    Scene s;
    Material glass{};
    glass.transparency = 1.0f;
    glass.refraction = 1.0f;
    s.materials.push_back(glass);
    Material matte{};
    matte.specular = 0.0f;
    s.materials.push_back(matte);
    ShapeDesc a = ball(Vec3(0, 0, 0.5f), 1.0f), b = ball(Vec3(0, 0, -0.5f), 1.0f);
    ASSERT_EQ(add_csg(s, {a, b}, {k_csg_leaf, k_csg_leaf, k_csg_intersection}), nullptr);
    ShapeDesc wall = plane(Vec3(0, 0, 1), Vec3(0, 0, -5));
    wall.material = 1;
    wall.color = Vec3(0.25f, 0.5f, 0.75f);
    ASSERT_EQ(add_shape(s, wall), nullptr);
    s.lights.push_back(PointLight{Vec3(0, 10, -4), Vec3(1.0f)});
    s.settings.depth = 4;
    s.epsilon = scene_epsilon(s);
    const SceneView v = make_view(s);
    RayCounts counts{};
    const Vec3 through = trace_tree(v, s.settings, ray(Vec3(0.1f, 0, 10), Vec3(0, 0, -1)), counts);
    Scene bare = s;
    bare.shapes.clear();
    bare.shape_descs.clear();
    bare.csg_ops.clear();
    bare.top_shapes.clear();
    bare.unbounded_shapes = 0;
    ASSERT_EQ(add_shape(bare, wall), nullptr);
    RayCounts c2{};
    const Vec3 direct = trace_tree(make_view(bare), bare.settings, ray(Vec3(0.1f, 0, 10), Vec3(0, 0, -1)), c2);
    EXPECT_NEAR(through.x, direct.x, 1e-5);
    EXPECT_NEAR(through.y, direct.y, 1e-5);
    EXPECT_NEAR(through.z, direct.z, 1e-5);
    EXPECT_GT(direct.z, 0.0f);
    EXPECT_EQ(counts.refraction, 2u);  // in and out of the lens, as the tree says
}

// The BVH (planes outside it) and brute force find the same hits in a mixed scene.
// closest_hit through the tree tests tori and CSG objects after the walk (intersect.hpp's
// `later`, k_deferred_shapes of them; more send the ray through the tree a second time). A row
// of tori along x, the first twelve with their axis along x (the row's axis passes through
// their holes), the next twelve upright (the axis crosses their tubes), a box among the first
// and a CSG object past the last: a ray along the axis from the left end passes twelve tori's
// boxes before it meets the first upright tube, more than `later` holds.
TEST(ShapeBvh, DeferredShapesBeyondTheListAreTested) {
    Scene s = one_material_scene();
    for (int i = 0; i < 24; ++i) {
        ShapeDesc t = torus(0.4f, 0.1f);
        t.position = Vec3(2.0f * i, 0, 0);
        if (i < 12) t.rotation_deg = Vec3(0, 0, 90);  // its axis along x
        ASSERT_EQ(add_shape(s, t), nullptr);
    }
    ASSERT_EQ(add_shape(s, box(Vec3(8.9f, -0.1f, 0.2f), Vec3(9.1f, 0.1f, 0.3f))), nullptr);  // beside the axis
    ASSERT_EQ(add_csg(s, {box(Vec3(60, -1, -1), Vec3(61, 1, 1)), ball(Vec3(60, 0, 0), 0.5f)},
                      {k_csg_leaf, k_csg_leaf, k_csg_difference}),
              nullptr);
    s.epsilon = scene_epsilon(s);
    const SceneView brute = make_view(s);
    build_scene_bvh(s);
    const SceneView bvh = make_view(s);
    ASSERT_GT(bvh.bvh.node_count, 0u);
    const std::uint32_t shape_base = static_cast<std::uint32_t>(s.spheres.size() + s.triangles.size());
    // from x = −1: through twelve holes, then the first upright torus's tube at x = 24 − 0.5
    const Hit first = closest_hit(bvh, ray(Vec3(-1, 0, 0), Vec3(1, 0, 0)));
    ASSERT_TRUE(first.found());
    EXPECT_EQ(first.prim, shape_base + 12u);
    EXPECT_NEAR(first.t, 24.5f, 1e-4f);
    int kinds[3] = {0, 0, 0};  // torus, box, CSG
    for (int i = 0; i < 240; ++i) {
        const float z = 0.25f * static_cast<float>(i % 3) / 2.0f;  // 0, 0.125, 0.25: inside the holes
        const Ray r = ray(Vec3(static_cast<float>(i % 60) - 1.0f, 0.0f, z), Vec3(1, 0, 0));
        const Hit a = closest_hit(brute, r), b = closest_hit(bvh, r);
        ASSERT_EQ(a.found(), b.found()) << i;
        if (!a.found()) continue;
        EXPECT_NEAR(a.t, b.t, 1e-5f * a.t) << i;  // the torus's bracket starts where each ray's t_max was
        EXPECT_EQ(a.prim, b.prim) << i;
        const Shape& hit = s.shapes[b.prim - shape_base];
        ++kinds[(hit.flags & k_shape_csg_leaf) != 0 ? 2 : hit.kind == k_shape_kind_torus ? 0 : 1];
    }
    EXPECT_GT(kinds[0], 50);
    EXPECT_GT(kinds[1], 10);
    EXPECT_GT(kinds[2], 10);
}

TEST(ShapeBvh, SameAsBruteForce) {
    Scene s = one_material_scene();
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int i = 0; i < 60; ++i) {
        const std::uint32_t kinds[6] = {k_shape_kind_box,  k_shape_kind_cylinder, k_shape_kind_cone,
                                        k_shape_kind_disc, k_shape_kind_torus,    k_shape_kind_box};
        ShapeDesc d = desc(kinds[i % 6]);
        d.v[0] = Vec3(-0.2f);
        d.v[1] = Vec3(0.2f);
        d.n[0] = 0.2f;
        d.n[1] = 0.05f;
        d.n[2] = 0.3f;
        d.on_off = 1;
        d.position = Vec3(3 * u(rng), 3 * u(rng), 3 * u(rng));
        d.rotation_deg = Vec3(90 * u(rng), 90 * u(rng), 0);
        ASSERT_EQ(add_shape(s, d), nullptr);
        s.spheres.push_back(Sphere{Vec3(3 * u(rng), 3 * u(rng), 3 * u(rng)), 0.1f, Vec3(1), 0});
    }
    ASSERT_EQ(add_shape(s, plane(Vec3(0, 1, 0), Vec3(0, -3, 0))), nullptr);
    ASSERT_EQ(
        add_csg(s, {box(Vec3(-0.3f), Vec3(0.3f)), ball(Vec3(0.3f), 0.3f)}, {k_csg_leaf, k_csg_leaf, k_csg_difference}),
        nullptr);
    EXPECT_EQ(s.unbounded_shapes, 1u);
    EXPECT_EQ(s.top_shapes[0], 60u);
    s.epsilon = scene_epsilon(s);
    const SceneView brute = make_view(s);
    build_scene_bvh(s);
    const SceneView bvh = make_view(s);
    ASSERT_GT(bvh.bvh.node_count, 0u);
    EXPECT_EQ(bvh.bvh.host, nullptr);  // the host's wide tree holds spheres and triangles only
    int hits = 0;
    for (int i = 0; i < 5000; ++i) {
        const Ray r = ray(Vec3(6 * u(rng), 6 * u(rng), 6 * u(rng)), Vec3(u(rng), u(rng), u(rng)) + Vec3(1e-3f));
        const Hit a = closest_hit(brute, r), b = closest_hit(bvh, r);
        ASSERT_EQ(a.found(), b.found()) << i;
        if (!a.found()) continue;
        ++hits;
        EXPECT_EQ(a.t, b.t);
        EXPECT_EQ(a.prim, b.prim);
        EXPECT_EQ(occluded(brute, r), occluded(bvh, r));
        EXPECT_FLOAT_EQ(transmittance(brute, r), transmittance(bvh, r));
    }
    EXPECT_GT(hits, 1000);
    // A wide tree given to such a scene anyway is passed by (intersect.hpp's has_shapes).
    attach_wide_bvh(s.bvh);
    const SceneView forced = make_view(s);
    ASSERT_NE(forced.bvh.host, nullptr);
    for (int i = 0; i < 2000; ++i) {
        const Ray r = ray(Vec3(6 * u(rng), 6 * u(rng), 6 * u(rng)), Vec3(u(rng), u(rng), u(rng)) + Vec3(1e-3f));
        const Hit a = closest_hit(brute, r), b = closest_hit(forced, r);
        ASSERT_EQ(a.found(), b.found()) << i;
        if (a.found()) { EXPECT_EQ(a.prim, b.prim) << i; }
        EXPECT_EQ(occluded(brute, r), occluded(forced, r)) << i;
    }
}
