// The BVH builder (cpu/bvh_builder.hpp): the structure it promises the traversal, and the
// same tree, byte for byte, whatever the thread count.
#include "gpurt/cpu/bvh_builder.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

namespace {

using gpurt::Triangle;
using gpurt::Vec3;

/// `count` small random triangles in the unit cube, every 97th a copy of the one before.
std::vector<Triangle> random_triangles(std::size_t count, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f), d(-0.01f, 0.01f);
    std::vector<Triangle> tris(count);
    for (std::size_t i = 0; i < count; ++i) {
        Triangle& t = tris[i];
        t = Triangle{};
        if (i % 97 == 5 && i > 0) {  // a copy of the previous triangle
            t = tris[i - 1];
            continue;
        }
        const Vec3 c(u(rng), u(rng), u(rng));
        t.a = c + Vec3(d(rng), d(rng), d(rng));
        t.b = c + Vec3(d(rng), d(rng), d(rng));
        t.c = c + Vec3(d(rng), d(rng), d(rng));
    }
    return tris;
}

gpurt::SceneView view_of(const std::vector<Triangle>& tris) {
    gpurt::SceneView v{};
    v.triangles = tris.data();
    v.triangle_count = static_cast<std::uint32_t>(tris.size());
    return v;
}

bool contains(const Vec3& lo, const Vec3& hi, const Vec3& p) {
    return p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x <= hi.x && p.y <= hi.y && p.z <= hi.z;
}

/// Walks the tree from the root depth first (left before right) and checks what the
/// traversal relies on: every node reached once and in array order (no unused slot left),
/// leaves covering every leaf primitive once, leaf boxes holding their triangles and inner
/// children's boxes holding their own children's boxes.
void check_structure(const gpurt::Bvh& bvh, const std::vector<Triangle>& tris) {
    const std::size_t n = bvh.nodes.size();
    ASSERT_GT(n, 0u);
    ASSERT_EQ(bvh.prim_order.size(), tris.size());
    std::vector<int> prim_seen(tris.size(), 0), node_seen(n, 0);
    std::int32_t expected_next = 0;  // depth-first order: nodes appear as the walk reaches them
    struct Entry {
        std::int32_t id;
        Vec3 lo, hi;  // the box the parent gave this node
    };
    const float inf = gpurt::infinity_f();
    std::vector<Entry> stack{{0, Vec3(-inf), Vec3(inf)}};
    while (!stack.empty()) {
        const Entry e = stack.back();
        const std::int32_t id = e.id;
        stack.pop_back();
        ASSERT_GE(id, 0);
        ASSERT_LT(static_cast<std::size_t>(id), n);
        ASSERT_EQ(id, expected_next) << "nodes are not in depth-first order";
        ++expected_next;
        ++node_seen[static_cast<std::size_t>(id)];
        const gpurt::BvhNode& node = bvh.nodes[static_cast<std::size_t>(id)];
        const Vec3 lo[2] = {node.lo0, node.lo1}, hi[2] = {node.hi0, node.hi1};
        const std::int32_t index[2] = {node.index0, node.index1};
        const std::uint32_t count[2] = {node.count0, node.count1};
        for (int c = 1; c >= 0; --c) {  // right pushed first: the left is walked first
            EXPECT_TRUE(contains(e.lo, e.hi, lo[c]) && contains(e.lo, e.hi, hi[c]))
                << "node " << id << " child " << c << " sticks out of the box its parent gave it";
            if (count[c] == 0) {
                stack.push_back(Entry{index[c], lo[c], hi[c]});
                continue;
            }
            ASSERT_GE(index[c], 0);
            ASSERT_LE(static_cast<std::size_t>(index[c]) + count[c], tris.size());
            for (std::uint32_t k = 0; k < count[c]; ++k) {
                const std::uint32_t p = bvh.prim_order[static_cast<std::size_t>(index[c]) + k];
                ASSERT_LT(p, tris.size());
                ++prim_seen[p];
                EXPECT_TRUE(contains(lo[c], hi[c], tris[p].a) && contains(lo[c], hi[c], tris[p].b) &&
                            contains(lo[c], hi[c], tris[p].c))
                    << "triangle " << p << " outside its leaf's box";
            }
        }
    }
    EXPECT_EQ(static_cast<std::size_t>(expected_next), n) << "nodes no walk reaches";
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(node_seen[i], 1) << "node " << i;
    // One primitive: the root's two children are the same one-primitive leaf.
    const int expected_seen = tris.size() == 1 ? 2 : 1;
    for (std::size_t p = 0; p < tris.size(); ++p) EXPECT_EQ(prim_seen[p], expected_seen) << "primitive " << p;
}

