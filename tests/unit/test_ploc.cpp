// The PLOC builder's host reference (cpu/ploc_builder.hpp, the steps of ploc.hpp): the tree
// structure the traversal relies on, the same hits as brute force, an SAH cost near the
// binned-SAH builder's, and the edge cases. tests/gpu/test_gpu_bvh_build.cu checks that the
// GPU builder makes this very tree.
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cpu/ploc_builder.hpp"
#include "gpurt/ploc_treelet.hpp"
#include "gpurt/intersect.hpp"
#include "gpurt/io/obj.hpp"
#include "random_prims.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace {

using gpurt::Sphere;
using gpurt::Triangle;
using gpurt::Vec3;

using gpurt::testing::Prims;
using gpurt::testing::random_prims;

bool inside(const gpurt::Aabb& outer, const gpurt::Aabb& b) {
    return b.lo.x >= outer.lo.x && b.lo.y >= outer.lo.y && b.lo.z >= outer.lo.z && b.hi.x <= outer.hi.x &&
           b.hi.y <= outer.hi.y && b.hi.z <= outer.hi.z;
}

/// Every node reached once from the root, every primitive in exactly one leaf, leaf boxes
/// holding their primitive, inner boxes holding their children's, leaf records matching the
/// scene, and the depth the tree reports.
void check_tree(const gpurt::Bvh& bvh, const gpurt::SceneView& scene, std::uint32_t max_leaf = 8) {
    const std::uint32_t n = gpurt::ploc_prim_count(scene);
    ASSERT_EQ(bvh.prim_order.size(), n);
    ASSERT_EQ(bvh.leaf_prims.size(), n);
    std::size_t leaves = 0;
    if (n == 0) return;
    std::vector<int> node_seen(bvh.nodes.size(), 0), slot_seen(n, 0), prim_seen(n, 0);
    struct Entry {
        std::int32_t node;
        int depth;
    };
    std::vector<Entry> stack{{0, 1}};
    int depth = 0;
    while (!stack.empty()) {
        const Entry e = stack.back();
        stack.pop_back();
        ASSERT_GE(e.node, 0);
        ASSERT_LT(static_cast<std::size_t>(e.node), bvh.nodes.size());
        ++node_seen[static_cast<std::size_t>(e.node)];
        depth = std::max(depth, e.depth);
        const gpurt::BvhNode& nd = bvh.nodes[static_cast<std::size_t>(e.node)];
        const gpurt::Aabb box[2] = {{nd.lo0, nd.hi0}, {nd.lo1, nd.hi1}};
        const std::int32_t index[2] = {nd.index0, nd.index1};
        const std::uint32_t count[2] = {nd.count0, nd.count1};
        for (int c = 0; c < 2; ++c) {
            if (count[c] == 0) {
                const gpurt::BvhNode& ch = bvh.nodes[static_cast<std::size_t>(index[c])];
                EXPECT_TRUE(inside(box[c], {ch.lo0, ch.hi0}) && inside(box[c], {ch.lo1, ch.hi1}))
                    << "node " << index[c] << " sticks out of its parent's box";
                stack.push_back(Entry{index[c], e.depth + 1});
                continue;
            }
            ASSERT_LE(count[c], max_leaf);
            const auto first = static_cast<std::uint32_t>(index[c]);
            ASSERT_LE(first + count[c], n);
            leaves += 1;
            for (std::uint32_t slot = first; slot < first + count[c]; ++slot) {
                if (n > 1) ++slot_seen[slot];
                const std::uint32_t p = bvh.prim_order[slot];
                ASSERT_LT(p, n);
                EXPECT_TRUE(inside(box[c], gpurt::sphere_triangle_box(scene, p))) << "leaf box misses primitive " << p;
                const gpurt::LeafPrim want = gpurt::sphere_triangle_leaf(scene, p);
                EXPECT_EQ(std::memcmp(&want, &bvh.leaf_prims[slot], sizeof want), 0) << "leaf record of slot " << slot;
            }
        }
    }
    for (std::size_t k = 0; k < node_seen.size(); ++k) EXPECT_EQ(node_seen[k], 1) << "node " << k;
    if (n > 1) {
        for (std::uint32_t s = 0; s < n; ++s) EXPECT_EQ(slot_seen[s], 1) << "leaf slot " << s;
    }
    for (std::uint32_t s = 0; s < n; ++s) ++prim_seen[bvh.prim_order[s]];
    for (std::uint32_t p = 0; p < n; ++p) EXPECT_EQ(prim_seen[p], 1) << "primitive " << p;
    EXPECT_EQ(bvh.depth, depth);
    if (n > 1) {
        EXPECT_EQ(leaves, bvh.nodes.size() + 1);  // a binary tree: one leaf more than nodes
    }
}

