#pragma once
/// \file ploc.hpp
/// The steps of PLOC, parallel locally-ordered clustering (Meister and Bittner, TVCG 2018),
/// each written once as a function of one element: the host reference builder
/// (cpu/ploc_builder.hpp) calls them in loops, the GPU builder (cuda/bvh_build.cuh) in
/// kernels, so that both make the same tree, node for node.
///
/// The build: every sphere and triangle is a cluster; clusters are sorted by the 30-bit
/// Morton code of their box centre within the centres' bounds; then, until one cluster is
/// left, each cluster finds its nearest neighbour among the `radius` clusters on either side
/// in that order (nearest: the smallest box around both), and every pair of mutual nearest
/// neighbours becomes one inner node, kept at the lower position. The inner nodes come out
/// children before parents (a treelet pass, ploc_treelet.hpp, may reshape them after); the
/// node layout of bvh.hpp stores them depth first (the root first).
///
/// Sameness on both sides: only min, max, subtraction, division and products rounded one by
/// one (no fused multiply-add, which nvcc would otherwise make of a·b + c·d), and ties broken
/// by position, so no floating-point decision can differ between host and device.
#include "gpurt/aabb.hpp"
#include "gpurt/bvh.hpp"
#include "gpurt/scene_view.hpp"

#include <cstdint>

