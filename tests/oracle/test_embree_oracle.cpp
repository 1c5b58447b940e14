// Embree oracle (issue 2, item 6): gpurt's brute-force nearest hit (include/gpurt/intersect.hpp)
// against Embree 3 on the same rays and primitives. Spheres go to Embree as
// RTC_GEOMETRY_TYPE_SPHERE_POINT, triangles as RTC_GEOMETRY_TYPE_TRIANGLE, in a scene built
// with RTC_SCENE_FLAG_ROBUST (Embree's watertight mode).
//
// Agreement for a ray: both miss, or both hit the same primitive with t within 1e-4
// relative. Two float implementations can disagree where the answer is decided by rounding:
// a ray grazing a sphere's silhouette or a triangle's edge (hit in one, miss in the other),
// or two primitives at the same distance (a shared mesh edge, two surfaces crossing) where
// either primitive is right. We classify every ray, print the counts, and bound them:
//   - "ties" (different primitives whose t agree within 1e-4 relative) are right answers;
//   - every other difference is a "disagreement", allowed for at most 0.01 % of the random
//     rays (0.1 % of the mesh camera rays); in each one gpurt must be right by a
//     double-precision judge, or the ray must be a knife-edge case (see compare_ray).
// Measured (Embree 3.13.5, Debian 12): 120,000 random rays, 10 disagreements, all
// near-grazing sphere hits where Embree's t is off by 1e-4..3e-4 relative and gpurt's is
// within 1e-4 of the exact t, or origins within 1e-3 of a sphere surface (t ~ 1e-4, so a
// 1e-8 absolute difference is 1e-4 relative); no ties. The meshes: no disagreements, one tie.
#include "gpurt/intersect.hpp"
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/scene.hpp"

#include "embree_scene.hpp"
#include "random_scene.hpp"

#include <gtest/gtest.h>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

using namespace gpurt;

namespace {

constexpr double k_rel_tol = 1e-4;

/// One Embree device for the whole binary.
RTCDevice embree_device() {
    static RTCDevice device = test::new_embree_device("threads=2");
    return device;
}

/// The scene's primitives in Embree, numbered as in gpurt: geometry 0 = spheres (as
/// RTC_GEOMETRY_TYPE_SPHERE_POINT), then the triangles (each when present).
test::EmbreeScene embree_scene(const Scene& s) {
    RTCDevice dev = embree_device();
    test::EmbreeScene e(dev, RTC_SCENE_FLAG_ROBUST, RTC_BUILD_QUALITY_HIGH);
    if (!s.spheres.empty()) {
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_SPHERE_POINT);
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                                                              4 * sizeof(float), s.spheres.size()));
        for (std::size_t i = 0; i < s.spheres.size(); ++i) {
            v[4 * i + 0] = s.spheres[i].center.x;
            v[4 * i + 1] = s.spheres[i].center.y;
            v[4 * i + 2] = s.spheres[i].center.z;
            v[4 * i + 3] = s.spheres[i].radius;
        }
        e.attach(g, static_cast<std::uint32_t>(s.spheres.size()));
    }
    if (!s.triangles.empty()) e.attach_triangles(s.triangles);
    e.commit();
    return e;
}

// ---- double-precision judge for the rays where the two disagree -------------------------