/// Random rays through the cube: closest hit and occlusion through `bvh` against brute force.
void expect_brute_force_hits(const gpurt::Bvh& bvh, const gpurt::SceneView& scene, unsigned seed, int min_hits) {
    gpurt::SceneView with = scene, without = scene;
    with.bvh = bvh.view();
    with.bvh.host = nullptr;  // the binary traversal, as the GPU runs it
    without.bvh = gpurt::BvhView{};
    int hits = 0;
    const std::vector<gpurt::Ray> rays = gpurt::testing::random_rays(3000, seed);
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const gpurt::Ray& ray = rays[i];
        const gpurt::Hit a = gpurt::closest_hit(with, ray), b = gpurt::closest_hit(without, ray);
        ASSERT_EQ(a.prim, b.prim) << "ray " << i;
        if (a.found()) {
            EXPECT_EQ(a.t, b.t) << "ray " << i;
            ++hits;
        }
        ASSERT_EQ(gpurt::occluded(with, ray), gpurt::occluded(without, ray)) << "ray " << i;
    }
    EXPECT_GT(hits, min_hits);  // the rays do meet the primitives
}

}  // namespace

TEST(Ploc, TreeOfSpheresAndTrianglesIsCompleteAndHitsAsBruteForce) {
    const Prims p = random_prims(300, 2700, 5);
    const gpurt::Bvh bvh = gpurt::build_bvh_ploc(p.view());
    check_tree(bvh, p.view());
    expect_brute_force_hits(bvh, p.view(), 9, 300);
}

TEST(Ploc, EveryRadiusMakesAValidTree) {
    const Prims p = random_prims(50, 950, 11);
    for (int radius : {1, 2, 7, 64}) {
        gpurt::PlocOptions opt;
        opt.radius = radius;
        const gpurt::Bvh bvh = gpurt::build_bvh_ploc(p.view(), opt);
        SCOPED_TRACE(radius);
        check_tree(bvh, p.view());
        expect_brute_force_hits(bvh, p.view(), 3, 150);
    }
}

TEST(Ploc, OneTwoAndIdenticalPrimitives) {
    Prims one = random_prims(1, 0, 1);
    gpurt::Bvh b1 = gpurt::build_bvh_ploc(one.view());
    check_tree(b1, one.view());
    EXPECT_EQ(b1.nodes[0].count0, 1u);
    EXPECT_EQ(b1.nodes[0].count1, 1u);  // the same leaf twice, as cpu/bvh_builder.hpp makes it
    Prims two = random_prims(0, 2, 2);
    check_tree(gpurt::build_bvh_ploc(two.view()), two.view());
    // 500 copies of one triangle: one Morton code, one box, every distance equal.
    Prims same = random_prims(0, 1, 3);
    same.triangles.resize(500, same.triangles[0]);
    gpurt::PlocOptions single;
    single.max_leaf_size = 1;
    const gpurt::Bvh bs = gpurt::build_bvh_ploc(same.view(), single);
    check_tree(bs, same.view(), 1);
    EXPECT_EQ(bs.depth, 9);  // ties pair up neighbours: a balanced tree (2^9 >= 500), not a list
    // Collapsed into leaves of 8 (a leaf of equal boxes always costs less than its node):
    // 63 leaves under a balanced tree of depth 6.
    const gpurt::Bvh b8 = gpurt::build_bvh_ploc(same.view());
    check_tree(b8, same.view(), 8);
    EXPECT_EQ(b8.depth, 6);
    EXPECT_EQ(b8.nodes.size(), 62u);
    Prims none;
    EXPECT_TRUE(gpurt::build_bvh_ploc(none.view()).nodes.empty());
}