namespace gpurt {

/// Clusters searched on either side of each one. The paper's choice is 16; after the
/// collapse into leaves of up to 8 (PlocOptions) radius 4 made trees of the same SAH cost on
/// the bunny and the dragon (1.096 and 1.109 of the host's binned-SAH tree, against 1.113 and
/// 1.110 at 16) that traced as fast, built in 0.68 of the time (docs/performance.md, "The GPU
/// build's search radius").
constexpr int k_ploc_radius = 4;

/// a·b and a + b rounded on their own (never contracted into a fused multiply-add).
GPURT_HD GPURT_INLINE float ploc_mul(float a, float b) {
#if GPURT_DEVICE_CODE
    return __fmul_rn(a, b);
#else
    return a * b;  // g++ in ISO mode does not contract
#endif
}
GPURT_HD GPURT_INLINE float ploc_add(float a, float b) {
#if GPURT_DEVICE_CODE
    return __fadd_rn(a, b);
#else
    return a + b;
#endif
}

/// The smallest box around both.
GPURT_HD GPURT_INLINE Aabb ploc_union(const Aabb& a, const Aabb& b) {
    return Aabb{min_v(a.lo, b.lo), max_v(a.hi, b.hi)};
}

/// Half the surface area of `b`, the distance of PLOC (the same on host and device).
GPURT_HD GPURT_INLINE float ploc_half_area(const Aabb& b) {
    const float ex = b.hi.x - b.lo.x, ey = b.hi.y - b.lo.y, ez = b.hi.z - b.lo.z;
    return ploc_add(ploc_add(ploc_mul(ex, ey), ploc_mul(ey, ez)), ploc_mul(ez, ex));
}

/// Number of build primitives of `scene`: its spheres, then its triangles (Hit::prim order).
/// Format 1.3 shapes are not built here (the host builder takes them).
GPURT_HD GPURT_INLINE std::uint32_t ploc_prim_count(const SceneView& scene) {
    return scene.sphere_count + scene.triangle_count;
}

/// The 10 bits of v spread to every third bit.
GPURT_HD GPURT_INLINE std::uint32_t ploc_spread_bits(std::uint32_t v) {
    v &= 0x3ffu;
    v = (v | (v << 16)) & 0x030000ffu;
    v = (v | (v << 8)) & 0x0300f00fu;
    v = (v | (v << 4)) & 0x030c30c3u;
    v = (v | (v << 2)) & 0x09249249u;
    return v;
}

/// One axis of a centre on a 1024-step grid over [lo, hi] (0 where the bounds are flat).
GPURT_HD GPURT_INLINE std::uint32_t ploc_grid(float c, float lo, float hi) {
    const float ext = hi - lo;
    if (!(ext > 0.0f)) return 0;
    const float q = (c - lo) / ext * 1024.0f;  // the division is correctly rounded on both sides
    if (!(q > 0.0f)) return 0;
    return q >= 1023.0f ? 1023u : static_cast<std::uint32_t>(q);
}

/// The 30-bit Morton code of `box`'s centre within `centres` (the bounds of every centre).
GPURT_HD GPURT_INLINE std::uint32_t ploc_morton(const Aabb& box, const Aabb& centres) {
    const Vec3 c = box.center();
    return (ploc_spread_bits(ploc_grid(c.x, centres.lo.x, centres.hi.x)) << 2) |
           (ploc_spread_bits(ploc_grid(c.y, centres.lo.y, centres.hi.y)) << 1) |
           ploc_spread_bits(ploc_grid(c.z, centres.lo.z, centres.hi.z));
}

/// Cluster i's nearest neighbour among clusters [i − radius, i + radius] of `n` (boxes in
/// cluster order): the one whose union with i has the smallest half area. Equal areas (copies
/// of one primitive) go to the nearer position, then to the pair whose lower position is
/// even, then to the lower one. That orders all pairs by (area, gap, parity, lower position),
/// a total order, so the least pair of all is mutual and every round merges at least once;
/// and n copies of one primitive pair up as (0,1), (2,3), ... into a balanced tree (by lower
/// position alone they made a list, one merge a round). `boxes[j]` is cluster j's box:
/// an array, or a window of one held in the GPU's shared memory (PlocWindow).
template <class Boxes>
GPURT_HD GPURT_INLINE std::uint32_t ploc_nearest(std::uint32_t i, std::uint32_t n, const Boxes& boxes, int radius) {
    const std::uint32_t r = static_cast<std::uint32_t>(radius);
    const std::uint32_t first = i > r ? i - r : 0u;
    const std::uint32_t end = n - i > r ? i + r + 1u : n;
    const Aabb bi = boxes[i];
    std::uint32_t best_j = first == i ? i + 1u : first;  // any candidate (n >= 2), should all areas be NaN
    float best = infinity_f();
    std::uint32_t best_gap = 0xffffffffu, best_low = 0xffffffffu;
    for (std::uint32_t j = first; j < end; ++j) {
        if (j == i) continue;
        const float d = ploc_half_area(ploc_union(bi, boxes[j]));
        const std::uint32_t gap = j < i ? i - j : j - i, low = j < i ? j : i;
        const bool wins =
            d < best ||
            (d == best && (gap < best_gap || (gap == best_gap && ((low & 1u) < (best_low & 1u) ||
                                                                  ((low & 1u) == (best_low & 1u) && low < best_low)))));
        if (wins) {
            best = d;
            best_j = j;
            best_gap = gap;
            best_low = low;
        }
    }
    return best_j;
}

/// A stretch of an array that starts at position `first` of the whole, indexed by positions in
/// the whole (the GPU builder keeps the boxes and neighbours around a tile in shared memory).
template <class T>
struct PlocWindow {
    const T* data;
    std::uint32_t first;
    GPURT_HD GPURT_INLINE const T& operator[](std::uint32_t k) const { return data[k - first]; }
};

/// Cluster i's part in a round, packed for one prefix sum: bit 0..31 "stays a cluster"
/// (it is kept, or the new node of its pair is kept in its place), bit 32..63 "makes a node".
/// `nearest` as ploc_nearest's results: an array or a PlocWindow.
template <class Nearest>
GPURT_HD GPURT_INLINE std::uint64_t ploc_flags(std::uint32_t i, const Nearest& nearest) {
    const std::uint32_t j = nearest[i];
    const bool mutual = j != i && nearest[j] == i;
    const std::uint64_t keep = (mutual && j < i) ? 0u : 1u;  // merged into the lower one
    const std::uint64_t make = (mutual && i < j) ? 1u : 0u;
    return keep | (make << 32);
}

/// What the collapse knows of an inner node once both children are done (children first).
struct PlocSubtree {
    std::uint32_t prims;  ///< primitives below
    std::uint32_t kept;   ///< inner nodes below and itself that stay nodes (0: it is a leaf)
    float cost;           ///< SAH cost of the cheaper of leaf and node, times the node's area
};

/// The inner nodes as the build makes them (children first, until a treelet pass reshapes
/// them; the root stays the last): child ids below `leaf_count`
/// are leaves (sorted position), others inner node id − leaf_count; each one's collapse, and
/// per id (leaves and inner nodes) the inner node above.
struct PlocNodes {
    std::uint32_t* left;
    std::uint32_t* right;
    Aabb* box;
    PlocSubtree* sub;
    std::uint32_t* parent;
};

/// Options of a PLOC build (the host reference and the device builder take the same).
struct PlocOptions {
    int radius = k_ploc_radius;   ///< neighbours searched on either side (1 .. 256)
    int max_leaf_size = 8;        ///< subtrees of up to this many primitives may become one leaf (1 .. 64)
    float traversal_cost = 1.0f;  ///< SAH cost of a node visit against one primitive test
    /// Treelet restructuring after the rounds (ploc_treelet.hpp): passes over the tree (0: none),
    /// the leaves of a treelet (3 .. 7), and the primitives a node needs below it to root one.
    int treelet_passes = 0;
    int treelet_leaves = 7;
    int treelet_min_prims = 8;
};

/// A leaf's part in the collapse: one primitive, no node, the cost of one test.
GPURT_HD GPURT_INLINE PlocSubtree ploc_leaf_subtree(const Aabb& box) {
    return PlocSubtree{1u, 0u, ploc_half_area(box)};
}

/// Inner node q of half area `area` from its children: a leaf of all its primitives where
/// there are at most max_leaf_size and the SAH says a leaf is no dearer than a node; a node
/// otherwise. `root` never becomes a leaf (the traversal starts at a node).
GPURT_HD GPURT_INLINE PlocSubtree ploc_collapse_area(float area, const PlocSubtree& l, const PlocSubtree& r,
                                                     const PlocOptions& opt, bool root) {
    const std::uint32_t prims = l.prims + r.prims;
    const float as_node = ploc_add(ploc_add(ploc_mul(opt.traversal_cost, area), l.cost), r.cost);
    const float as_leaf = ploc_mul(static_cast<float>(prims), area);
    if (!root && prims <= static_cast<std::uint32_t>(opt.max_leaf_size) && as_leaf <= as_node)
        return PlocSubtree{prims, 0u, as_leaf};
    return PlocSubtree{prims, 1u + l.kept + r.kept, as_node};
}

/// ploc_collapse_area for a node of box `box`.
GPURT_HD GPURT_INLINE PlocSubtree ploc_collapse(const Aabb& box, const PlocSubtree& l, const PlocSubtree& r,
                                                const PlocOptions& opt, bool root) {
    return ploc_collapse_area(ploc_half_area(box), l, r, opt, root);
}

/// Cluster i's step of a round, given its flags `f` (ploc_flags), its neighbour `j` and the
/// exclusive prefix sum `scan_i` of the flags before it: writes it, or the node it makes with
/// j, at its place in the next round's arrays. A new node's collapse (ploc_collapse) is
/// decided here: its children are done, made in earlier rounds. `made` counts the inner nodes
/// of the rounds before. `boxes` as in ploc_nearest.
template <class Boxes>
GPURT_HD GPURT_INLINE void ploc_merge_at(std::uint32_t i, std::uint32_t j, std::uint64_t f, std::uint64_t scan_i,
                                         const std::uint32_t* ids, const Boxes& boxes, std::uint32_t* next_ids,
                                         Aabb* next_boxes, const PlocNodes& nodes, std::uint32_t leaf_count,
                                         std::uint32_t made, const PlocOptions& opt) {
    if ((f & 1u) == 0) return;
    const std::uint32_t at = static_cast<std::uint32_t>(scan_i & 0xffffffffu);
    if ((f >> 32) != 0) {
        const std::uint32_t k = made + static_cast<std::uint32_t>(scan_i >> 32);
        const Aabb bi = boxes[i], bj = boxes[j];
        const Aabb b = ploc_union(bi, bj);
        const std::uint32_t a = ids[i], c = ids[j];
        nodes.left[k] = a;
        nodes.right[k] = c;
        nodes.box[k] = b;
        const PlocSubtree sa = a < leaf_count ? ploc_leaf_subtree(bi) : nodes.sub[a - leaf_count];
        const PlocSubtree sc = c < leaf_count ? ploc_leaf_subtree(bj) : nodes.sub[c - leaf_count];
        nodes.sub[k] = ploc_collapse(b, sa, sc, opt, k == leaf_count - 2);
        nodes.parent[a] = leaf_count + k;
        nodes.parent[c] = leaf_count + k;
        next_ids[at] = leaf_count + k;
        next_boxes[at] = b;
    } else {
        next_ids[at] = ids[i];
        next_boxes[at] = boxes[i];
    }
}

/// ploc_merge_at with the flags, the neighbour and the prefix sum read from full arrays.
GPURT_HD GPURT_INLINE void ploc_merge(std::uint32_t i, const std::uint32_t* nearest, const std::uint64_t* scan,
                                      const std::uint32_t* ids, const Aabb* boxes, std::uint32_t* next_ids,
                                      Aabb* next_boxes, const PlocNodes& nodes, std::uint32_t leaf_count,
                                      std::uint32_t made, const PlocOptions& opt) {
    ploc_merge_at(i, nearest[i], ploc_flags(i, nearest), scan[i], ids, boxes, next_ids, next_boxes, nodes, leaf_count,
                  made, opt);
}

/// Where id x (a leaf below leaf_count, else an inner node) lands in the layout: `first`, its
/// first leaf slot (the leaves of every subtree are contiguous, depth first, left before
/// right); `index`, its node's place in depth-first order among the nodes that are kept (the
/// root 0); `kept`, whether it is such a node (an inner node with no collapsed node at or
/// above it); `depth`, the kept nodes above it (for a leaf, the levels of inner nodes over
/// the leaf that holds it).
struct PlocPlace {
    std::uint32_t first;
    std::uint32_t index;
    bool kept;
    int depth;
};

/// Inner node x's place (x ≥ leaf_count), found by a walk to the root: each node above adds
/// itself to the index and, where the walk comes up from its right child, the left child's
/// leaves and kept nodes; a collapsed node above makes everything below it one leaf.
GPURT_HD GPURT_INLINE PlocPlace ploc_place(std::uint32_t x, std::uint32_t leaf_count, const PlocNodes& nodes) {
    const std::uint32_t root = 2u * leaf_count - 2u;
    PlocPlace p{0u, 0u, nodes.sub[x - leaf_count].kept > 0, 0};
    std::uint32_t id = x;
    while (id != root) {
        const std::uint32_t up = nodes.parent[id];
        const std::uint32_t q = up - leaf_count;
        if (nodes.sub[q].kept == 0) {  // inside a collapsed subtree: what lies below is one leaf
            p.kept = false;
            p.depth = 0;
        } else {
            ++p.depth;
        }
        p.index += 1u;  // the parent comes first
        if (nodes.right[q] == id) {
            const std::uint32_t left = nodes.left[q];
            p.first += left < leaf_count ? 1u : nodes.sub[left - leaf_count].prims;
            p.index += left < leaf_count ? 0u : nodes.sub[left - leaf_count].kept;
        }
        id = up;
    }
    return p;
}

/// The places of inner node q's two children (left, right), from q's own place `p`.
GPURT_HD GPURT_INLINE void ploc_child_places(std::uint32_t q, const PlocPlace& p, std::uint32_t leaf_count,
                                             const PlocNodes& nodes, PlocPlace* kids) {
    const std::uint32_t l = nodes.left[q], r = nodes.right[q];
    const PlocSubtree* sub = nodes.sub;
    const bool l_node = l >= leaf_count && sub[l - leaf_count].kept > 0;
    const bool r_node = r >= leaf_count && sub[r - leaf_count].kept > 0;
    const std::uint32_t l_prims = l < leaf_count ? 1u : sub[l - leaf_count].prims;
    const std::uint32_t l_kept = l < leaf_count ? 0u : sub[l - leaf_count].kept;
    const int depth = p.depth + (p.kept ? 1 : 0);  // below a collapsed node the levels are one leaf
    kids[0] = PlocPlace{p.first, p.index + 1u, p.kept && l_node, depth};  // the parent comes first
    kids[1] = PlocPlace{p.first + l_prims, p.index + 1u + l_kept, p.kept && r_node, depth};
}

/// The layout node of kept inner node q (bvh.hpp: both children's boxes and references; a
/// collapsed child is a leaf of its primitives, at its first slot), given its children's places.
GPURT_HD GPURT_INLINE BvhNode ploc_layout_node(std::uint32_t q, std::uint32_t leaf_count, const PlocNodes& nodes,
                                               const PlocPlace* kids, const Aabb* leaf_boxes) {
    auto child = [&](std::uint32_t id, const PlocPlace& at, Vec3& lo, Vec3& hi, std::int32_t& index,
                     std::uint32_t& count) {
        const Aabb b = id < leaf_count ? leaf_boxes[id] : nodes.box[id - leaf_count];
        lo = b.lo;
        hi = b.hi;
        if (id < leaf_count) {
            index = static_cast<std::int32_t>(at.first);
            count = 1;
        } else if (nodes.sub[id - leaf_count].kept == 0) {
            index = static_cast<std::int32_t>(at.first);
            count = nodes.sub[id - leaf_count].prims;
        } else {
            index = static_cast<std::int32_t>(at.index);
            count = 0;
        }
    };
    BvhNode n{};
    child(nodes.left[q], kids[0], n.lo0, n.hi0, n.index0, n.count0);
    child(nodes.right[q], kids[1], n.lo1, n.hi1, n.index1, n.count1);
    return n;
}

/// Where the layout goes: bvh.hpp's nodes, and per leaf slot the primitive and its record.
struct PlocLayout {
    BvhNode* nodes;
    std::uint32_t* prim_order;
    LeafPrim* leaf_prims;
};

/// Inner node q's part of the layout, independent of every other node's (so in any order, all
/// at once on the GPU): its place (ploc_place), its layout node if it is kept, and its leaf
/// children at their slots (`sorted`: the primitive at each sorted position). Returns the
/// deepest of those leaves' depths (0 if none).
GPURT_HD GPURT_INLINE int ploc_emit(std::uint32_t q, std::uint32_t leaf_count, const PlocNodes& nodes,
                                    const Aabb* leaf_boxes, const std::uint32_t* sorted, const SceneView& scene,
                                    const PlocLayout& out) {
    const PlocPlace p = ploc_place(leaf_count + q, leaf_count, nodes);
    PlocPlace kids[2];
    ploc_child_places(q, p, leaf_count, nodes, kids);
    if (p.kept) out.nodes[p.index] = ploc_layout_node(q, leaf_count, nodes, kids, leaf_boxes);
    int depth = 0;
    const std::uint32_t ids[2] = {nodes.left[q], nodes.right[q]};
    for (int c = 0; c < 2; ++c) {
        if (ids[c] >= leaf_count) continue;
        out.prim_order[kids[c].first] = sorted[ids[c]];
        out.leaf_prims[kids[c].first] = sphere_triangle_leaf(scene, sorted[ids[c]]);
        depth = kids[c].depth > depth ? kids[c].depth : depth;
    }
    return depth;
}

}  // namespace gpurt