/// How close ray r is to changing its answer for primitive `prim`, in double: for a sphere
/// |t_h²| / r² (0 on the silhouette), for a triangle the smallest barycentric coordinate of
/// the plane hit, as a magnitude (0 on an edge). Also writes the exact t (or −1 for a miss).
double knife_edge_margin(const Scene& s, const Ray& r, std::uint32_t prim, double& t_exact) {
    const double o[3] = {r.origin.x, r.origin.y, r.origin.z}, d[3] = {r.dir.x, r.dir.y, r.dir.z};
    t_exact = -1.0;
    if (prim < s.spheres.size()) {
        const Sphere& sp = s.spheres[prim];
        const double v[3] = {sp.center.x - o[0], sp.center.y - o[1], sp.center.z - o[2]};
        const double tc = v[0] * d[0] + v[1] * d[1] + v[2] * d[2];
        const double rr = double(sp.radius) * sp.radius;
        const double th2 = rr - (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + tc * tc;
        if (th2 >= 0.0) {
            const double th = std::sqrt(th2);
            t_exact = tc - th > 0.0 ? tc - th : (tc + th > 0.0 ? tc + th : -1.0);
        }
        const double inside = std::fabs(rr - (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])) / rr;  // origin on surface
        return std::min(std::fabs(th2) / rr, inside);
    }
    const Triangle& tri = s.triangles[prim - s.spheres.size()];
    const double a[3] = {tri.a.x, tri.a.y, tri.a.z}, b[3] = {tri.b.x, tri.b.y, tri.b.z},
                 c[3] = {tri.c.x, tri.c.y, tri.c.z};
    double e1[3], e2[3], p[3], q[3], tv[3];
    for (int k = 0; k < 3; ++k) {
        e1[k] = b[k] - a[k];
        e2[k] = c[k] - a[k];
        tv[k] = o[k] - a[k];
    }
    p[0] = d[1] * e2[2] - d[2] * e2[1];
    p[1] = d[2] * e2[0] - d[0] * e2[2];
    p[2] = d[0] * e2[1] - d[1] * e2[0];
    const double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
    if (det == 0.0) return 0.0;
    const double u = (tv[0] * p[0] + tv[1] * p[1] + tv[2] * p[2]) / det;
    q[0] = tv[1] * e1[2] - tv[2] * e1[1];
    q[1] = tv[2] * e1[0] - tv[0] * e1[2];
    q[2] = tv[0] * e1[1] - tv[1] * e1[0];
    const double v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
    const double t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
    if (u >= 0 && v >= 0 && u + v <= 1 && t > 0) t_exact = t;
    return std::min({std::fabs(u), std::fabs(v), std::fabs(1.0 - u - v), std::fabs(t) * 1e-3});
}

/// Nearest hit over all primitives in double precision (the judge's own answer).
Hit exact_closest(const Scene& s, const Ray& r, double& t_best) {
    t_best = std::numeric_limits<double>::infinity();
    Hit best = no_hit(r.t_max);
    const std::uint32_t n = static_cast<std::uint32_t>(s.spheres.size() + s.triangles.size());
    for (std::uint32_t p = 0; p < n; ++p) {
        double t;
        knife_edge_margin(s, r, p, t);
        if (t > 0.0 && t < t_best) {
            t_best = t;
            best = Hit{static_cast<float>(t), p};
        }
    }
    return best;
}

struct Tally {
    std::uint64_t rays = 0, both_miss = 0, agree_hit = 0, ties = 0, disagree = 0, unexplained = 0;
    std::uint64_t sphere_hits = 0, triangle_hits = 0;
    double max_rel_t = 0.0;
    void print(const char* what) const {
        std::printf(
            "[ oracle ] %s: %llu rays: %llu both miss, %llu same hit (max rel dt %.2e), %llu ties, "
            "%llu disagree (%llu unexplained by double precision); hits on spheres %llu, triangles %llu\n",
            what, (unsigned long long)rays, (unsigned long long)both_miss, (unsigned long long)agree_hit, max_rel_t,
            (unsigned long long)ties, (unsigned long long)disagree, (unsigned long long)unexplained,
            (unsigned long long)sphere_hits, (unsigned long long)triangle_hits);
    }
};

bool t_close(double a, double b) { return std::fabs(a - b) <= k_rel_tol * std::max(std::fabs(a), std::fabs(b)); }

