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

/// The node as twenty 32-bit words, as the traversal reads it: 0–2 p, 3 e[0..2] and imask,
/// 4 child_base, 5 prim_base, 6–7 meta, 8–9 qlo_x, 10–11 qlo_y, 12–13 qlo_z, 14–15 qhi_x,
/// 16–17 qhi_y, 18–19 qhi_z (four slots a word, slot 0 in the low byte). Five 16-byte loads.
struct alignas(16) CwbvhWords {
    std::uint32_t w[20];
};
static_assert(sizeof(CwbvhWords) == sizeof(CwbvhNode), "one node, as words");

GPURT_HD GPURT_INLINE CwbvhWords load_cwbvh_words(const CwbvhNode* node) {
#if GPURT_DEVICE_CODE
    return load_readonly(reinterpret_cast<const CwbvhWords*>(node));
#else
    CwbvhWords out;
    std::memcpy(&out, node, sizeof out);
    return out;
#endif
}

GPURT_HD GPURT_INLINE float cwbvh_word_float(std::uint32_t w) {
#if GPURT_DEVICE_CODE
    return __uint_as_float(w);
#else
    float f;
    std::memcpy(&f, &w, sizeof f);
    return f;
#endif
}

/// Byte `j` (0..3) of `w` as a float, exactly: on the GPU one byte permute into the mantissa of
/// 2²³ and one subtraction (full-rate instructions, where the integer conversion is not).
GPURT_HD GPURT_INLINE float cwbvh_byte(std::uint32_t w, int j) {
#if GPURT_DEVICE_CODE
    return __uint_as_float(__byte_perm(w, 0x4b000000u, 0x7440u | static_cast<std::uint32_t>(j))) - 8388608.0f;
#else
    return static_cast<float>((w >> (8 * j)) & 0xffu);
#endif
}

/// The ray's plane distances within one node, per axis: the distance to grid plane q is
/// q · scale + offset, one multiply-add (scale = 2^(e − 127)/dir, exact; offset = (p −
/// origin)/dir). Unlike intersect_aabb's (plane − origin)/dir this rounds against the node's
/// size rather than the distance, so the box test widens every box by `slack`, a bound on
/// that rounding (the node's offsets and 256 grid steps, times 2⁻²¹: twice the worst case of
/// the three roundings and the reciprocal's), which keeps the test conservative: no box that
/// the ray meets is missed, as with intersect_aabb's factor. It tests the exact grid box,
/// which holds the child because cpu/cwbvh_builder.hpp's quantize_axis rounds its bytes
/// outwards exactly (floor and ceil in double). The clamps keep every product finite (no
/// 0 · ∞); they are not exact together where a direction component is about 0 (reciprocal
/// 1e30) and a node is wider than about 2.5 · 10⁶: there such a ray may miss a box.
struct CwbvhNodeRay {
    float scale[3];
    float offset[3];
    float slack;
};

GPURT_HD GPURT_INLINE CwbvhNodeRay cwbvh_node_ray(const CwbvhWords& n, const RayInv& inv) {
    CwbvhNodeRay r;
    const float o[3] = {inv.origin.x, inv.origin.y, inv.origin.z};
    const float id[3] = {inv.inv_dir.x, inv.inv_dir.y, inv.inv_dir.z};
    float slack = 0.0f;
    for (int k = 0; k < 3; ++k) {
        const float s = clamp_f(cwbvh_scale(static_cast<std::uint8_t>(n.w[3] >> (8 * k))) * id[k], -1e34f, 1e34f);
        const float off = clamp_f((cwbvh_word_float(n.w[k]) - o[k]) * id[k], -1e37f, 1e37f);
        r.scale[k] = s;
        r.offset[k] = off;
        slack = max_f(slack, ((off < 0.0f ? -off : off) + 256.0f * (s < 0.0f ? -s : s)) * 4.76837158e-7f);  // 2^-21
    }
    r.slack = slack;
    return r;
}

