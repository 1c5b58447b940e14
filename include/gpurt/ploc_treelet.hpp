#pragma once
/// \file ploc_treelet.hpp
/// Treelet restructuring of the PLOC tree (Karras and Aila, "Fast parallel construction of
/// high-quality bounding volume hierarchies", HPG 2013), after the rounds and before the
/// layout: bottom-up, every inner node with at least `treelet_min_prims` primitives below
/// takes the `treelet_leaves` subtrees under it that have the largest boxes (the treelet's
/// leaves), finds by dynamic programming over every subset of them the tree of the least SAH
/// cost over those leaves (each subset's collapse decided as in ploc_collapse), and rewrites
/// its inner nodes so. The root of a treelet keeps its id and its box; its inner nodes are
/// the ones that were there, in a new shape.
///
/// Each step is a function of one element, as in ploc.hpp: the host reference
/// (cpu/ploc_builder.hpp, ploc_treelets) runs ploc_treelet_optimize over the nodes in
/// post-order (children first); the GPU (cuda/bvh_build.cuh) walks up from the leaves, a
/// node taken by the second of its children's threads to arrive, and a warp shares each
/// treelet's subsets. A node's treelet depends only on its subtree, done before it on both
/// sides, so the trees are the same node for node.
#include "gpurt/ploc.hpp"

#include <cstdint>

