// The host's 8-wide BVH (cpu/wide_bvh.hpp, issue 16 part 3): the collapse keeps every
// primitive exactly once under boxes that contain it, and every instruction set's traversal
// answers closest_hit, occluded and transmittance as the binary traversal does.
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cpu/wide_bvh.hpp"
#include "gpurt/intersect.hpp"
#include "gpurt/io/obj.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace gpurt;

const SimdIsa k_isas[] = {SimdIsa::scalar, SimdIsa::sse, SimdIsa::avx2};

bool contains(const Aabb& outer, const Aabb& inner) {
    return outer.lo.x <= inner.lo.x && outer.lo.y <= inner.lo.y && outer.lo.z <= inner.lo.z &&
           outer.hi.x >= inner.hi.x && outer.hi.y >= inner.hi.y && outer.hi.z >= inner.hi.z;
}

Aabb lane_box(const WideNode& n, int i) {
    return Aabb{Vec3(n.box[0][i], n.box[2][i], n.box[4][i]), Vec3(n.box[1][i], n.box[3][i], n.box[5][i])};
}

Aabb prim_box(const LeafPrim& p) {
    if (p.radius > 0.0f) return Aabb{p.a - Vec3(p.radius), p.a + Vec3(p.radius)};
    Aabb b = Aabb::empty();
    b.extend(p.a);
    b.extend(p.b);
    b.extend(p.c);
    return b;
}

/// Walks the whole wide tree: each leaf slot must be met exactly once, every child box must
/// contain what lies below it, unused lanes must be empty, blocks must copy their primitives.
void check_collapse(const Bvh& bin, const WideBvh& w) {
    const BvhView v = bin.view();
    std::vector<int> seen(v.prim_count, 0);
    std::vector<int> node_seen(w.nodes.size(), 0);
    struct Item {
        std::int32_t node;
        Aabb box;  // the box the parent gave it
        int depth;
    };
    std::vector<Item> todo{{0, Aabb{Vec3(-infinity_f()), Vec3(infinity_f())}, 1}};
    int max_depth = 0;
    while (!todo.empty()) {
        const Item it = todo.back();
        todo.pop_back();
        ASSERT_GE(it.node, 0);
        ASSERT_LT(static_cast<std::size_t>(it.node), w.nodes.size());
        ++node_seen[it.node];
        max_depth = std::max(max_depth, it.depth);
        const WideNode& n = w.nodes[it.node];
        int used = 0;
        for (int i = 0; i < k_wide; ++i) {
            const Aabb b = lane_box(n, i);
            if (b.lo.x == infinity_f()) {  // unused lane: the empty box, nothing below
                EXPECT_EQ(b.hi.x, -infinity_f());
                EXPECT_EQ(n.count[i], 0u);
                continue;
            }
            ++used;
            EXPECT_TRUE(contains(it.box, b)) << "a child box leaves its parent's";
            if (n.count[i] == 0) {
                todo.push_back(Item{n.child[i], b, it.depth + 1});
                continue;
            }
            for (std::uint32_t k = 0; k < n.count[i]; ++k) {
                const std::size_t bi = static_cast<std::size_t>(n.child[i]) + k;
                ASSERT_LT(bi, w.blocks.size());
                const LeafBlock& blk = w.blocks[bi];
                EXPECT_EQ(blk.triangle_mask & blk.sphere_mask, 0u);
                for (int l = 0; l < k_block_lanes; ++l) {
                    if (!((blk.triangle_mask | blk.sphere_mask) >> l & 1u)) continue;
                    const std::uint32_t slot = blk.slot + static_cast<std::uint32_t>(l);
                    ASSERT_LT(slot, v.prim_count);
                    ++seen[slot];
                    const LeafPrim& p = v.leaf_prims[slot];
                    EXPECT_EQ(blk.prim[l], p.prim);
                    EXPECT_EQ(blk.sphere_mask >> l & 1u, p.radius > 0.0f ? 1u : 0u);
                    EXPECT_TRUE(contains(b, prim_box(p))) << "a leaf box misses one of its primitives";
                    if (p.radius == 0.0f) {
                        EXPECT_EQ(blk.v[0][l], p.a.x);
                        EXPECT_EQ(blk.v[4][l], p.b.y);
                        EXPECT_EQ(blk.v[8][l], p.c.z);
                    }
                }
            }
        }
        EXPECT_GE(used, 2) << "every wide node has at least the binary node's two children";
    }
    EXPECT_EQ(max_depth, w.depth);
    EXPECT_LE(w.depth, bin.depth + 1);
    for (std::size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i], 1) << "leaf slot " << i;
    for (std::size_t i = 0; i < node_seen.size(); ++i) ASSERT_EQ(node_seen[i], 1) << "wide node " << i;
}