/// Which slots of node `n` the ray meets within [t_min, t_max] (bit s: slot s; empty slots
/// never). Near planes are the low ones where the direction is positive, the high ones where
/// it is negative (chosen a word at a time).
GPURT_HD GPURT_INLINE std::uint32_t cwbvh_hit_slots(const CwbvhWords& n, const CwbvhNodeRay& r, const RayInv& inv,
                                                    float t_min, float t_max) {
    const float lo_bound = t_min + r.slack, hi_bound = t_max - r.slack, widen = 2.0f * r.slack;
    const bool nx = inv.inv_dir.x < 0.0f, ny = inv.inv_dir.y < 0.0f, nz = inv.inv_dir.z < 0.0f;
    std::uint32_t hits = 0;
#if GPURT_DEVICE_CODE
#pragma unroll
#endif
    for (int h = 0; h < 2; ++h) {
        const std::uint32_t near_x = nx ? n.w[14 + h] : n.w[8 + h], far_x = nx ? n.w[8 + h] : n.w[14 + h];
        const std::uint32_t near_y = ny ? n.w[16 + h] : n.w[10 + h], far_y = ny ? n.w[10 + h] : n.w[16 + h];
        const std::uint32_t near_z = nz ? n.w[18 + h] : n.w[12 + h], far_z = nz ? n.w[12 + h] : n.w[18 + h];
#if GPURT_DEVICE_CODE
#pragma unroll
#endif
        for (int j = 0; j < 4; ++j) {
            const float tnx = cwbvh_byte(near_x, j) * r.scale[0] + r.offset[0];
            const float tny = cwbvh_byte(near_y, j) * r.scale[1] + r.offset[1];
            const float tnz = cwbvh_byte(near_z, j) * r.scale[2] + r.offset[2];
            const float tfx = cwbvh_byte(far_x, j) * r.scale[0] + r.offset[0];
            const float tfy = cwbvh_byte(far_y, j) * r.scale[1] + r.offset[1];
            const float tfz = cwbvh_byte(far_z, j) * r.scale[2] + r.offset[2];
            // Widened by slack: max(enter − slack, t_min) <= min(exit + slack, t_max).
            const float enter = max_f(max_f(tnx, tny), max_f(tnz, lo_bound));
            const float exit = min_f(min_f(tfx, tfy), min_f(tfz, hi_bound));
            if (enter <= exit + widen) hits |= 1u << (4 * h + j);
        }
    }
    // Empty slots (meta byte 0) are never hit.
    const std::uint32_t m0 = n.w[6], m1 = n.w[7];
    std::uint32_t full = 0;
    for (int j = 0; j < 4; ++j) {
        full |= ((m0 >> (8 * j)) & 0xffu) != 0 ? 1u << j : 0u;
        full |= ((m1 >> (8 * j)) & 0xffu) != 0 ? 1u << (4 + j) : 0u;
    }
    return hits & full;
}

/// `mask` (8 bits) with bit s moved to bit s ^ x.
GPURT_HD GPURT_INLINE std::uint32_t cwbvh_permute(std::uint32_t mask, std::uint32_t x) {
    if (x & 1u) mask = ((mask & 0x55u) << 1) | ((mask >> 1) & 0x55u);
    if (x & 2u) mask = ((mask & 0x33u) << 2) | ((mask >> 2) & 0x33u);
    if (x & 4u) mask = ((mask & 0x0fu) << 4) | ((mask >> 4) & 0x0fu);
    return mask;
}

/// Walks `bvh` for `ray`, nearer children first by octant. For every leaf primitive whose
/// leaf box the ray meets within the current bound, calls leaf(index, t_max) (index into
/// bvh.prims); the callback returns the new bound, or a negative value to stop (any-hit).
/// A node's leaves are tested before its inner children are entered, nearest slot first.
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
        const CwbvhWords n = load_cwbvh_words(bvh.nodes + node);
        const CwbvhNodeRay nr = cwbvh_node_ray(n, inv);
        const std::uint32_t hit = cwbvh_hit_slots(n, nr, inv, ray.t_min, t_max);
        const std::uint32_t imask = n.w[3] >> 24;
        // This node's leaves first, the nearest slot first (the bound only shrinks).
        std::uint32_t leaves = cwbvh_permute(hit & ~imask, oct_inv);
        while (leaves != 0) {
            const int b = cwbvh_msb(leaves);
            leaves &= ~(1u << b);
            const std::uint32_t slot = static_cast<std::uint32_t>(b) ^ oct_inv;
            const std::uint32_t meta = (n.w[6 + (slot >> 2)] >> (8 * (slot & 3u))) & 0xffu;
            const std::uint32_t first = n.w[5] + (meta & 31u);
            const int count = popcount_u32(meta >> 5);
            for (int k = 0; k < count; ++k) {
                t_max = leaf(first + static_cast<std::uint32_t>(k), t_max);
                if (t_max < 0.0f) return true;
            }
        }
        std::uint32_t base = n.w[4], bits = (cwbvh_permute(hit & imask, oct_inv) << 24) | imask;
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
        node = base + static_cast<std::uint32_t>(popcount_u32(bits & 0xffu & ((1u << slot) - 1u)));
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
