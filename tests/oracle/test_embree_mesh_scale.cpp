// Embree oracle at scale (issue 4, item 4): gpurt's BVH path (closest_hit / occluded of
// include/gpurt/intersect.hpp with Scene::bvh built) against Embree 3 on millions of rays on
// the Stanford bunny and dragon of ../shared/meshes (GPURT_MESH_DIR; skipped when absent).
//
// Rays per mesh (all traced by both, on every core):
//   - primary:    the "mesh-rays" camera of shared/bench/PEERS.md, 1920×1080 (bench/mesh_rays_workload.hpp);
//   - shadow:     from every primary hit towards the workload's light, closest hit and any-hit;
//   - reflection: the mirror rays of the primary hits;
//   - random:     1,000,000 incoherent rays: from the bounding sphere towards a random point of the
//                 bounding box, from on/near the bounding sphere in a random direction, and from a
//                 random point of the box in a random direction.
// Both get exactly the same triangles: those of gpurt's load_obj (which drops zero-area faces),
// so primitive indices match.
//
// Agreement for a ray: both miss, both hit the same triangle with t within 1e-4 relative, or
// both hit with t within 1e-4 relative (a "tie": two triangles at one distance, a shared edge
// or vertex; either is right). Thresholds (issue 4): hit-or-miss agreement >= 99.99 % per ray
// kind, and at most 0.01 % of the rays that both hit may do so at different t. Every
// disagreement is also put to a double-precision judge (brute force over all triangles): it
// must be a knife-edge case (a barycentric coordinate of a triangle involved within 1e-4 of
// 0) or gpurt must match the exact answer; otherwise it counts as "unexplained", and none are
// allowed.
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/intersect.hpp"
#include "gpurt/io/obj.hpp"
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/scene.hpp"

#include "embree_scene.hpp"
#include "mesh_rays_workload.hpp"
#include "random_scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

using namespace gpurt;

namespace {

constexpr double k_rel_tol = 1e-4;
constexpr double k_max_disagree = 1e-4;  // 99.99 % agreement
constexpr std::size_t k_random_rays = 1000000;
constexpr std::size_t k_max_judged = 2000;  // per ray kind; beyond this the fraction test fails anyway

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

unsigned thread_count() { return std::max(1u, std::thread::hardware_concurrency()); }

/// Runs fn(first, last) over [0, n) in chunks on every core.
template <class Fn>
void parallel_for(std::size_t n, Fn&& fn) {
    std::atomic<std::size_t> next{0};
    const std::size_t chunk = 4096;
    std::vector<std::thread> pool;
    for (unsigned k = 0; k < thread_count(); ++k) {
        pool.emplace_back([&] {
            for (;;) {
                const std::size_t first = next.fetch_add(chunk);
                if (first >= n) return;
                fn(first, std::min(n, first + chunk));
            }
        });
    }
    for (std::thread& t : pool) t.join();
}

RTCDevice mesh_device() {
    static RTCDevice device = test::new_embree_device(nullptr);
    return device;
}

/// The triangles in one Embree triangle geometry (watertight: RTC_SCENE_FLAG_ROBUST),
/// primitive i = triangle i.
test::EmbreeScene embree_mesh(const std::vector<Triangle>& tris) {
    test::EmbreeScene e(mesh_device(), RTC_SCENE_FLAG_ROBUST, RTC_BUILD_QUALITY_MEDIUM);
    e.attach_triangles(tris);
    e.commit();
    return e;
}

// ---- double-precision judge -----------------------------------------------------------

/// Ray against triangle in double (Möller–Trumbore): writes the exact t (−1 for a miss) and
/// returns how near the ray is to changing its answer: the smallest barycentric coordinate
/// of the plane hit, as a magnitude (0 on an edge).
double triangle_margin(const Triangle& tri, const Ray& r, double& t_exact) {
    const double o[3] = {r.origin.x, r.origin.y, r.origin.z}, d[3] = {r.dir.x, r.dir.y, r.dir.z};
    const double a[3] = {tri.a.x, tri.a.y, tri.a.z}, b[3] = {tri.b.x, tri.b.y, tri.b.z},
                 c[3] = {tri.c.x, tri.c.y, tri.c.z};
    t_exact = -1.0;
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
    if (u >= 0 && v >= 0 && u + v <= 1 && t > r.t_min && t < r.t_max) t_exact = t;
    return std::min({std::fabs(u), std::fabs(v), std::fabs(1.0 - u - v)});
}

/// Exact nearest triangle (brute force, double), or a miss.
Hit exact_closest(const std::vector<Triangle>& tris, const Ray& r, double& t_best) {
    t_best = std::numeric_limits<double>::infinity();
    Hit best = no_hit(r.t_max);
    for (std::size_t i = 0; i < tris.size(); ++i) {
        double t;
        triangle_margin(tris[i], r, t);
        if (t > 0.0 && t < t_best) {
            t_best = t;
            best = Hit{static_cast<float>(t), static_cast<std::uint32_t>(i)};
        }
    }
    return best;
}

struct Tally {
    std::uint64_t rays = 0, both_miss = 0, same_hit = 0, ties = 0;
    std::uint64_t hit_miss = 0;     ///< one hits, the other misses
    std::uint64_t t_differs = 0;    ///< both hit, t not within 1e-4 relative
    std::uint64_t unexplained = 0;  ///< disagreements the judge does not explain
    std::uint64_t unjudged = 0;     ///< disagreements past k_max_judged
    std::uint64_t gpurt_hits = 0;
    std::uint64_t any_hit_rays = 0, any_hit_disagree = 0;  ///< occluded(): gpurt vs Embree
    std::uint64_t any_hit_inconsistent = 0;                ///< gpurt occluded() != closest_hit().found()
    double max_rel_t = 0.0;