TEST(Ploc, RefusesShapesAndOptionsOutOfRange) {
    Prims p = random_prims(0, 10, 4);
    gpurt::PlocOptions opt;
    opt.radius = 0;
    EXPECT_THROW(gpurt::build_bvh_ploc(p.view(), opt), gpurt::UsageError);
    opt.radius = 257;
    EXPECT_THROW(gpurt::build_bvh_ploc(p.view(), opt), gpurt::UsageError);
    opt = gpurt::PlocOptions{};
    for (int leaf : {0, 65}) {
        opt.max_leaf_size = leaf;
        EXPECT_THROW(gpurt::build_bvh_ploc(p.view(), opt), gpurt::UsageError);
    }
    opt = gpurt::PlocOptions{};
    for (float c : {0.0f, -1.0f, std::nanf(""), gpurt::infinity_f()}) {
        opt.traversal_cost = c;
        EXPECT_THROW(gpurt::build_bvh_ploc(p.view(), opt), gpurt::UsageError);
    }
    gpurt::SceneView v = p.view();
    v.top_shape_count = 1;
    EXPECT_THROW(gpurt::build_bvh_ploc(v), gpurt::UsageError);
}

TEST(Ploc, SahCostOfTheBunnyNearTheBinnedSahTree) {
    Prims p;
    p.triangles = gpurt::load_obj(std::string(GPURT_SOURCE_DIR) + "/scenes/meshes/stanford-bunny.obj");
    ASSERT_GT(p.triangles.size(), 60000u);
    // One primitive a leaf on both sides: the trees' own quality, like for like.
    gpurt::PlocOptions single;
    single.max_leaf_size = 1;
    const gpurt::Bvh ploc1 = gpurt::build_bvh_ploc(p.view(), single);
    check_tree(ploc1, p.view(), 1);
    EXPECT_EQ(ploc1.nodes.size(), p.triangles.size() - 1);
    gpurt::BvhBuildOptions bopt;
    bopt.max_leaf_size = 1;
    bopt.host_wide = false;
    const gpurt::Bvh sah1 = gpurt::build_bvh(p.view(), bopt);
    // As each builder makes it by default (leaves of up to 8).
    const gpurt::Bvh ploc8 = gpurt::build_bvh_ploc(p.view());
    check_tree(ploc8, p.view(), 8);
    bopt.max_leaf_size = 8;
    const gpurt::Bvh sah8 = gpurt::build_bvh(p.view(), bopt);
    const double c1 = gpurt::bvh_sah_cost(ploc1.view()), s1 = gpurt::bvh_sah_cost(sah1.view());
    const double c8 = gpurt::bvh_sah_cost(ploc8.view()), s8 = gpurt::bvh_sah_cost(sah8.view());
    std::printf(
        "SAH cost, one primitive a leaf: PLOC %.2f, binned SAH %.2f (ratio %.3f); leaves of up to 8: PLOC %.2f "
        "(%zu nodes, depth %d), binned SAH %.2f (%zu nodes, depth %d), ratio %.3f\n",
        c1, s1, c1 / s1, c8, ploc8.nodes.size(), ploc8.depth, s8, sah8.nodes.size(), sah8.depth, c8 / s8);
    EXPECT_GT(s1, 1.0);
    EXPECT_LT(c1 / s1, 1.15);  // PLOC's trees near those of a top-down SAH build (the paper: a few %)
    EXPECT_LT(c8 / s8, 1.15);
    EXPECT_LT(c8, c1);                                           // the collapse lowers the cost it decides by
    EXPECT_LT(ploc8.nodes.size(), ploc1.nodes.size() * 6 / 10);  // the binned SAH tree's cost model keeps about as many
    EXPECT_LE(ploc8.depth, 48);
}

