#pragma once
/// \file cwbvh.hpp
/// The compressed 8-wide BVH of Ylitie, Karras and Laine ("Efficient Incoherent Ray Traversal
/// on GPUs Through Compressed Wide BVHs", HPG 2017) as gpurt traces it (issue 16, part 2): an
/// 80-byte node holds its eight children's boxes quantized to 8 bits an axis on a grid of its
/// own, which children are nodes (stored one after another) and which are leaves of up to
/// three primitives (stored one after another too); the traversal keeps a stack of node
/// groups (a node's children still to visit, as a bit mask) and visits children nearest-first
/// by the ray's octant, as the paper does. Made from a binary tree by cpu/cwbvh_builder.hpp.
#include "gpurt/aabb.hpp"
#include "gpurt/bvh.hpp"
#include "gpurt/intersect.hpp"  // intersect_leaf_prim
#include "gpurt/load.hpp"
#include "gpurt/ray.hpp"

#include <cstdint>
#include <cstring>
#include <type_traits>

namespace gpurt {

/// One node: eight child slots. Slot s is empty (meta[s] == 0), an inner node (imask bit s;
/// the node child_base + the number of inner slots before s), or a leaf of primitives
/// prim_base + (meta[s] & 31) onwards, as many as the bits of meta[s] >> 5 (1, 3 or 7:
/// one, two or three). Child boxes: lo = p + q_lo · 2^(e − 127) per axis, likewise hi; the
/// builder checks in float that each decoded box holds its child.
/// Slots are ordered by direction: slot s holds the child that lies farthest along
/// ((s&1 ? +1 : −1), (s&2 ? +1 : −1), (s&4 ? +1 : −1)) from the node's centre, so a ray of
/// octant o (bit k set: component k negative) meets slot o first and slot o ^ 7 last.
struct alignas(16) CwbvhNode {
    Vec3 p;
    std::uint8_t e[3];
    std::uint8_t imask;
    std::uint32_t child_base;
    std::uint32_t prim_base;
    std::uint8_t meta[8];
    std::uint8_t qlo_x[8], qlo_y[8], qlo_z[8];
    std::uint8_t qhi_x[8], qhi_y[8], qhi_z[8];
};
static_assert(sizeof(CwbvhNode) == 80, "CwbvhNode is 80 bytes (five 16-byte loads)");
static_assert(std::is_trivially_copyable<CwbvhNode>::value, "CwbvhNode crosses to the device");

/// Plain view of a compressed wide BVH; node_count 0: none.
struct CwbvhView {
    const CwbvhNode* nodes;  ///< nodes[0] is the root
    const LeafPrim* prims;   ///< leaf primitives in the order the nodes' leaves take them
    std::uint32_t node_count;
    std::uint32_t prim_count;
};

/// 2^(e − 127) for a stored exponent byte (1 .. 254): the float with those exponent bits.
GPURT_HD GPURT_INLINE float cwbvh_scale(std::uint8_t e) {
    const std::uint32_t bits = static_cast<std::uint32_t>(e) << 23;
#if GPURT_DEVICE_CODE
    return __uint_as_float(bits);
#else
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
#endif
}

/// One grid coordinate decoded: p + q · scale, one rounding (the product is exact), the
/// same on host and device whether or not the compiler fuses it.
GPURT_HD GPURT_INLINE float cwbvh_decode(float p, std::uint8_t q, float scale) {
    return p + static_cast<float>(q) * scale;
}

/// Ray octant: bit k set where direction component k is negative.
GPURT_HD GPURT_INLINE std::uint32_t cwbvh_octant(const Vec3& d) {
    return (d.x < 0.0f ? 1u : 0u) | (d.y < 0.0f ? 2u : 0u) | (d.z < 0.0f ? 4u : 0u);
}

GPURT_HD GPURT_INLINE int cwbvh_msb(std::uint32_t v) {  // v != 0
#if GPURT_DEVICE_CODE
    return 31 - __clz(v);
#else
    return 31 - __builtin_clz(v);
#endif
}

GPURT_HD GPURT_INLINE int cwbvh_lsb(std::uint32_t v) {  // v != 0
#if GPURT_DEVICE_CODE
    return __ffs(static_cast<int>(v)) - 1;
#else
    return __builtin_ctz(v);
#endif
}

GPURT_HD GPURT_INLINE int cwbvh_popc(std::uint32_t v) {
#if GPURT_DEVICE_CODE
    return __popc(v);
#else
    return __builtin_popcount(v);
#endif
}

/// Walks `bvh` for `ray`, nearer children first by octant. For every leaf primitive whose
/// leaf box the ray meets within the current bound, calls leaf(index, t_max) (index into
/// bvh.prims); the callback returns the new bound, or a negative value to stop (any-hit).
/// Returns false only if the stack overflowed (trees of cpu/cwbvh_builder.hpp are at most
/// k_bvh_max_depth deep).
template <class LeafFn>
GPURT_HD GPURT_INLINE bool traverse_cwbvh(const CwbvhView& bvh, const Ray& ray, LeafFn&& leaf) {
    const RayInv inv = make_ray_inv(ray);
    const std::uint32_t oct_inv = 7u ^ cwbvh_octant(ray.dir);
    float t_max = ray.t_max;
    // A node group: child_base, and (hits << 24) | imask, hits bit k: slot k ^ oct_inv.
    std::uint32_t stack_base[k_bvh_max_depth], stack_bits[k_bvh_max_depth];
    int top = 0;
    std::uint32_t node = 0;
    for (;;) {
        const CwbvhNode n = load_readonly(bvh.nodes + node);
        const float sx = cwbvh_scale(n.e[0]), sy = cwbvh_scale(n.e[1]), sz = cwbvh_scale(n.e[2]);
        std::uint32_t hits = 0, prim_mask = 0;
        for (int s = 0; s < 8; ++s) {
            const std::uint32_t meta = n.meta[s];
            if (meta == 0) continue;
            const Vec3 lo(cwbvh_decode(n.p.x, n.qlo_x[s], sx), cwbvh_decode(n.p.y, n.qlo_y[s], sy),
                          cwbvh_decode(n.p.z, n.qlo_z[s], sz));
            const Vec3 hi(cwbvh_decode(n.p.x, n.qhi_x[s], sx), cwbvh_decode(n.p.y, n.qhi_y[s], sy),
                          cwbvh_decode(n.p.z, n.qhi_z[s], sz));
            float t_enter;
            if (!intersect_aabb(inv, lo, hi, ray.t_min, t_max, t_enter)) continue;
            if (n.imask & (1u << s)) hits |= 1u << (24 + (static_cast<std::uint32_t>(s) ^ oct_inv));
            else prim_mask |= (meta >> 5) << (meta & 31u);
        }
        // This node's leaves first (any order: the bound only shrinks).
        while (prim_mask != 0) {
            const int b = cwbvh_lsb(prim_mask);
            prim_mask &= prim_mask - 1u;
            t_max = leaf(n.prim_base + static_cast<std::uint32_t>(b), t_max);
            if (t_max < 0.0f) return true;
        }
        std::uint32_t base = n.child_base, bits = hits | n.imask;
        // The next node: the nearest of this group, or of the last group pushed.
        while ((bits >> 24) == 0) {
            if (top == 0) return true;
            --top;
            base = stack_base[top];
            bits = stack_bits[top];
        }
        const int b = cwbvh_msb(bits);
        bits &= ~(1u << b);
        const std::uint32_t slot = static_cast<std::uint32_t>(b - 24) ^ oct_inv;
        node = base + static_cast<std::uint32_t>(cwbvh_popc(bits & 0xffu & ((1u << slot) - 1u)));
        if ((bits >> 24) != 0) {
            if (top == k_bvh_max_depth) return false;
            stack_base[top] = base;
            stack_bits[top] = bits;
            ++top;
        }
    }
}

/// Nearest hit among the spheres and triangles of `bvh` (a scene of no format 1.3 shapes),
/// as closest_hit of intersect.hpp finds it.
GPURT_HD GPURT_INLINE Hit closest_hit_cwbvh(const CwbvhView& bvh, const Ray& ray) {
    Ray r = ray;
    Hit best = no_hit(ray.t_max);
    const WatertightRay w = make_watertight_ray(r.dir);
    traverse_cwbvh(bvh, r, [&](std::uint32_t i, float t_max) {
        r.t_max = t_max;
        const LeafPrim p = load_readonly(bvh.prims + i);
        float t;
        if (intersect_leaf_prim(p, r, w, t)) {
            best = Hit{t, p.prim};
            r.t_max = t;
        }
        return r.t_max;
    });
    return best;
}

/// True when a sphere or triangle of `bvh` lies on the ray within (t_min, t_max).
GPURT_HD GPURT_INLINE bool occluded_cwbvh(const CwbvhView& bvh, const Ray& ray) {
    const WatertightRay w = make_watertight_ray(ray.dir);
    bool hit = false;
    traverse_cwbvh(bvh, ray, [&](std::uint32_t i, float t_max) {
        const LeafPrim p = load_readonly(bvh.prims + i);
        float t;
        if (intersect_leaf_prim(p, ray, w, t)) {
            hit = true;
            return -1.0f;
        }
        return t_max;
    });
    return hit;
}

}  // namespace gpurt
