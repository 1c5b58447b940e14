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

/// Walks `bvh` front to back (nearer child first) for `ray`. For every leaf the ray's box
/// test reaches, calls `leaf(first, count, t_max)` where t_max is the current upper bound;
/// the callback returns the new upper bound (smaller when it found a nearer hit) or a
/// negative value to stop at once (any-hit queries). Boxes entered beyond the bound are
/// skipped. Returns false only if the traversal stack overflowed (impossible for trees from
/// cpu/bvh_builder.hpp, whose depth is at most k_bvh_max_depth).
template <class LeafFn>
GPURT_HD GPURT_INLINE bool traverse_bvh(const BvhView& bvh, const Ray& ray, LeafFn&& leaf) {
    const RayInv inv = make_ray_inv(ray);
    float t_max = ray.t_max;
    std::int32_t stack[k_bvh_max_depth];
    int top = 0;
    std::int32_t node = 0;
    for (;;) {
        const BvhNode n = load_readonly(bvh.nodes + node);
        float t0, t1;
        bool hit0 = intersect_aabb(inv, n.lo0, n.hi0, ray.t_min, t_max, t0);
        bool hit1 = intersect_aabb(inv, n.lo1, n.hi1, ray.t_min, t_max, t1);
        // Leaves are intersected at once, the nearer first; inner children go on as nodes.
        bool leaf0 = hit0 && n.count0 > 0;
        bool leaf1 = hit1 && n.count1 > 0;
        if (leaf0 && leaf1 && t1 < t0) {
            t_max = leaf(static_cast<std::uint32_t>(n.index1), n.count1, t_max);
            if (t_max < 0.0f) return true;
            leaf1 = hit1 = false;
        }
        if (leaf0) {
            if (t0 <= t_max) {
                t_max = leaf(static_cast<std::uint32_t>(n.index0), n.count0, t_max);
                if (t_max < 0.0f) return true;
            }
            hit0 = false;
        }
        if (leaf1) {
            if (t1 <= t_max) {
                t_max = leaf(static_cast<std::uint32_t>(n.index1), n.count1, t_max);
                if (t_max < 0.0f) return true;
            }
            hit1 = false;
        }
        // Entries recorded before t_max shrank may now lie beyond it.
        hit0 = hit0 && t0 <= t_max;
        hit1 = hit1 && t1 <= t_max;
        if (hit0 && hit1) {
            const bool first0 = t0 <= t1;
            if (top >= k_bvh_max_depth) return false;
            stack[top++] = first0 ? n.index1 : n.index0;
            node = first0 ? n.index0 : n.index1;
        } else if (hit0) {
            node = n.index0;
        } else if (hit1) {
            node = n.index1;
        } else {
            if (top == 0) return true;
            node = stack[--top];
        }
    }
}

}  // namespace gpurt