TEST(BvhBuilder, TreeIsCompleteDepthFirstAndBoundsItsPrimitives) {
    for (std::size_t count : {1u, 2u, 3u, 9u, 100u, 5000u}) {
        SCOPED_TRACE(count);
        const std::vector<Triangle> tris = random_triangles(count, 7u + static_cast<unsigned>(count));
        const gpurt::Bvh bvh = gpurt::build_bvh(view_of(tris));
        check_structure(bvh, tris);
        EXPECT_LE(bvh.nodes.size(), count > 1 ? count - 1 : 1);
        EXPECT_EQ(bvh.leaf_prims.size(), count);
    }
}

// Coinciding centroids (identical triangles): no plane separates them, so ranges above the
// leaf size are split in halves by primitive id; with 5000 of them on a thread of its own.
TEST(BvhBuilder, InseparableRangesAreSplitInHalves) {
    for (std::size_t count : {9u, 20u, 5000u}) {
        SCOPED_TRACE(count);
        std::vector<Triangle> tris(count, random_triangles(1, 3u)[0]);
        gpurt::BvhBuildOptions one, four;
        one.threads = 1;
        four.threads = 4;
        const gpurt::Bvh a = gpurt::build_bvh(view_of(tris), one);
        const gpurt::Bvh b = gpurt::build_bvh(view_of(tris), four);
        check_structure(a, tris);
        if (count > 16) {
            EXPECT_GT(a.nodes.size(), 1u);  // 8 a leaf at most: inner nodes below the root
        }
        for (const gpurt::BvhNode& n : a.nodes) {
            EXPECT_LE(n.count0, 8u);
            EXPECT_LE(n.count1, 8u);
        }
        ASSERT_EQ(b.nodes.size(), a.nodes.size());
        EXPECT_EQ(std::memcmp(b.nodes.data(), a.nodes.data(), a.nodes.size() * sizeof(gpurt::BvhNode)), 0);
    }
}

// Large enough for the parallel paths: subtrees of >= 4096 refs on threads of their own,
// binning passes of >= 2 x 65536 refs split over threads.
TEST(BvhBuilder, SameTreeByteForByteOnAnyThreadCount) {
    const std::vector<Triangle> tris = random_triangles(200000, 2010u);
    gpurt::BvhBuildOptions one;
    one.threads = 1;
    const gpurt::Bvh ref = gpurt::build_bvh(view_of(tris), one);
    check_structure(ref, tris);
    for (int threads : {2, 3, 8}) {
        SCOPED_TRACE(threads);
        gpurt::BvhBuildOptions opt;
        opt.threads = threads;
        const gpurt::Bvh b = gpurt::build_bvh(view_of(tris), opt);
        ASSERT_EQ(b.nodes.size(), ref.nodes.size());
        EXPECT_EQ(std::memcmp(b.nodes.data(), ref.nodes.data(), ref.nodes.size() * sizeof(gpurt::BvhNode)), 0);
        EXPECT_EQ(std::vector<std::uint32_t>(b.prim_order.begin(), b.prim_order.end()),
                  std::vector<std::uint32_t>(ref.prim_order.begin(), ref.prim_order.end()));
        EXPECT_EQ(b.depth, ref.depth);
    }
}

}  // namespace