/// Compares one ray; on a disagreement asks the double-precision judge whether it is a
/// knife-edge case (margin below 1e-4 for one of the primitives involved).
void compare_ray(const Scene& s, const SceneView& v, const test::EmbreeScene& e, const Ray& r, Tally& tally,
                 int& reported) {
    ++tally.rays;
    const Hit g = closest_hit(v, r);
    const Hit h = e.closest(r);
    if (!g.found() && !h.found()) {
        ++tally.both_miss;
        return;
    }
    if (g.found()) (g.prim < s.spheres.size() ? tally.sphere_hits : tally.triangle_hits) += 1;
    if (g.found() && h.found() && g.prim == h.prim && t_close(g.t, h.t)) {
        ++tally.agree_hit;
        tally.max_rel_t = std::max(tally.max_rel_t, std::fabs(double(g.t) - h.t) / std::max(g.t, h.t));
        return;
    }
    if (g.found() && h.found() && g.prim != h.prim && t_close(g.t, h.t)) {
        ++tally.ties;
        return;
    }
    // A disagreement. Embree's float sphere test is itself off by more than 1e-4 on some
    // near-grazing rays, so the double-precision judge decides who is right: gpurt passes
    // if it found the exact nearest primitive with t within 1e-4 relative (plus 1e-6
    // absolute: a few float ulps of the coordinates, for origins next to a surface), or if
    // the ray is a knife-edge case for a primitive involved (margin below 1e-4).
    ++tally.disagree;
    double margin = 1.0, tg = -1.0, th = -1.0, tx = -1.0;
    if (g.found()) margin = std::min(margin, knife_edge_margin(s, r, g.prim, tg));
    if (h.found()) margin = std::min(margin, knife_edge_margin(s, r, h.prim, th));
    const Hit x = exact_closest(s, r, tx);
    const bool gpurt_exact = (!x.found() && !g.found()) ||
                             (x.found() && g.found() && x.prim == g.prim && std::fabs(g.t - tx) <= 1e-4 * tx + 1e-6);
    const bool knife_edge = margin < 1e-4;
    if (!gpurt_exact && !knife_edge) ++tally.unexplained;
    if (reported++ < 10) {
        std::printf(
            "[ oracle ] disagreement (%s): o=(%.9g,%.9g,%.9g) d=(%.9g,%.9g,%.9g): gpurt %s prim %u t %.9g, "
            "embree %s prim %u t %.9g; exact %s prim %u t %.9g; margin %.3g\n",
            gpurt_exact ? "gpurt matches double precision" : (knife_edge ? "knife edge" : "UNEXPLAINED"), r.origin.x,
            r.origin.y, r.origin.z, r.dir.x, r.dir.y, r.dir.z, g.found() ? "hit" : "miss", g.prim, g.t,
            h.found() ? "hit" : "miss", h.prim, h.t, x.found() ? "hit" : "miss", x.prim, tx, margin);
    }
}

void expect_agreement(const Tally& t, double max_disagree_fraction) {
    EXPECT_EQ(t.unexplained, 0u) << "gpurt wrong by the double-precision judge, and not a knife edge";
    EXPECT_LE(double(t.disagree), max_disagree_fraction * double(t.rays)) << "too many disagreements";
    EXPECT_LE(double(t.ties), 1e-3 * double(t.rays)) << "too many ties";
}

}  // namespace

TEST(EmbreeOracle, DeviceStarts) { ASSERT_NE(embree_device(), nullptr); }

namespace {

/// How gpurt traces in a parameterized test: brute force, the binary BVH or the host's wide BVH.
enum class Accel { brute, binary, wide };

void build_accel(Scene& s, Accel a) {
    if (a == Accel::brute) return;
    BvhBuildOptions opt;
    opt.host_wide = a == Accel::wide;
    build_scene_bvh(s, opt);
}

std::string accel_name(const ::testing::TestParamInfo<Accel>& i) {
    return i.param == Accel::brute ? "BruteForce" : i.param == Accel::binary ? "Binary" : "Wide";
}

}  // namespace

class EmbreeOracleRandom : public ::testing::TestWithParam<Accel> {};

