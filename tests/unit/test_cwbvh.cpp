// The compressed wide BVH (cwbvh.hpp, cpu/cwbvh_builder.hpp): every primitive in one leaf,
// every decoded box holding what lies below it, and the same hits as the binary tree it was
// made from, on random scenes, flat ones and the bunny.
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cpu/cwbvh_builder.hpp"
#include "gpurt/cpu/ploc_builder.hpp"
#include "gpurt/intersect.hpp"
#include "gpurt/io/obj.hpp"
#include "random_prims.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace {

using gpurt::Aabb;
using gpurt::Sphere;
using gpurt::Triangle;
using gpurt::Vec3;

using gpurt::testing::Prims;

Prims random_prims(std::size_t spheres, std::size_t triangles, unsigned seed, bool flat = false) {
    gpurt::testing::RandomPrimsOptions opt;
    opt.copy_every = 0;  // no copies: every triangle its own
    opt.flat = flat;
    return gpurt::testing::random_prims(spheres, triangles, seed, opt);
}

bool holds(const Aabb& outer, const Aabb& b) {
    return b.lo.x >= outer.lo.x && b.lo.y >= outer.lo.y && b.lo.z >= outer.lo.z && b.hi.x <= outer.hi.x &&
           b.hi.y <= outer.hi.y && b.hi.z <= outer.hi.z;
}

Aabb decoded_box(const gpurt::CwbvhNode& n, int s) {
    const float sx = gpurt::cwbvh_scale(n.e[0]), sy = gpurt::cwbvh_scale(n.e[1]), sz = gpurt::cwbvh_scale(n.e[2]);
    return Aabb{Vec3(gpurt::cwbvh_decode(n.p.x, n.qlo_x[s], sx), gpurt::cwbvh_decode(n.p.y, n.qlo_y[s], sy),
                     gpurt::cwbvh_decode(n.p.z, n.qlo_z[s], sz)),
                Vec3(gpurt::cwbvh_decode(n.p.x, n.qhi_x[s], sx), gpurt::cwbvh_decode(n.p.y, n.qhi_y[s], sy),
                     gpurt::cwbvh_decode(n.p.z, n.qhi_z[s], sz))};
}

/// Every node reached once, every leaf primitive once, and inside every decoded box above it.
void check_wide(const gpurt::Cwbvh& w, const gpurt::SceneView& scene) {
    const std::uint32_t n = scene.sphere_count + scene.triangle_count;
    ASSERT_EQ(w.prims.size(), n);
    std::vector<int> node_seen(w.nodes.size(), 0), prim_seen(n, 0);
    struct Entry {
        std::uint32_t node;
        Aabb box;  // the overlap of the decoded boxes above: every primitive below must lie in it
        int depth;
    };
    const float inf = gpurt::infinity_f();
    std::vector<Entry> stack{{0u, Aabb{Vec3(-inf), Vec3(inf)}, 1}};
    int depth = 0;
    while (!stack.empty()) {
        const Entry e = stack.back();
        stack.pop_back();
        ASSERT_LT(e.node, w.nodes.size());
        ++node_seen[e.node];
        depth = std::max(depth, e.depth);
        const gpurt::CwbvhNode& nd = w.nodes[e.node];
        int inner = 0;
        for (int s = 0; s < 8; ++s) {
            if (nd.meta[s] == 0) {
                EXPECT_EQ(nd.imask & (1u << s), 0u);
                continue;
            }
            // What the traversal has let through to here: every box on the way (their overlap).
            const Aabb b{gpurt::max_v(e.box.lo, decoded_box(nd, s).lo), gpurt::min_v(e.box.hi, decoded_box(nd, s).hi)};
            if (nd.imask & (1u << s)) {
                stack.push_back(Entry{nd.child_base + static_cast<std::uint32_t>(inner++), b, e.depth + 1});
                continue;
            }
            const std::uint32_t bits = nd.meta[s] >> 5, offset = nd.meta[s] & 31u;
            ASSERT_TRUE(bits == 1 || bits == 3 || bits == 7) << "unary count";
            for (std::uint32_t j = 0; j < static_cast<std::uint32_t>(__builtin_popcount(bits)); ++j) {
                const std::uint32_t i = nd.prim_base + offset + j;
                ASSERT_LT(i, w.prims.size());
                const gpurt::LeafPrim& lp = w.prims[i];
                ASSERT_LT(lp.prim, n);
                ++prim_seen[lp.prim];
                EXPECT_TRUE(holds(b, gpurt::sphere_triangle_box(scene, lp.prim)))
                    << "a box on the way misses primitive " << lp.prim;
            }
        }
    }
    for (std::size_t k = 0; k < node_seen.size(); ++k) EXPECT_EQ(node_seen[k], 1) << "node " << k;
    for (std::uint32_t p = 0; p < n; ++p) EXPECT_EQ(prim_seen[p], 1) << "primitive " << p;
    EXPECT_EQ(w.depth, depth);
}