TEST(Ploc, CollapsedTreesOfEveryLeafSizeHitAsBruteForce) {
    const Prims p = random_prims(200, 1800, 13);
    std::size_t last_nodes = 0;
    for (int leaf : {1, 2, 4, 8, 64}) {
        gpurt::PlocOptions opt;
        opt.max_leaf_size = leaf;
        const gpurt::Bvh bvh = gpurt::build_bvh_ploc(p.view(), opt);
        SCOPED_TRACE(leaf);
        check_tree(bvh, p.view(), static_cast<std::uint32_t>(leaf));
        expect_brute_force_hits(bvh, p.view(), 17, 200);
        if (leaf == 1) { EXPECT_EQ(bvh.nodes.size(), 1999u); }
        if (last_nodes > 0) {
            EXPECT_LE(bvh.nodes.size(), last_nodes);  // larger leaves, fewer nodes
        }
        last_nodes = bvh.nodes.size();
    }
}

TEST(Ploc, SahCostCountsNodesAndLeavesByArea) {
    // Two unit cubes side by side: root box 2x1x1 (half area 5), leaves half area 3 each.
    Prims p;
    Triangle a{}, b{};
    a.a = Vec3(0, 0, 0), a.b = Vec3(1, 1, 0), a.c = Vec3(1, 0, 1);
    b.a = Vec3(1, 0, 0), b.b = Vec3(2, 1, 0), b.c = Vec3(2, 0, 1);
    p.triangles = {a, b};
    const gpurt::Bvh bvh = gpurt::build_bvh_ploc(p.view());
    EXPECT_DOUBLE_EQ(gpurt::bvh_sah_cost(bvh.view()), (5.0 + 3.0 + 3.0) / 5.0);
    EXPECT_DOUBLE_EQ(gpurt::bvh_sah_cost(bvh.view(), 2.0), (10.0 + 3.0 + 3.0) / 5.0);
}

namespace {

gpurt::PlocOptions with_treelets(int passes, int leaves = 7, int min_prims = 8) {
    gpurt::PlocOptions opt;
    opt.treelet_passes = passes;
    opt.treelet_leaves = leaves;
    opt.treelet_min_prims = min_prims;
    return opt;
}

/// The least cost of any tree over the leaves of subset s, by trying every split (no table):
/// a node's cost is its area times the traversal cost plus its parts', and a subset of at
/// most max_leaf primitives may be one leaf, its area times their count.
double cheapest(std::uint32_t s, const gpurt::PlocTreeletTable& tab, const gpurt::PlocOptions& opt) {
    if ((s & (s - 1u)) == 0) return tab.sub[s].cost;
    std::uint32_t prims = 0;
    for (int k = 0; k < gpurt::k_treelet_max_leaves; ++k)
        if (s & (1u << k)) prims += tab.sub[1u << k].prims;
    const double area = gpurt::ploc_half_area(gpurt::ploc_treelet_box(s, tab));
    double best = std::numeric_limits<double>::infinity();
    for (std::uint32_t l = (s - 1u) & s; l != 0; l = (l - 1u) & s)
        best = std::min(best, opt.traversal_cost * area + cheapest(l, tab, opt) + cheapest(s ^ l, tab, opt));
    if (prims <= static_cast<std::uint32_t>(opt.max_leaf_size)) best = std::min(best, area * prims);
    return best;
}

}  // namespace

