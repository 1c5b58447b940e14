#pragma once
/// \file bvh.hpp
/// The bounding volume hierarchy as the tracer sees it (thesis §7.2, future work 1): a
/// binary tree whose every node stores the boxes of its two children (the layout of Aila
/// and Laine, "Understanding the Efficiency of Ray Traversal on GPUs", HPG 2009), and its
/// stack-based, recursion-free traversal for nearest-hit and any-hit queries.
/// Built on the host by cpu/bvh_builder.hpp.
#include "gpurt/aabb.hpp"
#include "gpurt/load.hpp"
#include "gpurt/ray.hpp"

#include <type_traits>

namespace gpurt {

/// A node holds two child references: an inner node (count == 0, index = node index) or
/// a leaf (count > 0, primitives prim_order[index .. index + count)). Every node has two
/// real children; a one-primitive scene's root has the same leaf twice.
/// 64 bytes: four 16-byte loads on the GPU fetch both children's boxes and references.
struct alignas(16) BvhNode {
    Vec3 lo0;
    std::int32_t index0;
    Vec3 hi0;
    std::uint32_t count0;
    Vec3 lo1;
    std::int32_t index1;
    Vec3 hi1;
    std::uint32_t count1;
};
static_assert(sizeof(BvhNode) == 64, "BvhNode is 64 bytes");
static_assert(std::is_trivially_copyable<BvhNode>::value, "BvhNode crosses to the device");

/// True for the root of a one-primitive tree, which holds its one leaf twice: every walk and
/// every collapse takes that leaf once (a transmittance query would count its crossings twice).
GPURT_HD GPURT_INLINE bool bvh_leaf_twice(const BvhNode& n) {
    return n.count0 != 0 && n.count1 != 0 && n.index0 == n.index1;
}

/// A primitive as the leaves hold it, in leaf order: the traversal tests these without
/// going back to the scene's arrays (one dependent load less per test), and reports `prim`.
/// A sphere has radius > 0 and its centre in `a`; a triangle has radius 0 and vertices a, b, c;
/// any other primitive (format 1.3, shape.hpp) has radius −1 and is tested through the
/// scene's shape array (Hit::prim − sphere_count − triangle_count indexes it).
struct alignas(16) LeafPrim {
    Vec3 a;
    float radius;
    Vec3 b;
    std::uint32_t prim;  ///< the scene primitive index (Hit::prim)
    Vec3 c;
    float pad;
};
static_assert(sizeof(LeafPrim) == 48, "LeafPrim is three 16-byte loads");

/// Deepest tree the builder makes; the traversal stack holds one entry per level.
constexpr int k_bvh_max_depth = 64;

struct SceneView;
struct HostTraversal;

/// Plain view of a built BVH. node_count == 0 means "no BVH": brute force.
struct BvhView {
    const BvhNode* nodes;             ///< nodes[0] is the root
    const std::uint32_t* prim_order;  ///< leaf slots -> scene primitive index
    const LeafPrim* leaf_prims;       ///< leaf slots -> the primitive's geometry and index
    std::uint32_t node_count;
    std::uint32_t prim_count;
    /// Host only: a traversal that answers the three queries of intersect.hpp in place of
    /// traverse_bvh over `nodes` (cpu/wide_bvh.hpp: an 8-wide tree with SIMD box and leaf
    /// tests); null for the binary traversal, and always null in a device view.
    const HostTraversal* host = nullptr;
};

/// The queries a host traversal answers, as plain function pointers chosen once when the
/// tree is made: the core cannot include cpu/ (it knows no instruction sets), and the
/// instruction set (AVX2, SSE, scalar) is picked at run time from the CPU. Each gives the
/// same answer as the binary traversal (closest_hit, occluded, transmittance).
struct HostTraversal {
    Hit (*closest)(const HostTraversal& self, const SceneView& scene, const Ray& ray);
    bool (*occluded)(const HostTraversal& self, const SceneView& scene, const Ray& ray);
    float (*transmittance)(const HostTraversal& self, const SceneView& scene, const Ray& ray);
};

/// Share of the warp's lanes still walking (in percent) that must hold a postponed leaf before
/// the lanes stop walking inner nodes and test their leaves together (traverse_bvh). On the
/// H200 the mesh-rays workload of the dragon ran fastest at 40–50 % (bench/wide_rays.cu, run 36
/// of docs/performance.md: 0 % 1.05 / 1.07 / 1.03, 30 % 1.16 / 1.19 / 1.13, 50 % 1.18 / 1.21 /
/// 1.14, 100 % 1.12 / 1.10 / 1.02 of the previous walk on primary / shadow / reflection rays).
constexpr int k_bvh_postpone_percent = 50;

/// True when the lanes should test their postponed leaves now. On the GPU: when at least
/// `percent` of the warp's lanes still walking hold one (`has_leaf`); on the host, which walks
/// one ray at a time, as soon as this ray holds one.
GPURT_HD GPURT_INLINE bool bvh_test_leaves_now(bool has_leaf, int percent) {
#if GPURT_DEVICE_CODE
    const unsigned active = __activemask();
    return __popc(__ballot_sync(active, has_leaf)) * 100 >= percent * __popc(active);
#else
    (void)percent;
    return has_leaf;
#endif
}

/// traverse_bvh's pop: the top entry into (node, count), or have = false on an empty stack.
GPURT_HD GPURT_INLINE void bvh_pop(const std::uint64_t* stack, int& top, std::uint32_t& node, std::uint32_t& count,
                                   bool& have) {
    if (top == 0) {
        have = false;
        return;
    }
    const std::uint64_t e = stack[--top];
    node = static_cast<std::uint32_t>(e);
    count = static_cast<std::uint32_t>(e >> 32);
}

/// Walks `bvh` front to back (nearer child first) for `ray`. For every leaf the ray's box
/// test reaches, calls `leaf(first, count, t_max)` where t_max is the current upper bound;
/// the callback returns the new upper bound (smaller when it found a nearer hit) or a
/// negative value to stop at once (any-hit queries). Boxes entered beyond the bound are
/// skipped; each leaf is passed at most once (also a one-primitive root's, which it holds
/// twice). Returns false only if the traversal stack overflowed (impossible for trees from
/// cpu/bvh_builder.hpp, whose depth is at most k_bvh_max_depth).
///
/// The walk is Aila and Laine's "while-while" with postponed leaves (HPG 2009): a lane that
/// reaches a leaf keeps it aside and goes on through inner nodes until enough lanes of its
/// warp hold one (bvh_test_leaves_now), then they test their leaves together, so that a warp
/// spends fewer steps with most lanes idle. A second leaf reached while one waits ends that
/// lane's inner walk, and both are tested; the farther child of a node, leaf or inner node,
/// goes on the stack. Stack entries are (count << 32) | index, count 0 an inner node.
/// `PostponePercent` is there for the benchmark's sweep (bench/wide_rays.cu).
template <int PostponePercent = k_bvh_postpone_percent, class LeafFn>
GPURT_HD GPURT_INLINE bool traverse_bvh(const BvhView& bvh, const Ray& ray, LeafFn&& leaf) {
    const RayInv inv = make_ray_inv(ray);
    float t_max = ray.t_max;
    std::uint64_t stack[k_bvh_max_depth];
    int top = 0;
    std::uint32_t node = 0, node_count = 0;        // the reference in hand (count 0: an inner node)
    bool have = true;                              // false: nothing left to walk
    std::uint32_t leaf_first = 0, leaf_count = 0;  // the postponed leaf (count 0: none)
    for (;;) {
        while (have && node_count == 0) {
            const BvhNode n = load_readonly(bvh.nodes + node);
            float t0, t1;
            const bool hit0 = intersect_aabb(inv, n.lo0, n.hi0, ray.t_min, t_max, t0);
            const bool hit1 = intersect_aabb(inv, n.lo1, n.hi1, ray.t_min, t_max, t1);
            if (hit0 && hit1 && !bvh_leaf_twice(n)) {
                const bool first0 = t0 <= t1;
                if (top >= k_bvh_max_depth) return false;
                stack[top++] =
                    first0 ? (static_cast<std::uint64_t>(n.count1) << 32) | static_cast<std::uint32_t>(n.index1)
                           : (static_cast<std::uint64_t>(n.count0) << 32) | static_cast<std::uint32_t>(n.index0);
                node = static_cast<std::uint32_t>(first0 ? n.index0 : n.index1);
                node_count = first0 ? n.count0 : n.count1;
            } else if (hit0 || hit1) {
                node = static_cast<std::uint32_t>(hit0 ? n.index0 : n.index1);
                node_count = hit0 ? n.count0 : n.count1;
            } else {
                bvh_pop(stack, top, node, node_count, have);
            }
            if (have && node_count != 0 && leaf_count == 0) {  // a leaf: postpone it and go on
                leaf_first = node;
                leaf_count = node_count;
                bvh_pop(stack, top, node, node_count, have);
            }
            if (bvh_test_leaves_now(leaf_count != 0, PostponePercent)) break;
        }
        while (leaf_count != 0) {
            t_max = leaf(leaf_first, leaf_count, t_max);
            if (t_max < 0.0f) return true;
            leaf_count = 0;
            if (have && node_count != 0) {  // another leaf in hand: test it as well
                leaf_first = node;
                leaf_count = node_count;
                bvh_pop(stack, top, node, node_count, have);
            }
        }
        if (!have) return true;
    }
}

}  // namespace gpurt