/// Meshes of tests/unit/data and of ../shared/meshes (when present).
std::vector<std::string> mesh_files() {
    std::vector<std::string> out;
    for (const std::string& dir : {std::string(GPURT_SOURCE_DIR) + "/tests/unit/data", std::string(GPURT_MESH_DIR)}) {
        if (!std::filesystem::is_directory(dir)) continue;
        for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
            if (e.is_regular_file() && e.path().extension() == ".obj") out.push_back(e.path().string());
        }
    }
    std::sort(out.begin(), out.end());
    return out;
}

/// Random rays at `box`: from outside and inside, aimed into it; closest hits of wide and
/// binary must agree (the same primitive, or, for a tie between two at one t, that t),
/// and so must occluded() on the segment to half the hit (or to the hit, or unbounded).
struct Agreement {
    int rays = 0, hits = 0, closest_differ = 0, occluded_differ = 0, occluded_true = 0, transmit_differ = 0;
    int near_ties = 0;    ///< hits a few roundings apart (see compare)
    int not_own_hit = 0;  ///< wide hits that the scalar test of their primitive does not give
};

/// True when two leaf records are triangles with the same three corners, in any order.
bool same_corners(const LeafPrim& p, const LeafPrim& q) {
    if (p.radius != 0.0f || q.radius != 0.0f) return false;
    std::array<Vec3, 3> u{p.a, p.b, p.c}, v{q.a, q.b, q.c};
    const auto less = [](const Vec3& x, const Vec3& y) {
        return x.x != y.x ? x.x < y.x : x.y != y.y ? x.y < y.y : x.z < y.z;
    };
    std::sort(u.begin(), u.end(), less);
    std::sort(v.begin(), v.end(), less);
    return u == v;
}

Agreement compare(const SceneView& bin, const SceneView& wide, const Aabb& box, int count, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    Agreement a;
    std::vector<std::uint32_t> slot_of(bin.bvh.prim_count);
    for (std::uint32_t k = 0; k < bin.bvh.prim_count; ++k) slot_of[bin.bvh.leaf_prims[k].prim] = k;
    const Vec3 c = box.center();
    // A flat mesh (a quad) has a flat box: give it thickness, or every origin lies in its plane.
    const float widest = std::max(box.extent().x, std::max(box.extent().y, box.extent().z));
    const Vec3 e = max_v(box.extent(), Vec3(0.25f * widest));
    for (int i = 0; i < count; ++i) {
        const float reach = (i % 3 == 0) ? 0.4f : 1.5f;  // a third start inside the box
        const Vec3 o = c + reach * e * Vec3(u(rng), u(rng), u(rng));
        Vec3 d = c + 0.5f * e * Vec3(u(rng), u(rng), u(rng)) - o;
        if (glm::dot(d, d) == 0.0f) d = Vec3(0.0f, 0.0f, 1.0f);
        Ray r{o, 0.0f, glm::normalize(d), infinity_f()};
        if (i % 7 == 0) r.dir = glm::normalize(Vec3(0.0f, d.y, d.z == 0.0f ? 1.0f : d.z));  // a zero component
        ++a.rays;
        const Hit hb = closest_hit(bin, r), hw = closest_hit(wide, r);
        a.hits += hb.found();
        // A different primitive at the same t is a tie (a shared edge): both right. So is one a
        // few roundings nearer: next to a shared edge two triangles meet the ray at t a unit in
        // the last place apart, and which of them the walk meets first decides (the slab test
        // and the triangle test round differently); the binary walk is no more exact there.
        // The triangle test's t is exact to roundings of the coordinates, not of t: for a ray
        // that starts a hair off a surface (2.5e-5 away in keys.obj's nine coplanar copies)
        // two copies' t differ by more than 1e-5 of t, hence the term in the scene's size.
        if (hb.found() != hw.found() || std::fabs(hb.t - hw.t) > 1e-5f * hb.t + 1e-6f * widest) {
            ++a.closest_differ;
            if (a.closest_differ <= 3)
                ADD_FAILURE() << "ray " << i << ": binary prim " << hb.prim << " t " << hb.t << ", wide prim "
                              << hw.prim << " t " << hw.t;
        } else if (hb.t != hw.t) {
            // Two copies of one triangle (keys.obj's nine) tie on every ray that meets them, and
            // which copy's rounding wins depends on the order of the walk: not counted.
            const LeafPrim& pb = bin.bvh.leaf_prims[slot_of[hb.prim]];
            const LeafPrim& pw = bin.bvh.leaf_prims[slot_of[hw.prim]];
            if (!same_corners(pb, pw)) ++a.near_ties;
        }
        if (hw.found()) {  // the wide hit is that primitive's own scalar hit
            float t = -1.0f;
            const LeafPrim& lp = bin.bvh.leaf_prims[slot_of[hw.prim]];
            const bool again = intersect_leaf_prim(lp, r, make_watertight_ray(r.dir), t);
            a.not_own_hit += !(again && t == hw.t);
        }
        Ray s = r;
        // Before the hit (free), at it (the hit itself is not inside the open interval),
        // beyond it (blocked), or unbounded.
        const int seg = i % 3;
        s.t_max = hb.found() ? (seg == 0 ? 0.5f * hb.t : seg == 1 ? hb.t : 1.5f * hb.t) : infinity_f();
        const bool ob = occluded(bin, s), ow = occluded(wide, s);
        a.occluded_differ += ob != ow;
        a.occluded_true += ob;
        const float tb = transmittance(bin, s), tw = transmittance(wide, s);
        // The product of the same factors, maybe in another order: a few roundings apart.
        a.transmit_differ += std::fabs(tb - tw) > 1e-6f;
    }
    return a;
}