TEST(PlocTreelet, TableFindsTheCheapestTreeOverItsLeaves) {
    std::mt19937 rng(41);
    std::uniform_real_distribution<float> u(0.0f, 10.0f), ext(0.1f, 4.0f);
    std::uniform_int_distribution<int> prims(1, 3);
    for (int trial = 0; trial < 60; ++trial) {
        const int leaves = 3 + trial % 5;
        gpurt::PlocOptions opt;
        opt.max_leaf_size = trial % 3 == 0 ? 1 : (trial % 3 == 1 ? 4 : 8);
        opt.traversal_cost = trial % 2 ? 1.0f : 0.5f;
        gpurt::PlocTreeletTable tab{};
        for (int k = 0; k < leaves; ++k) {
            if (trial % 4 == 3 && k >= 2) {  // copies of the first two leaves: splits of equal cost
                tab.leaf_box[k] = tab.leaf_box[k % 2];
                tab.area[1u << k] = tab.area[1u << (k % 2)];
                tab.sub[1u << k] = tab.sub[1u << (k % 2)];
                continue;
            }
            const Vec3 lo(u(rng), u(rng), u(rng));
            tab.leaf_box[k] = gpurt::Aabb{lo, lo + Vec3(ext(rng), ext(rng), ext(rng))};
            const float a = gpurt::ploc_half_area(tab.leaf_box[k]);
            const auto n = static_cast<std::uint32_t>(prims(rng));
            tab.area[1u << k] = a;
            tab.sub[1u << k] = gpurt::PlocSubtree{n, n > 1 ? 1u : 0u, a * static_cast<float>(n) * 0.9f};
        }
        const std::uint32_t all = (1u << leaves) - 1u;
        for (std::uint32_t s = 3; s <= all; ++s) {
            if ((s & (s - 1u)) == 0) continue;
            gpurt::ploc_treelet_area(s, tab);
            gpurt::ploc_treelet_split(s, tab, opt, false);
        }
        const double want = cheapest(all, tab, opt);
        SCOPED_TRACE(trial);
        // The GPU's way: runs of a subset's splits on 2, 4 or 32 threads, the best of them
        // taken by ploc_treelet_before, picks what one run over all of them picks.
        for (std::uint32_t s = 3; s <= all; ++s) {
            const std::uint32_t splits = gpurt::ploc_treelet_splits(s);
            if ((s & (s - 1u)) == 0) continue;
            const gpurt::PlocTreeletPick whole = gpurt::ploc_treelet_best(s, 0, splits, tab, opt);
            ASSERT_EQ(gpurt::ploc_treelet_left(whole), tab.left[s]);
            for (const std::uint32_t g : {2u, 4u, 32u}) {
                if (g > splits) continue;
                gpurt::PlocTreeletPick best{gpurt::infinity_f(), 0u};
                for (std::uint32_t c = g; c-- > 0;) {
                    const gpurt::PlocTreeletPick p =
                        gpurt::ploc_treelet_best(s, c * splits / g, (c + 1) * splits / g, tab, opt);
                    if (gpurt::ploc_treelet_before(p, best)) best = p;
                }
                EXPECT_EQ(best.key, whole.key) << "subset " << s << ", " << g << " runs";
                EXPECT_EQ(best.cost, whole.cost) << "subset " << s << ", " << g << " runs";
            }
        }
        EXPECT_NEAR(tab.sub[all].cost, want, want * 1e-5);
        // The left part holds the lowest leaf, and the parts make the whole.
        const std::uint32_t left = tab.left[all];
        EXPECT_TRUE(left & 1u);
        EXPECT_NE(left, all);
        EXPECT_EQ(tab.sub[all].prims, tab.sub[left].prims + tab.sub[all ^ left].prims);
    }
}