TEST_P(EmbreeOracleRandom, RandomRaysAgainstRandomSpheresAndTriangles) {
    ASSERT_NE(embree_device(), nullptr);
    Tally tally;
    int reported = 0;
    const int scenes = 100, rays_per_scene = 1200;  // 120,000 rays
    for (int sc = 0; sc < scenes; ++sc) {
        test::Rng rng(90000u + static_cast<std::uint64_t>(sc));
        Scene s;
        const int spheres = rng.int_in(1, 30), triangles = rng.int_in(1, 60);
        for (int i = 0; i < spheres; ++i) {
            s.spheres.push_back(Sphere{rng.in_box(-5.0f, 5.0f), rng.uniform(0.1f, 2.0f), Vec3(1.0f), 0u});
        }
        for (int i = 0; i < triangles; ++i) {
            s.triangles.push_back(test::random_triangle(rng, rng.in_box(-5.0f, 5.0f), rng.uniform(0.3f, 3.0f), 0));
        }
        s.materials.push_back(Material{1, 0, 0, 1, 0});
        build_accel(s, GetParam());
        const SceneView v = make_view(s);
        EXPECT_EQ(v.bvh.host != nullptr, GetParam() == Accel::wide);
        const test::EmbreeScene e = embree_scene(s);
        for (int i = 0; i < rays_per_scene; ++i) {
            // Origins in and around the scene; 3/4 of the rays aim at a primitive so that most
            // hit, some from inside spheres, the rest go anywhere.
            const Vec3 o = rng.in_box(-8.0f, 8.0f);
            Vec3 aim;
            const int kind = i % 4;
            if (kind == 0) {
                aim = o + rng.unit_vector();
            } else if (kind == 1) {
                const Sphere& sp = s.spheres[rng.int_in(0, spheres - 1)];
                aim = sp.center + 1.1f * sp.radius * rng.unit_vector();
            } else {
                const Triangle& t = s.triangles[rng.int_in(0, triangles - 1)];
                const float a = rng.uniform(-0.1f, 1.1f), b = rng.uniform(-0.1f, 1.1f - a);
                aim = t.a + a * (t.b - t.a) + b * (t.c - t.a);
            }
            if (glm::length(aim - o) < 1e-3f) aim = o + Vec3(0.0f, 0.0f, 1.0f);
            const Ray r{o, 0.0f, glm::normalize(aim - o), infinity_f()};
            compare_ray(s, v, e, r, tally, reported);
        }
    }
    tally.print("random scenes");
    RecordProperty("rays", std::to_string(tally.rays));
    RecordProperty("disagreements", std::to_string(tally.disagree));
    RecordProperty("ties", std::to_string(tally.ties));
    ASSERT_GE(tally.rays, 100000u);
    EXPECT_GT(tally.sphere_hits, 20000u);
    EXPECT_GT(tally.triangle_hits, 20000u);
    EXPECT_GT(tally.both_miss, 5000u);
    expect_agreement(tally, 1e-4);  // >= 99.99 % agree
}

INSTANTIATE_TEST_SUITE_P(Traversal, EmbreeOracleRandom, ::testing::Values(Accel::brute, Accel::binary, Accel::wide),
                         accel_name);

namespace {

/// Triangles of an OBJ file (tinyobjloader triangulates polygons).
bool load_obj(const std::string& path, std::vector<Triangle>& out) {
    tinyobj::ObjReaderConfig cfg;
    cfg.triangulate = true;
    cfg.vertex_color = false;
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(path, cfg)) return false;
    const auto& vtx = reader.GetAttrib().vertices;
    for (const auto& shape : reader.GetShapes()) {
        const auto& idx = shape.mesh.indices;
        for (std::size_t k = 0; k + 2 < idx.size(); k += 3) {
            Triangle t{};
            Vec3* corner[3] = {&t.a, &t.b, &t.c};
            for (int j = 0; j < 3; ++j) {
                const int vi = idx[k + j].vertex_index;
                *corner[j] = Vec3(vtx[3 * vi + 0], vtx[3 * vi + 1], vtx[3 * vi + 2]);
            }
            t.color = Vec3(1.0f);
            out.push_back(t);
        }
    }
    return true;
}