/// Closest hits and occlusion through the wide tree against the binary one it came from.
void expect_same_hits(const gpurt::Cwbvh& w, const gpurt::Bvh& binary, const gpurt::SceneView& scene, unsigned seed,
                      int rays, int min_hits) {
    gpurt::SceneView bv = scene;
    bv.bvh = binary.view();
    bv.bvh.host = nullptr;
    int hits = 0;
    const std::vector<gpurt::Ray> ray_set = gpurt::testing::random_rays(static_cast<std::size_t>(rays), seed);
    for (std::size_t i = 0; i < ray_set.size(); ++i) {
        const gpurt::Ray& ray = ray_set[i];
        const gpurt::Hit a = gpurt::closest_hit_cwbvh(w.view(), ray), b = gpurt::closest_hit(bv, ray);
        ASSERT_EQ(a.found(), b.found()) << "ray " << i;
        if (a.found()) {
            ASSERT_EQ(a.t, b.t) << "ray " << i;
            ++hits;
        }
        ASSERT_EQ(gpurt::occluded_cwbvh(w.view(), ray), gpurt::occluded(bv, ray)) << "ray " << i;
    }
    EXPECT_GT(hits, min_hits);
}

gpurt::Bvh binary_tree(const Prims& p, int max_leaf = 8) {
    gpurt::BvhBuildOptions opt;
    opt.host_wide = false;
    opt.max_leaf_size = max_leaf;
    return gpurt::build_bvh(p.view(), opt);
}

}  // namespace

TEST(Cwbvh, FromTheHostTreeItHoldsEveryPrimitiveAndHitsAsTheBinaryTree) {
    const Prims p = random_prims(300, 2700, 41);
    for (int leaf : {1, 3, 8}) {
        SCOPED_TRACE(leaf);
        const gpurt::Bvh b = binary_tree(p, leaf);
        const gpurt::Cwbvh w = gpurt::build_cwbvh(b);
        check_wide(w, p.view());
        expect_same_hits(w, b, p.view(), 5, 4000, 400);
        EXPECT_LE(w.depth, b.depth);
    }
}

TEST(Cwbvh, FromThePlocTree) {
    const Prims p = random_prims(100, 1900, 42);
    const gpurt::Bvh b = gpurt::build_bvh_ploc(p.view());
    const gpurt::Cwbvh w = gpurt::build_cwbvh(b);
    check_wide(w, p.view());
    expect_same_hits(w, b, p.view(), 6, 3000, 200);
}

TEST(Cwbvh, FlatSceneAndTinyTrees) {
    // Every triangle in the plane z = 0.5: a zero extent on one axis.
    const Prims flat = random_prims(0, 1500, 43, true);
    const gpurt::Bvh bf = binary_tree(flat);
    const gpurt::Cwbvh wf = gpurt::build_cwbvh(bf);
    check_wide(wf, flat.view());
    expect_same_hits(wf, bf, flat.view(), 7, 3000, 100);
    for (std::size_t count : {1u, 2u, 5u, 9u}) {
        SCOPED_TRACE(count);
        const Prims p = random_prims(count / 2, count - count / 2, 44 + static_cast<unsigned>(count));
        const gpurt::Bvh b = binary_tree(p);
        const gpurt::Cwbvh w = gpurt::build_cwbvh(b);
        check_wide(w, p.view());
        // One wide node holds the whole tree exactly when the binary leaves need at most 8
        // slots (a slot per three primitives of a leaf): opening inner nodes only adds slots.
        std::size_t slots = 0;
        for (const gpurt::BvhNode& n : b.nodes) {
            if (n.count0 > 0) slots += (n.count0 + 2) / 3;
            if (n.count1 > 0 && !gpurt::bvh_leaf_twice(n)) slots += (n.count1 + 2) / 3;
        }
        EXPECT_EQ(w.nodes.size() == 1, slots <= 8) << slots << " slots, " << w.nodes.size() << " wide nodes";
        expect_same_hits(w, b, p.view(), 8, 2000, 0);
    }
    EXPECT_TRUE(gpurt::build_cwbvh(gpurt::Bvh{}).nodes.empty());
}

TEST(Cwbvh, TheBunnyInFewerBytesWithTheSameHits) {
    Prims p;
    p.triangles = gpurt::load_obj(std::string(GPURT_SOURCE_DIR) + "/scenes/meshes/stanford-bunny.obj");
    // The bunny in the unit cube, where the random rays of expect_same_hits go.
    Aabb box = Aabb::empty();
    for (const Triangle& t : p.triangles) box.extend(t.a), box.extend(t.b), box.extend(t.c);
    const Vec3 ext = box.extent();
    const float s = 1.0f / std::max(ext.x, std::max(ext.y, ext.z));
    for (Triangle& t : p.triangles) t.a = (t.a - box.lo) * s, t.b = (t.b - box.lo) * s, t.c = (t.c - box.lo) * s;
    const gpurt::Bvh b = binary_tree(p);
    const gpurt::Cwbvh w = gpurt::build_cwbvh(b);
    check_wide(w, p.view());
    expect_same_hits(w, b, p.view(), 9, 4000, 500);
    const double wide_bytes = w.nodes.size() * sizeof(gpurt::CwbvhNode),
                 binary_bytes = b.nodes.size() * sizeof(gpurt::BvhNode);
    std::printf("bunny: binary %zu nodes (%.2f MB, depth %d), wide %zu nodes (%.2f MB, depth %d): %.2f of the bytes\n",
                b.nodes.size(), binary_bytes / 1e6, b.depth, w.nodes.size(), wide_bytes / 1e6, w.depth,
                wide_bytes / binary_bytes);
    EXPECT_LT(wide_bytes, 0.6 * binary_bytes);  // issue 16: node memory at most 60 % of the binary tree's
}