TEST(PlocTreelet, RebuildPairsTheNearLeaves) {
    // Four unit cubes at x = 0, 10, 1, 11, paired badly: (0, 10) and (1, 11) under the root.
    const float xs[4] = {0.0f, 10.0f, 1.0f, 11.0f};
    std::vector<gpurt::Aabb> leaf(4);
    for (int k = 0; k < 4; ++k) leaf[k] = gpurt::Aabb{Vec3(xs[k], 0, 0), Vec3(xs[k] + 1, 1, 1)};
    std::uint32_t left[3] = {0, 2, 4}, right[3] = {1, 3, 5}, parent[7] = {4, 4, 5, 5, 6, 6, 0};
    gpurt::Aabb box[3] = {gpurt::ploc_union(leaf[0], leaf[1]), gpurt::ploc_union(leaf[2], leaf[3]), {}};
    box[2] = gpurt::ploc_union(box[0], box[1]);
    gpurt::PlocOptions opt;
    opt.max_leaf_size = 1;  // no leaf of two: the shape alone decides
    gpurt::PlocSubtree sub[3];
    sub[0] =
        gpurt::ploc_collapse(box[0], gpurt::ploc_leaf_subtree(leaf[0]), gpurt::ploc_leaf_subtree(leaf[1]), opt, false);
    sub[1] =
        gpurt::ploc_collapse(box[1], gpurt::ploc_leaf_subtree(leaf[2]), gpurt::ploc_leaf_subtree(leaf[3]), opt, false);
    sub[2] = gpurt::ploc_collapse(box[2], sub[0], sub[1], opt, true);
    const gpurt::PlocNodes nodes{left, right, box, sub, parent};
    gpurt::PlocTreeletTable tab{};
    opt.treelet_leaves = 4;
    const float before = sub[2].cost;
    gpurt::ploc_treelet_optimize(2, 4, nodes, leaf.data(), opt, tab);
    // The root keeps its id and box; its inner nodes 0 and 1 now hold (0, 2) and (10, 11).
    EXPECT_EQ(left[2], 4u);
    EXPECT_EQ(right[2], 5u);
    EXPECT_EQ(left[0], 0u);
    EXPECT_EQ(right[0], 2u);
    EXPECT_EQ(left[1], 1u);
    EXPECT_EQ(right[1], 3u);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(parent[k], k % 2 == 0 ? 4u : 5u) << k;
    EXPECT_EQ(parent[4], 6u);
    EXPECT_EQ(parent[5], 6u);
    EXPECT_EQ(box[0].hi.x, 2.0f);
    EXPECT_EQ(box[1].lo.x, 10.0f);
    EXPECT_EQ(box[2].lo.x, 0.0f);
    EXPECT_EQ(box[2].hi.x, 12.0f);
    // Each node's collapse is the one its new children give, and the root's cost fell.
    for (int q = 0; q < 2; ++q) {
        const gpurt::PlocSubtree want = gpurt::ploc_collapse(box[q], gpurt::ploc_leaf_subtree(leaf[left[q]]),
                                                             gpurt::ploc_leaf_subtree(leaf[right[q]]), opt, false);
        EXPECT_EQ(sub[q].cost, want.cost);
        EXPECT_EQ(sub[q].kept, 1u);
    }
    EXPECT_EQ(sub[2].cost, gpurt::ploc_collapse(box[2], sub[0], sub[1], opt, true).cost);
    EXPECT_EQ(before, 83.0f);       // 25 + 23 + 23 + 4 leaves of 3
    EXPECT_EQ(sub[2].cost, 47.0f);  // 25 + 5 + 5 + 12
}

TEST(PlocTreelet, TreesStayWholeHitAsBruteForceAndCostNoMore) {
    const Prims p = random_prims(300, 2700, 5);
    const double base = gpurt::bvh_sah_cost(gpurt::build_bvh_ploc(p.view(), with_treelets(0)).view());
    struct Case {
        int passes, leaves, min_prims;
    };
    double one_pass = 0.0;
    for (const Case c : {Case{1, 7, 8}, Case{2, 7, 8}, Case{1, 3, 2}, Case{1, 5, 2}, Case{1, 7, 64}, Case{3, 6, 16}}) {
        const gpurt::Bvh bvh = gpurt::build_bvh_ploc(p.view(), with_treelets(c.passes, c.leaves, c.min_prims));
        SCOPED_TRACE(::testing::Message()
                     << c.passes << " passes, " << c.leaves << " leaves, roots of " << c.min_prims << "+");
        check_tree(bvh, p.view());
        expect_brute_force_hits(bvh, p.view(), 9, 300);
        const double cost = gpurt::bvh_sah_cost(bvh.view());
        EXPECT_LE(cost, base * (1.0 + 1e-5));
        if (c.passes == 1 && c.leaves == 7 && c.min_prims == 8) {
            one_pass = cost;
            EXPECT_LT(cost, base * 0.99);  // the pass finds better trees than the rounds left
        }
        if (c.passes == 2) { EXPECT_LE(cost, one_pass * (1.0 + 1e-5)); }
    }
}