Aabb scene_box(const Bvh& bvh) {
    Aabb b = Aabb::empty();
    for (const LeafPrim& p : bvh.leaf_prims) b.extend(prim_box(p));
    return b;
}

}  // namespace

TEST(WideBvh, CollapseOfEveryMeshKeepsEachPrimitiveOnceUnderContainingBoxes) {
    const std::vector<std::string> files = mesh_files();
    ASSERT_FALSE(files.empty()) << "tests/unit/data has meshes";
    for (const std::string& f : files) {
        SCOPED_TRACE(f);
        std::vector<Triangle> tris;
        try {
            tris = load_obj(f);
        } catch (const std::exception&) {
            continue;  // the data folder holds broken files on purpose
        }
        if (tris.size() < 2) continue;
        Scene s;
        s.triangles = tris;
        BvhBuildOptions opt;
        opt.host_wide = false;
        build_scene_bvh(s, opt);
        const std::shared_ptr<WideBvh> w = build_wide_bvh(s.bvh.view(), SimdIsa::scalar);
        check_collapse(s.bvh, *w);
        EXPECT_LE(w->nodes.size(), s.bvh.nodes.size());
        if (s.bvh.nodes.size() > 8) {
            EXPECT_LT(w->nodes.size(), s.bvh.nodes.size() / 2);
        }
    }
}

// The subtrees below the top are collapsed on several threads, each counted and then written
// at its place: the same tree, byte for byte, whatever the thread count (1 does every part on
// the calling thread). The bunny has dozens of times k_wide_part_prims primitives, so its tree
// splits into many parts.
TEST(WideBvh, TheSameTreeOnAnyNumberOfThreads) {
    Scene s;
    s.triangles = load_obj(std::string(GPURT_SOURCE_DIR) + "/scenes/meshes/stanford-bunny.obj");
    s.spheres.push_back(Sphere{Vec3(0.0f, 0.1f, 0.0f), 0.02f, Vec3(1.0f), 0});
    ASSERT_GT(s.triangles.size(), 16u * k_wide_part_prims);
    BvhBuildOptions opt;
    opt.host_wide = false;
    build_scene_bvh(s, opt);
    const std::shared_ptr<WideBvh> one = build_wide_bvh(s.bvh.view(), SimdIsa::scalar, 1);
    check_collapse(s.bvh, *one);
    ASSERT_GT(one->nodes.size(), 1000u);
    for (int threads : {2, 3, 7, 16, 0}) {
        SCOPED_TRACE(threads);
        const std::shared_ptr<WideBvh> w = build_wide_bvh(s.bvh.view(), SimdIsa::scalar, threads);
        EXPECT_EQ(w->depth, one->depth);
        ASSERT_EQ(w->nodes.size(), one->nodes.size());
        ASSERT_EQ(w->blocks.size(), one->blocks.size());
        EXPECT_EQ(std::memcmp(w->nodes.data(), one->nodes.data(), one->nodes.size() * sizeof(WideNode)), 0);
        EXPECT_EQ(std::memcmp(w->blocks.data(), one->blocks.data(), one->blocks.size() * sizeof(LeafBlock)), 0);
    }
}