namespace gpurt {

/// The most leaves a treelet takes (2⁷ subsets in the table).
constexpr int k_treelet_max_leaves = 7;
constexpr int k_treelet_subsets = 1 << k_treelet_max_leaves;

/// A value another GPU thread may have written in the same launch, read past the SM's L1
/// cache (which other SMs' stores do not reach): ld.global.cg on the device, a plain read on
/// the host.
template <class T>  // std::uint32_t or float
GPURT_HD GPURT_INLINE T ploc_fresh(const T* p) {
#if GPURT_DEVICE_CODE
    return __ldcg(p);
#else
    return *p;
#endif
}
GPURT_HD GPURT_INLINE Aabb ploc_fresh(const Aabb* p) {
    return Aabb{Vec3(ploc_fresh(&p->lo.x), ploc_fresh(&p->lo.y), ploc_fresh(&p->lo.z)),
                Vec3(ploc_fresh(&p->hi.x), ploc_fresh(&p->hi.y), ploc_fresh(&p->hi.z))};
}
GPURT_HD GPURT_INLINE PlocSubtree ploc_fresh(const PlocSubtree* p) {
    return PlocSubtree{ploc_fresh(&p->prims), ploc_fresh(&p->kept), ploc_fresh(&p->cost)};
}

/// A treelet: its leaves (ids as in PlocNodes: below leaf_count a primitive's leaf, else an
/// inner node) with their boxes, areas and, for an inner node, its children (read as it joins,
/// so that opening it reads only what lies below); and its inner nodes (inner node numbers,
/// the root first) with their children and boxes as they were.
struct PlocTreelet {
    std::uint32_t leaf[k_treelet_max_leaves];
    Aabb leaf_box[k_treelet_max_leaves];
    float leaf_area[k_treelet_max_leaves];
    std::uint32_t leaf_kids[k_treelet_max_leaves][2];
    std::uint32_t inner[k_treelet_max_leaves - 1];
    std::uint32_t inner_kids[k_treelet_max_leaves - 1][2];
    Aabb inner_box[k_treelet_max_leaves - 1];
    int leaves;
};

/// The dynamic programme's table for one treelet, indexed by subsets of its leaves (bit k:
/// leaf k): the leaves' boxes, each subset's half area, the collapse of its best tree, and
/// the part of it that goes left in that tree (the part with the lowest leaf).
struct PlocTreeletTable {
    Aabb leaf_box[k_treelet_max_leaves];
    float area[k_treelet_subsets];
    PlocSubtree sub[k_treelet_subsets];
    std::uint8_t left[k_treelet_subsets];
};

/// Id x's box: a primitive's leaf box, or an inner node's.
GPURT_HD GPURT_INLINE Aabb ploc_id_box(std::uint32_t x, std::uint32_t leaf_count, const PlocNodes& nodes,
                                       const Aabb* leaf_boxes) {
    return x < leaf_count ? leaf_boxes[x] : ploc_fresh(nodes.box + (x - leaf_count));
}

/// Id x as treelet t's leaf k: its box and, for an inner node, its children, all read at once.
GPURT_HD GPURT_INLINE void ploc_treelet_join(PlocTreelet& t, int k, std::uint32_t x, std::uint32_t leaf_count,
                                             const PlocNodes& nodes, const Aabb* leaf_boxes) {
    const bool inner = x >= leaf_count;
    const Aabb b = ploc_id_box(x, leaf_count, nodes, leaf_boxes);
    const std::uint32_t l = inner ? ploc_fresh(nodes.left + (x - leaf_count)) : 0u;
    const std::uint32_t r = inner ? ploc_fresh(nodes.right + (x - leaf_count)) : 0u;
    t.leaf[k] = x;
    t.leaf_box[k] = b;
    t.leaf_area[k] = ploc_half_area(b);
    t.leaf_kids[k][0] = l;
    t.leaf_kids[k][1] = r;
}

/// Inner node q's treelet, into `t`: starting from its two children, the leaf with the largest
/// box that is an inner node is replaced by its children until there are `max_leaves` leaves
/// or only primitives. Of equal boxes (copies) the one with more primitives below goes first,
/// so that a balanced tree's treelet is its top levels; then the earlier leaf.
GPURT_HD GPURT_INLINE void ploc_treelet_form(std::uint32_t q, std::uint32_t leaf_count, const PlocNodes& nodes,
                                             const Aabb* leaf_boxes, int max_leaves, PlocTreelet& t) {
    const std::uint32_t l = ploc_fresh(nodes.left + q), r = ploc_fresh(nodes.right + q);
    t.inner[0] = q;
    t.inner_kids[0][0] = l;
    t.inner_kids[0][1] = r;
    t.inner_box[0] = ploc_fresh(nodes.box + q);
    ploc_treelet_join(t, 0, l, leaf_count, nodes, leaf_boxes);
    ploc_treelet_join(t, 1, r, leaf_count, nodes, leaf_boxes);
    t.leaves = 2;
    int inners = 1;
    while (t.leaves < max_leaves) {
        int pick = -1;
        for (int k = 0; k < t.leaves; ++k) {
            if (t.leaf[k] < leaf_count) continue;
            if (pick < 0 || t.leaf_area[k] > t.leaf_area[pick] ||
                (t.leaf_area[k] == t.leaf_area[pick] && ploc_fresh(&nodes.sub[t.leaf[k] - leaf_count].prims) >
                                                            ploc_fresh(&nodes.sub[t.leaf[pick] - leaf_count].prims)))
                pick = k;
        }
        if (pick < 0) break;
        const std::uint32_t kl = t.leaf_kids[pick][0], kr = t.leaf_kids[pick][1];
        t.inner[inners] = t.leaf[pick] - leaf_count;
        t.inner_kids[inners][0] = kl;
        t.inner_kids[inners][1] = kr;
        t.inner_box[inners] = t.leaf_box[pick];
        ++inners;
        ploc_treelet_join(t, pick, kl, leaf_count, nodes, leaf_boxes);
        ploc_treelet_join(t, t.leaves, kr, leaf_count, nodes, leaf_boxes);
        ++t.leaves;
    }
}

/// Leaf k of treelet t into the table: its box, and as the one-leaf subset its area and collapse.
GPURT_HD GPURT_INLINE void ploc_treelet_leaf(int k, const PlocTreelet& t, std::uint32_t leaf_count,
                                             const PlocNodes& nodes, PlocTreeletTable& tab) {
    const std::uint32_t x = t.leaf[k];
    tab.leaf_box[k] = t.leaf_box[k];
    tab.area[1u << k] = t.leaf_area[k];
    tab.sub[1u << k] = x < leaf_count ? ploc_leaf_subtree(t.leaf_box[k]) : ploc_fresh(nodes.sub + (x - leaf_count));
}

/// The box around the leaves of subset s.
GPURT_HD GPURT_INLINE Aabb ploc_treelet_box(std::uint32_t s, const PlocTreeletTable& tab) {
    Aabb b = Aabb::empty();
    for (int k = 0; k < k_treelet_max_leaves; ++k)
        if (s & (1u << k)) b = ploc_union(b, tab.leaf_box[k]);
    return b;
}

/// Subset s's half area (s of two leaves or more; the leaves' own are ploc_treelet_leaf's).
GPURT_HD GPURT_INLINE void ploc_treelet_area(std::uint32_t s, PlocTreeletTable& tab) {
    tab.area[s] = ploc_half_area(ploc_treelet_box(s, tab));
}

/// Subset s's splits into two parts: each left part holds the lowest leaf, so there is one for
/// each subset of the other leaves but all of them.
GPURT_HD GPURT_INLINE std::uint32_t ploc_treelet_splits(std::uint32_t s) { return (1u << (popcount_u32(s) - 1)) - 1u; }

/// A split's node cost and its tie-break: the difference of its parts' primitive counts, then
/// its left part (`key` 0: none cheaper than infinity found).
struct PlocTreeletPick {
    float cost;
    std::uint64_t key;
};

/// The tie-break of subset s's split with left part l: of equal costs (copies of one box, say)
/// the most even split, so that such treelets stay balanced instead of becoming lists.
GPURT_HD GPURT_INLINE std::uint64_t ploc_treelet_key(std::uint32_t s, std::uint32_t l, const PlocTreeletTable& tab) {
    const std::uint32_t a = tab.sub[l].prims, b = tab.sub[s ^ l].prims;
    return (static_cast<std::uint64_t>(a > b ? a - b : b - a) << 8) | l;
}

/// The left part of a pick's split.
GPURT_HD GPURT_INLINE std::uint32_t ploc_treelet_left(const PlocTreeletPick& p) {
    return static_cast<std::uint32_t>(p.key & 0xffu);
}

/// The cheapest of subset s's splits number `first` to `end` − 1 (counted as their right
/// parts' subsets count up; ties: ploc_treelet_key), every smaller subset done. A node's cost
/// is its area times the traversal cost plus its parts' costs.
GPURT_HD GPURT_INLINE PlocTreeletPick ploc_treelet_best(std::uint32_t s, std::uint32_t first, std::uint32_t end,
                                                        const PlocTreeletTable& tab, const PlocOptions& opt) {
    const std::uint32_t low = s & (0u - s);
    const std::uint32_t rest = s ^ low;
    std::uint32_t u = 0;  // split `first`: its bits placed on those of the rest, low to high
    for (std::uint32_t bits = rest, j = first; bits != 0 && j != 0; bits &= bits - 1u, j >>= 1)
        if (j & 1u) u |= bits & (0u - bits);
    const float node = ploc_mul(opt.traversal_cost, tab.area[s]);
    PlocTreeletPick best{infinity_f(), 0u};
    for (std::uint32_t k = first; k < end; ++k) {
        const std::uint32_t l = low | u;
        const float c = ploc_add(ploc_add(node, tab.sub[l].cost), tab.sub[s ^ l].cost);
        if (c < best.cost || (c == best.cost && best.key != 0)) {
            const std::uint64_t key = ploc_treelet_key(s, l, tab);
            if (c < best.cost || key < best.key) {
                best.cost = c;
                best.key = key;
            }
        }
        u = (u - rest) & rest;  // the next subset of the rest
    }
    return best;
}

/// Whether pick a of a run of splits comes before pick b of another: it found one, and b did
/// not, or a's costs less, or as much with a lower tie-break.
GPURT_HD GPURT_INLINE bool ploc_treelet_before(const PlocTreeletPick& a, const PlocTreeletPick& b) {
    return a.key != 0 && (b.key == 0 || a.cost < b.cost || (a.cost == b.cost && a.key < b.key));
}

/// Subset s's best tree from the cheapest of all its splits (`pick`; none: the first split),
/// and its collapse. `root`: s is the whole tree's root, never a leaf.
GPURT_HD GPURT_INLINE void ploc_treelet_choose(std::uint32_t s, const PlocTreeletPick& pick, PlocTreeletTable& tab,
                                               const PlocOptions& opt, bool root) {
    const std::uint32_t left = pick.key != 0 ? ploc_treelet_left(pick) : (s & (0u - s));
    tab.left[s] = static_cast<std::uint8_t>(left);
    tab.sub[s] = ploc_collapse_area(tab.area[s], tab.sub[left], tab.sub[s ^ left], opt, root);
}

/// Subset s's best tree over all its splits (s of two leaves or more; every smaller subset done).
GPURT_HD GPURT_INLINE void ploc_treelet_split(std::uint32_t s, PlocTreeletTable& tab, const PlocOptions& opt,
                                              bool root) {
    ploc_treelet_choose(s, ploc_treelet_best(s, 0u, ploc_treelet_splits(s), tab, opt), tab, opt, root);
}

/// Treelet t rewritten as the table's best tree: its inner nodes, the root first, take the
/// subsets as a stack meets them (a node's left part gets the next id, then its right part);
/// each gets its children, box, collapse, and its children their parent.
GPURT_HD GPURT_INLINE void ploc_treelet_rebuild(const PlocTreelet& t, const PlocTreeletTable& tab,
                                                std::uint32_t leaf_count, const PlocNodes& nodes) {
    std::uint32_t set[k_treelet_max_leaves - 1];
    int node[k_treelet_max_leaves - 1];
    int depth = 0, next = 1;
    set[0] = (1u << t.leaves) - 1u;
    node[0] = 0;
    while (depth >= 0) {
        const std::uint32_t s = set[depth];
        const std::uint32_t q = t.inner[node[depth]];
        --depth;
        const std::uint32_t parts[2] = {tab.left[s], s ^ tab.left[s]};
        std::uint32_t ids[2];
        for (int c = 0; c < 2; ++c) {
            const std::uint32_t p = parts[c];
            if ((p & (p - 1u)) == 0) {  // one leaf
                int k = 0;
                while (!(p & (1u << k))) ++k;
                ids[c] = t.leaf[k];
            } else {
                ids[c] = leaf_count + t.inner[next];
                ++depth;
                set[depth] = p;
                node[depth] = next++;
            }
        }
        nodes.left[q] = ids[0];
        nodes.right[q] = ids[1];
        nodes.box[q] = ploc_treelet_box(s, tab);
        nodes.sub[q] = tab.sub[s];
        nodes.parent[ids[0]] = leaf_count + q;
        nodes.parent[ids[1]] = leaf_count + q;
    }
}

/// The least gain for which a treelet is rewritten: 1e-5 of its cost. Below it the costs of
/// two shapes differ by rounding alone (copies of one box give every shape the same cost), and
/// the shape the rounds made stays.
constexpr float k_treelet_min_gain = 1e-5f;

/// The collapse of each of treelet t's inner nodes in the shape it has now (`now[k]` for
/// t.inner[k]), from the table's leaves. An inner node's children are leaves of t or inner
/// nodes expanded after it, so counting down does children first.
GPURT_HD GPURT_INLINE void ploc_treelet_now(const PlocTreelet& t, const PlocTreeletTable& tab, std::uint32_t leaf_count,
                                            const PlocOptions& opt, PlocSubtree* now) {
    auto of = [&](std::uint32_t id) {
        for (int k = 0; k < t.leaves; ++k)
            if (t.leaf[k] == id) return tab.sub[1u << k];
        for (int k = 1; k < t.leaves - 1; ++k)
            if (leaf_count + t.inner[k] == id) return now[k];
        return PlocSubtree{};  // not reached: every child is one or the other
    };
    for (int k = t.leaves - 2; k >= 0; --k)
        now[k] = ploc_collapse(t.inner_box[k], of(t.inner_kids[k][0]), of(t.inner_kids[k][1]), opt,
                               t.inner[k] == leaf_count - 2u);
}

/// Treelet t done: rewritten as the table's best tree where that costs less by
/// k_treelet_min_gain, else kept in its shape with its inner nodes' collapses brought up to
/// date (the subtrees below them may have changed).
GPURT_HD GPURT_INLINE void ploc_treelet_commit(const PlocTreelet& t, const PlocTreeletTable& tab,
                                               std::uint32_t leaf_count, const PlocNodes& nodes,
                                               const PlocOptions& opt) {
    PlocSubtree now[k_treelet_max_leaves - 1] = {};
    ploc_treelet_now(t, tab, leaf_count, opt, now);
    const float best = tab.sub[(1u << t.leaves) - 1u].cost;
    if (best < ploc_mul(now[0].cost, 1.0f - k_treelet_min_gain)) {
        ploc_treelet_rebuild(t, tab, leaf_count, nodes);
        return;
    }
    for (int k = 0; k < t.leaves - 1; ++k) nodes.sub[t.inner[k]] = now[k];
}

/// Whether inner node q roots a treelet.
GPURT_HD GPURT_INLINE bool ploc_treelet_root(std::uint32_t q, const PlocNodes& nodes, const PlocOptions& opt) {
    return ploc_fresh(&nodes.sub[q].prims) >= static_cast<std::uint32_t>(opt.treelet_min_prims);
}

/// Inner node q's treelet restructured, its steps one after another (the host's way; the
/// GPU's shares them among a warp's threads). Every node below q must be done.
GPURT_HD GPURT_INLINE void ploc_treelet_optimize(std::uint32_t q, std::uint32_t leaf_count, const PlocNodes& nodes,
                                                 const Aabb* leaf_boxes, const PlocOptions& opt,
                                                 PlocTreeletTable& tab) {
    PlocTreelet t;
    ploc_treelet_form(q, leaf_count, nodes, leaf_boxes, opt.treelet_leaves, t);
    for (int k = 0; k < t.leaves; ++k) ploc_treelet_leaf(k, t, leaf_count, nodes, tab);
    const std::uint32_t all = (1u << t.leaves) - 1u;
    // A subset's parts are smaller numbers than itself: counting up does them first.
    for (std::uint32_t s = 3; s <= all; ++s) {
        if ((s & (s - 1u)) == 0) continue;
        ploc_treelet_area(s, tab);
        ploc_treelet_split(s, tab, opt, s == all && q == leaf_count - 2u);
    }
    ploc_treelet_commit(t, tab, leaf_count, nodes, opt);
}

}  // namespace gpurt