    void add(const Tally& o) {
        rays += o.rays;
        both_miss += o.both_miss;
        same_hit += o.same_hit;
        ties += o.ties;
        hit_miss += o.hit_miss;
        t_differs += o.t_differs;
        unexplained += o.unexplained;
        unjudged += o.unjudged;
        gpurt_hits += o.gpurt_hits;
        any_hit_rays += o.any_hit_rays;
        any_hit_disagree += o.any_hit_disagree;
        any_hit_inconsistent += o.any_hit_inconsistent;
        max_rel_t = std::max(max_rel_t, o.max_rel_t);
    }
    std::uint64_t both_hit() const { return same_hit + ties + t_differs; }
};

bool t_close(double a, double b) { return std::fabs(a - b) <= k_rel_tol * std::max(std::fabs(a), std::fabs(b)); }

struct Judged {
    std::mutex mutex;
    std::size_t count = 0;
    int printed = 0;
};

/// Compares one ray (closest hit; and any-hit when `any_hit`), adding to `t`. Writes gpurt's
/// hit to `*gpurt_hit` when not null.
void compare_ray(const std::vector<Triangle>& tris, const SceneView& v, const test::EmbreeScene& e, const Ray& r,
                 bool any_hit, const char* kind, Judged& judged, Tally& t, Hit* gpurt_hit) {
    ++t.rays;
    const Hit g = closest_hit(v, r);
    const Hit h = e.closest(r);
    if (gpurt_hit) *gpurt_hit = g;
    if (g.found()) ++t.gpurt_hits;
    if (any_hit) {
        ++t.any_hit_rays;
        const bool go = occluded(v, r);
        if (go != e.occluded(r)) ++t.any_hit_disagree;
        if (go != g.found()) ++t.any_hit_inconsistent;
    }
    if (!g.found() && !h.found()) {
        ++t.both_miss;
        return;
    }
    if (g.found() && h.found() && t_close(g.t, h.t)) {
        if (g.prim == h.prim) {
            ++t.same_hit;
            t.max_rel_t = std::max(t.max_rel_t, std::fabs(double(g.t) - h.t) / std::max(g.t, h.t));
        } else {
            ++t.ties;
        }
        return;
    }
    if (g.found() != h.found()) {
        ++t.hit_miss;
    } else {
        ++t.t_differs;
    }
    {
        std::lock_guard<std::mutex> lock(judged.mutex);
        if (judged.count >= k_max_judged) {
            ++t.unjudged;
            return;
        }
        ++judged.count;
    }
    double margin = 1.0, tg = -1.0, th = -1.0, tx = -1.0;
    if (g.found()) margin = std::min(margin, triangle_margin(tris[g.prim], r, tg));
    if (h.found()) margin = std::min(margin, triangle_margin(tris[h.prim], r, th));
    const Hit x = exact_closest(tris, r, tx);
    const bool gpurt_exact =
        (!x.found() && !g.found()) || (x.found() && g.found() && (x.prim == g.prim || t_close(g.t, tx)) &&
                                       std::fabs(g.t - tx) <= k_rel_tol * tx + 1e-6);
    const bool knife_edge = margin < 1e-4;
    if (!gpurt_exact && !knife_edge) ++t.unexplained;
    std::lock_guard<std::mutex> lock(judged.mutex);
    if (judged.printed++ < 5) {
        std::printf(
            "[ oracle ] %s disagreement (%s): o=(%.9g,%.9g,%.9g) d=(%.9g,%.9g,%.9g): gpurt %s tri %u t %.9g, "
            "embree %s tri %u t %.9g; exact %s tri %u t %.9g; margin %.3g\n",
            kind, gpurt_exact ? "gpurt matches double precision" : (knife_edge ? "knife edge" : "UNEXPLAINED"),
            r.origin.x, r.origin.y, r.origin.z, r.dir.x, r.dir.y, r.dir.z, g.found() ? "hit" : "miss",
            g.found() ? g.prim : 0u, g.t, h.found() ? "hit" : "miss", h.found() ? h.prim : 0u, h.t,
            x.found() ? "hit" : "miss", x.found() ? x.prim : 0u, tx, margin);
    }
}

/// Traces `rays` with both on every core; gpurt's hits go to `*hits` when not null.
Tally compare_rays(const std::vector<Triangle>& tris, const SceneView& v, const test::EmbreeScene& e,
                   const std::vector<Ray>& rays, bool any_hit, const char* kind, std::vector<Hit>* hits) {
    if (hits) hits->assign(rays.size(), no_hit(0.0f));
    Tally total;
    std::mutex total_mutex;
    Judged judged;
    parallel_for(rays.size(), [&](std::size_t first, std::size_t last) {
        Tally t;
        for (std::size_t i = first; i < last; ++i)
            compare_ray(tris, v, e, rays[i], any_hit, kind, judged, t, hits ? &(*hits)[i] : nullptr);
        std::lock_guard<std::mutex> lock(total_mutex);
        total.add(t);
    });
    return total;
}

/// The incoherent rays: a third from the bounding sphere towards a random point of the box,
/// a third from on or just outside the bounding sphere in a uniformly random direction, a
/// third from a random point of the box in a random direction.
std::vector<Ray> random_rays(const bench::MeshRaysSetup& s, std::size_t n, std::uint64_t seed) {
    std::vector<Ray> rays(n);
    const Vec3 c = s.box.center();
    parallel_for(n, [&](std::size_t first, std::size_t last) {
        for (std::size_t i = first; i < last; ++i) {
            test::Rng rng(seed * 0x100000000ull + i);
            const Vec3 on_sphere = c + s.radius * rng.unit_vector();
            const Vec3 in_box =
                s.box.lo +
                Vec3(rng.uniform(0.0f, 1.0f), rng.uniform(0.0f, 1.0f), rng.uniform(0.0f, 1.0f)) * s.box.extent();
            Vec3 o, d;
            switch (i % 3) {
                case 0:
                    o = on_sphere;
                    d = glm::normalize(in_box - o);
                    break;
                case 1:
                    o = c + rng.uniform(1.0f, 1.1f) * (on_sphere - c);
                    d = rng.unit_vector();
                    break;
                default:
                    o = in_box;
                    d = rng.unit_vector();
                    break;
            }
            rays[i] = Ray{o, 0.0f, d, infinity_f()};
        }
    });
    return rays;
}

void print(const char* mesh, const char* kind, const Tally& t) {
    std::printf(
        "[ oracle ] %s %s: %llu rays, %llu gpurt hits: %llu both miss, %llu same triangle (max rel dt %.2e), "
        "%llu ties; %llu hit/miss disagree, %llu t differs, %llu unexplained, %llu unjudged",
        mesh, kind, (unsigned long long)t.rays, (unsigned long long)t.gpurt_hits, (unsigned long long)t.both_miss,
        (unsigned long long)t.same_hit, t.max_rel_t, (unsigned long long)t.ties, (unsigned long long)t.hit_miss,
        (unsigned long long)t.t_differs, (unsigned long long)t.unexplained, (unsigned long long)t.unjudged);
    if (t.any_hit_rays)
        std::printf("; any-hit: %llu rays, %llu disagree, %llu gpurt occluded != closest",
                    (unsigned long long)t.any_hit_rays, (unsigned long long)t.any_hit_disagree,
                    (unsigned long long)t.any_hit_inconsistent);
    std::printf("\n");
    std::fflush(stdout);
}

void expect_agreement(const char* kind, const Tally& t) {
    SCOPED_TRACE(kind);
    ASSERT_GT(t.rays, 0u);
    EXPECT_LE(double(t.hit_miss), k_max_disagree * double(t.rays)) << "hit-or-miss agreement below 99.99 %";
    EXPECT_LE(double(t.t_differs), k_max_disagree * double(t.both_hit()))
        << "more than 0.01 % of the rays both hit are hit at different t";
    EXPECT_EQ(t.unexplained, 0u) << "gpurt wrong by the double-precision judge, and not a knife edge";
    EXPECT_EQ(t.unjudged, 0u);
    EXPECT_LE(double(t.any_hit_disagree), k_max_disagree * double(t.any_hit_rays)) << "any-hit agreement below 99.99 %";
    EXPECT_EQ(t.any_hit_inconsistent, 0u) << "gpurt's occluded() and closest_hit() disagree";
}

std::string mesh_path(const char* name) { return std::string(GPURT_MESH_DIR) + "/" + name; }

/// The whole comparison on one mesh.
/// `wide`: the host's 8-wide BVH (cpu/wide_bvh.hpp) traces; else the binary one.
void oracle_at_scale(const char* file_name, std::size_t expect_triangles, std::uint64_t seed, bool wide) {
    const std::string file = mesh_path(file_name);
    if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent";
    ASSERT_NE(mesh_device(), nullptr);

    auto t0 = std::chrono::steady_clock::now();
    Scene s;
    s.triangles = load_obj(file);  // zero-area faces dropped: Embree gets this same list
    s.materials.push_back(Material{1, 0, 0, 1, 0});
    ASSERT_EQ(s.triangles.size(), expect_triangles);
    const double t_load = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    BvhBuildOptions bopt;
    bopt.host_wide = wide;
    build_scene_bvh(s, bopt);
    const double t_bvh = seconds_since(t0);
    const SceneView v = make_view(s);
    ASSERT_GT(v.bvh.node_count, 0u);
    ASSERT_EQ(v.bvh.host != nullptr, wide);
    t0 = std::chrono::steady_clock::now();
    const test::EmbreeScene e = embree_mesh(s.triangles);
    const double t_embree = seconds_since(t0);

    t0 = std::chrono::steady_clock::now();
    const bench::MeshRaysSetup setup = bench::mesh_rays_setup(s.triangles);
    const std::vector<Ray> primary = bench::primary_rays(setup);
    std::vector<Hit> hits;
    const Tally tp = compare_rays(s.triangles, v, e, primary, false, "primary", &hits);
    std::vector<Ray> shadow, reflection;
    bench::secondary_rays(setup, s.triangles, primary, hits, shadow, reflection);
    const Tally ts = compare_rays(s.triangles, v, e, shadow, true, "shadow", nullptr);
    const Tally tr = compare_rays(s.triangles, v, e, reflection, false, "reflection", nullptr);
    const Tally tx = compare_rays(s.triangles, v, e, random_rays(setup, k_random_rays, seed), false, "random", nullptr);
    const double t_trace = seconds_since(t0);

    print(file_name, "primary", tp);
    print(file_name, "shadow", ts);
    print(file_name, "reflection", tr);
    print(file_name, "random", tx);
    Tally all;
    for (const Tally* t : {&tp, &ts, &tr, &tx}) all.add(*t);
    print(file_name, "all", all);
    std::printf(
        "[ oracle ] %s: %zu triangles; load %.2f s, gpurt BVH build %.2f s, Embree build %.2f s, "
        "both tracing + checks %.2f s on %u threads\n",
        file_name, s.triangles.size(), t_load, t_bvh, t_embree, t_trace, thread_count());
    ::testing::Test::RecordProperty("rays", std::to_string(all.rays));
    ::testing::Test::RecordProperty("hit_miss_disagreements", std::to_string(all.hit_miss));
    ::testing::Test::RecordProperty("t_differs", std::to_string(all.t_differs));
    ::testing::Test::RecordProperty("ties", std::to_string(all.ties));

    EXPECT_GE(all.rays, 1000000u) << "issue 4 asks for at least 10^6 rays per mesh";
    EXPECT_EQ(tp.rays, std::uint64_t(setup.width) * setup.height);
    EXPECT_EQ(tx.rays, k_random_rays);
    // Each kind must exercise hits as well as misses, or agreement would prove little.
    EXPECT_GT(tp.gpurt_hits, tp.rays / 10) << "the mesh-rays camera must see the mesh";
    EXPECT_EQ(ts.rays, tp.gpurt_hits);
    EXPECT_GT(ts.gpurt_hits, ts.rays / 100) << "some shadow rays must be blocked";
    EXPECT_GT(ts.both_miss, ts.rays / 100) << "some shadow rays must reach the light";
    EXPECT_GT(tr.gpurt_hits, tr.rays / 100) << "some reflection rays must hit the mesh again";
    EXPECT_GT(tx.gpurt_hits, tx.rays / 5) << "many random rays must hit";
    EXPECT_GT(tx.both_miss, tx.rays / 5) << "many random rays must miss";
    expect_agreement("primary", tp);
    expect_agreement("shadow", ts);
    expect_agreement("reflection", tr);
    expect_agreement("random", tx);
}

}  // namespace

/// Each test runs on the binary BVH and on the host's wide BVH.
class EmbreeOracleAtScale : public ::testing::TestWithParam<bool> {};

TEST_P(EmbreeOracleAtScale, StanfordBunnyBvhMillionsOfRays) {
    oracle_at_scale("stanford-bunny.obj", 69451, 41, GetParam());
}

// load_obj drops 108 zero-area faces of the 871,414 in the file.
TEST_P(EmbreeOracleAtScale, StanfordDragonBvhMillionsOfRays) {
    oracle_at_scale("dragon_vrip.obj", 871306, 42, GetParam());
}

INSTANTIATE_TEST_SUITE_P(Traversal, EmbreeOracleAtScale, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) { return i.param ? "Wide" : "Binary"; });