TEST(WideBvh, WideClosestHitEqualsTheBinaryOneOnRandomRaysForEveryMeshAndIsa) {
    const std::vector<std::string> files = mesh_files();
    ASSERT_FALSE(files.empty());
    int meshes = 0;
    for (const std::string& f : files) {
        SCOPED_TRACE(f);
        Scene s;
        try {
            s.triangles = load_obj(f);
        } catch (const std::exception&) { continue; }
        if (s.triangles.empty()) continue;
        ++meshes;
        s.materials.push_back(Material{1, 0, 0, 1, 0});
        BvhBuildOptions opt;
        opt.host_wide = false;
        build_scene_bvh(s, opt);
        const SceneView bin = make_view(s);
        const Aabb box = scene_box(s.bvh);
        for (const SimdIsa isa : k_isas) {
            if (!simd_isa_supported(isa)) continue;
            SCOPED_TRACE(simd_isa_name(isa));
            const std::shared_ptr<WideBvh> w = build_wide_bvh(s.bvh.view(), isa);
            SceneView wide = bin;
            wide.bvh.host = w.get();
            const int n = s.triangles.size() > 200000 ? 5000 : 20000;
            const Agreement a = compare(bin, wide, box, n, 17u + static_cast<std::uint32_t>(meshes));
            EXPECT_EQ(a.rays, n);
            EXPECT_GT(a.hits, 0);
            EXPECT_EQ(a.closest_differ, 0);
            EXPECT_EQ(a.occluded_differ, 0);
            EXPECT_EQ(a.not_own_hit, 0);
            EXPECT_LE(a.near_ties * 1000, a.rays);
            EXPECT_EQ(a.transmit_differ, 0);
        }
    }
    EXPECT_GT(meshes, 0);
}

TEST(WideBvh, SpheresTrianglesAndGlassAgreeWithTheBinaryTraversalOnEveryIsa) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-5.0f, 5.0f), r01(0.0f, 1.0f);
    Scene s;
    s.materials.push_back(Material{1, 0, 0, 1, 0});     // opaque
    s.materials.push_back(Material{1, 0, 0, 1, 0.7f});  // glass-like: transparency 0.7
    for (int i = 0; i < 300; ++i) {
        s.spheres.push_back(Sphere{Vec3(u(rng), u(rng), u(rng)), 0.05f + 0.3f * r01(rng), Vec3(1.0f),
                                   static_cast<std::uint32_t>(i % 3 == 0 ? 0 : 1)});
    }
    for (int i = 0; i < 2000; ++i) {
        const Vec3 c(u(rng), u(rng), u(rng));
        Triangle t{};
        t.a = c;
        t.b = c + 0.5f * Vec3(r01(rng), r01(rng), r01(rng));
        t.c = c + 0.5f * Vec3(r01(rng), -r01(rng), r01(rng));
        t.material = i % 4 == 0 ? 0u : 1u;
        s.triangles.push_back(t);
    }
    ASSERT_EQ(s.materials[1].transparency, 0.7f);
    BvhBuildOptions opt;
    opt.host_wide = false;
    build_scene_bvh(s, opt);
    const SceneView bin = make_view(s);
    ASSERT_EQ(bin.bvh.host, nullptr);
    for (const SimdIsa isa : k_isas) {
        if (!simd_isa_supported(isa)) continue;
        SCOPED_TRACE(simd_isa_name(isa));
        const std::shared_ptr<WideBvh> w = build_wide_bvh(s.bvh.view(), isa);
        check_collapse(s.bvh, *w);
        SceneView wide = bin;
        wide.bvh.host = w.get();
        const Agreement a = compare(bin, wide, scene_box(s.bvh), 30000, 5u);
        EXPECT_GT(a.hits, a.rays / 4);
        EXPECT_GT(a.occluded_true, a.rays / 10);
        EXPECT_LT(a.occluded_true, a.rays);
        EXPECT_EQ(a.closest_differ, 0);
        EXPECT_EQ(a.occluded_differ, 0);
        EXPECT_EQ(a.not_own_hit, 0);
        EXPECT_LE(a.near_ties * 1000, a.rays);
        EXPECT_EQ(a.transmit_differ, 0);
    }
}

TEST(WideBvh, BuildSceneBvhAttachesTheWideTreeUnlessAskedNot) {
    Scene s;
    s.materials.push_back(Material{1, 0, 0, 1, 0});
    s.spheres.push_back(Sphere{Vec3(0.0f), 1.0f, Vec3(1.0f), 0});
    build_scene_bvh(s);
    ASSERT_NE(make_view(s).bvh.host, nullptr);
    const Ray r{Vec3(0.0f, 0.0f, 5.0f), 0.0f, Vec3(0.0f, 0.0f, -1.0f), infinity_f()};
    const Hit h = closest_hit(make_view(s), r);
    EXPECT_EQ(h.prim, 0u);
    EXPECT_FLOAT_EQ(h.t, 4.0f);
    BvhBuildOptions opt;
    opt.host_wide = false;
    build_scene_bvh(s, opt);
    EXPECT_EQ(make_view(s).bvh.host, nullptr);
    EXPECT_EQ(closest_hit(make_view(s), r).t, h.t);
}