TEST(PlocTreelet, OptionsOutOfRangeAndSmallTrees) {
    const Prims p = random_prims(0, 10, 4);
    for (const gpurt::PlocOptions& bad :
         {with_treelets(-1), with_treelets(17), with_treelets(1, 2), with_treelets(1, 8), with_treelets(1, 7, 1)})
        EXPECT_THROW(gpurt::build_bvh_ploc(p.view(), bad), gpurt::UsageError);
    // Trees smaller than a treelet, and 500 copies of one triangle (every split costs the same).
    for (const Prims& q : {random_prims(0, 2, 2), random_prims(1, 2, 3), random_prims(0, 6, 4)}) {
        const gpurt::Bvh bvh = gpurt::build_bvh_ploc(q.view(), with_treelets(2, 7, 2));
        check_tree(bvh, q.view());
    }
    Prims same = random_prims(0, 1, 3);
    same.triangles.resize(500, same.triangles[0]);
    check_tree(gpurt::build_bvh_ploc(same.view(), with_treelets(1, 7, 2)), same.view());
    // One primitive a leaf: every shape of a treelet costs the same but for rounding, so none is
    // rewritten (k_treelet_min_gain) and the balanced tree of the rounds stays (depth 9).
    gpurt::PlocOptions single = with_treelets(2, 7, 2);
    single.max_leaf_size = 1;
    const gpurt::Bvh bs = gpurt::build_bvh_ploc(same.view(), single);
    check_tree(bs, same.view(), 1);
    EXPECT_EQ(bs.depth, 9);
    // Trees of 2 to 8 primitives, copies or not: the root stays a node (it never collapses).
    for (std::uint32_t k = 2; k <= 8; ++k) {
        Prims few = random_prims(0, k, 40 + k), copies = random_prims(0, 1, 50 + k);
        copies.triangles.resize(k, copies.triangles[0]);
        for (const Prims* q : {&few, &copies}) {
            const gpurt::Bvh bvh = gpurt::build_bvh_ploc(q->view(), with_treelets(1, 7, 2));
            SCOPED_TRACE(k);
            EXPECT_GE(bvh.nodes.size(), 1u);
            check_tree(bvh, q->view());
        }
    }
}

TEST(PlocTreelet, CopiesWithSmallLeavesAreRewrittenAndStayWhole) {
    // 777 copies of one triangle, leaves of up to 3: the collapse makes shapes of different
    // cost, so treelets are rewritten, their ties broken by the most even split.
    Prims same = random_prims(0, 1, 6);
    same.triangles.resize(777, same.triangles[0]);
    gpurt::PlocOptions opt = with_treelets(2, 7, 2);
    opt.max_leaf_size = 3;
    gpurt::PlocOptions off = opt;
    off.treelet_passes = 0;
    const gpurt::Bvh bvh = gpurt::build_bvh_ploc(same.view(), opt), before = gpurt::build_bvh_ploc(same.view(), off);
    check_tree(bvh, same.view(), 3);
    EXPECT_LE(gpurt::bvh_sah_cost(bvh.view()), gpurt::bvh_sah_cost(before.view()) * (1.0 + 1e-5));
    EXPECT_LE(bvh.depth, before.depth + 3);  // no lists of copies
    std::printf("777 copies, leaves <= 3: depth %d -> %d, %zu -> %zu nodes, SAH %.4f -> %.4f\n", before.depth,
                bvh.depth, before.nodes.size(), bvh.nodes.size(), gpurt::bvh_sah_cost(before.view()),
                gpurt::bvh_sah_cost(bvh.view()));
}