/// Every camera ray (SPEC §3) of a w × h view that frames the mesh, gpurt brute force vs Embree.
Tally mesh_camera_rays(const std::string& file, int w, int h, std::size_t expect_triangles, Accel accel) {
    Tally tally;
    Scene s;
    if (!load_obj(file, s.triangles)) {
        ADD_FAILURE() << "cannot read " << file;
        return tally;
    }
    EXPECT_EQ(s.triangles.size(), expect_triangles);
    s.materials.push_back(Material{1, 0, 0, 1, 0});
    Vec3 lo(infinity_f()), hi(-infinity_f());
    for (const Triangle& t : s.triangles) {
        lo = min_v(lo, min_v(t.a, min_v(t.b, t.c)));
        hi = max_v(hi, max_v(t.a, max_v(t.b, t.c)));
    }
    const Vec3 centre = 0.5f * (lo + hi);
    const float radius = 0.5f * glm::length(hi - lo);
    // A view from the front-right and a little above, at 2.2 bounding radii, the mesh
    // filling most of the frame (zoom = W: about 53° across).
    const Vec3 eye = centre + radius * Vec3(1.2f, 0.7f, 1.7f);
    const Camera cam = test::look_at_camera(eye, centre, Vec3(0.0f, 1.0f, 0.0f), w, h, static_cast<float>(w));
    build_accel(s, accel);
    const SceneView v = make_view(s);
    EXPECT_EQ(v.bvh.node_count > 0, accel != Accel::brute);
    EXPECT_EQ(v.bvh.host != nullptr, accel == Accel::wide);
    const test::EmbreeScene e = embree_scene(s);
    int reported = 0;
    for (int j = 0; j < h; ++j) {
        for (int i = 0; i < w; ++i) compare_ray(s, v, e, camera_ray_pixel(cam, i, j), tally, reported);
    }
    return tally;
}

std::string mesh_path(const char* name) { return std::string(GPURT_MESH_DIR) + "/" + name; }

}  // namespace

TEST(EmbreeOracle, EveryCameraRayOfTheStanfordBunnyBruteForce) {
    const std::string file = mesh_path("stanford-bunny.obj");
    if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent";
    ASSERT_NE(embree_device(), nullptr);
    // Brute force tests all 69,451 triangles for every ray (measured ~1.8 ms a ray here), so
    // this camera is 80×60 (4,800 rays, ~9 s) in optimised builds and 20×15 in unoptimised
    // ones; the BVH test below takes every ray of a 160×120 camera.
#ifdef NDEBUG
    const int w = 80, h = 60;
#else
    const int w = 20, h = 15;
#endif
    const Tally t = mesh_camera_rays(file, w, h, 69451, Accel::brute);
    t.print("stanford-bunny camera rays, brute force");
    EXPECT_EQ(t.rays, std::uint64_t(w) * h);
    EXPECT_GT(t.triangle_hits, t.rays / 5) << "the camera must see the bunny";
    // A closed mesh seen by a camera: rays through shared edges and vertices hit two
    // triangles at the same t; either is right (a tie).
    expect_agreement(t, 1e-3);
}

class EmbreeOracleBvh : public ::testing::TestWithParam<Accel> {};

TEST_P(EmbreeOracleBvh, EveryCameraRayOfTheStanfordBunnyThroughTheBvh) {
    const std::string file = mesh_path("stanford-bunny.obj");
    if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent";
    ASSERT_NE(embree_device(), nullptr);
    const Tally t = mesh_camera_rays(file, 160, 120, 69451, GetParam());
    t.print(GetParam() == Accel::wide ? "stanford-bunny camera rays, wide BVH" : "stanford-bunny camera rays, BVH");
    EXPECT_EQ(t.rays, 160u * 120u);
    EXPECT_GT(t.triangle_hits, t.rays / 5) << "the camera must see the bunny";
    expect_agreement(t, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Traversal, EmbreeOracleBvh, ::testing::Values(Accel::binary, Accel::wide), accel_name);

TEST(EmbreeOracle, EveryCameraRayOfTheCornellBox) {
    const std::string file = mesh_path("cornell/CornellBox-Original.obj");
    if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent";
    ASSERT_NE(embree_device(), nullptr);
    // Camera outside the open front of the box: rays cross many shared edges.
    const Tally t = mesh_camera_rays(file, 160, 120, 36, Accel::brute);
    t.print("Cornell box camera rays");
    EXPECT_GT(t.triangle_hits, t.rays / 2);
    expect_agreement(t, 1e-3);
}
