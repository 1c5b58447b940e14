#pragma once
/// \file cpu/ploc_builder.hpp
/// The host reference of the GPU BVH builder (cuda/bvh_build.cuh): PLOC (ploc.hpp) in plain
/// loops, one thread, the same steps in the same order, so its tree is the one the device
/// must make, node for node. The host renders with the binned-SAH tree of cpu/bvh_builder.hpp;
/// this one exists for the tests and as the readable statement of the algorithm.
#include "gpurt/bvh_arrays.hpp"
#include "gpurt/error.hpp"
#include "gpurt/ploc.hpp"
#include "gpurt/ploc_treelet.hpp"

#include <algorithm>
#include <numeric>
#include <string>
#include <vector>

namespace gpurt {

/// Throws UsageError unless `opt` lies in the ranges PlocOptions gives.
inline void check_ploc_options(const PlocOptions& opt) {
    if (opt.radius < 1 || opt.radius > 256) GPURT_THROW(UsageError, "PLOC radius must lie in 1..256");
    if (opt.max_leaf_size < 1 || opt.max_leaf_size > 64) GPURT_THROW(UsageError, "PLOC leaf size must lie in 1..64");
    if (!(opt.traversal_cost > 0.0f && opt.traversal_cost < 1e6f))
        GPURT_THROW(UsageError, "PLOC traversal cost must be positive and finite");
    if (opt.treelet_passes < 0 || opt.treelet_passes > 16) GPURT_THROW(UsageError, "treelet passes must lie in 0..16");
    if (opt.treelet_leaves < 3 || opt.treelet_leaves > k_treelet_max_leaves)
        GPURT_THROW(UsageError, "treelet leaves must lie in 3..7");
    if (opt.treelet_min_prims < 2) GPURT_THROW(UsageError, "a treelet root needs at least 2 primitives below it");
}

/// Every inner node with enough primitives below (ploc_treelet_root) restructured, children
/// before parents, `opt.treelet_passes` times. The order of a pass is the tree's post-order as
/// the pass starts: a node's treelet only reshapes its own subtree, so the nodes below it stay
/// the same set, all done before it.
inline void ploc_treelets(std::uint32_t leaf_count, const PlocNodes& nodes, const Aabb* leaf_boxes,
                          const PlocOptions& opt) {
    if (leaf_count < 2) return;
    PlocTreeletTable tab{};
    std::vector<std::uint32_t> order, stack;
    order.reserve(leaf_count - 1);
    for (int pass = 0; pass < opt.treelet_passes; ++pass) {
        order.clear();
        stack.assign(1, leaf_count - 2);  // the root; pushed children come out right before left
        while (!stack.empty()) {
            const std::uint32_t q = stack.back();
            stack.pop_back();
            order.push_back(q);
            for (const std::uint32_t c : {nodes.left[q], nodes.right[q]})
                if (c >= leaf_count) stack.push_back(c - leaf_count);
        }
        // `order` has every parent before its children: backwards it has them after.
        for (auto it = order.rbegin(); it != order.rend(); ++it)
            if (ploc_treelet_root(*it, nodes, opt)) ploc_treelet_optimize(*it, leaf_count, nodes, leaf_boxes, opt, tab);
    }
}

/// The PLOC tree over the spheres and triangles of `scene` (host arrays), small subtrees
/// collapsed into leaves by the SAH. Throws UsageError for a scene with format 1.3 shapes
/// (cpu/bvh_builder.hpp builds those) or options out of range, and Error if the tree is
/// deeper than the traversal's stack (k_bvh_max_depth).
inline Bvh build_bvh_ploc(const SceneView& scene, const PlocOptions& opt = {}) {
    if (scene.top_shape_count > 0) GPURT_THROW(UsageError, "the PLOC builder takes spheres and triangles only");
    check_ploc_options(opt);
    Bvh bvh;
    const std::uint32_t n = ploc_prim_count(scene);
    if (n == 0) return bvh;

    // Boxes, the bounds of their centres, Morton codes, the stable sort.
    std::vector<Aabb> prim_box(n);
    Aabb centres = Aabb::empty();
    for (std::uint32_t i = 0; i < n; ++i) {
        prim_box[i] = sphere_triangle_box(scene, i);
        centres.extend(prim_box[i].center());
    }
    std::vector<std::uint32_t> code(n);
    for (std::uint32_t i = 0; i < n; ++i) code[i] = ploc_morton(prim_box[i], centres);
    std::vector<std::uint32_t> sorted(n);
    std::iota(sorted.begin(), sorted.end(), 0u);
    std::stable_sort(sorted.begin(), sorted.end(), [&](std::uint32_t a, std::uint32_t b) { return code[a] < code[b]; });
    std::vector<Aabb> leaf_box(n);
    for (std::uint32_t s = 0; s < n; ++s) leaf_box[s] = prim_box[sorted[s]];
    bvh.prim_order.resize(n);
    bvh.leaf_prims.resize(n);
    if (n == 1) {  // bvh.hpp: a one-primitive root holds the same leaf twice
        bvh.prim_order[0] = 0;
        bvh.leaf_prims[0] = sphere_triangle_leaf(scene, 0);
        BvhNode root{};
        root.lo0 = root.lo1 = leaf_box[0].lo;
        root.hi0 = root.hi1 = leaf_box[0].hi;
        root.count0 = root.count1 = 1;
        bvh.nodes.push_back(root);
        bvh.depth = 1;
        return bvh;
    }

    // Rounds of nearest neighbours and merges until one cluster is left; each new node's
    // collapse is decided as it is made.
    const std::uint32_t inner = n - 1;
    std::vector<std::uint32_t> left(inner), right(inner), parent(2 * n - 1);
    std::vector<Aabb> node_box(inner);
    std::vector<PlocSubtree> sub(inner);
    const PlocNodes nodes{left.data(), right.data(), node_box.data(), sub.data(), parent.data()};
    std::vector<std::uint32_t> ids(n), next_ids(n), nearest(n);
    std::iota(ids.begin(), ids.end(), 0u);
    std::vector<Aabb> boxes = leaf_box, next_boxes(n);
    std::vector<std::uint64_t> scan(n + 1);
    std::uint32_t count = n, made = 0;
    while (count > 1) {
        for (std::uint32_t i = 0; i < count; ++i) nearest[i] = ploc_nearest(i, count, boxes.data(), opt.radius);
        std::uint64_t sum = 0;
        for (std::uint32_t i = 0; i < count; ++i) {
            scan[i] = sum;
            sum += ploc_flags(i, nearest.data());
        }
        for (std::uint32_t i = 0; i < count; ++i)
            ploc_merge(i, nearest.data(), scan.data(), ids.data(), boxes.data(), next_ids.data(), next_boxes.data(),
                       nodes, n, made, opt);
        const auto next = static_cast<std::uint32_t>(sum & 0xffffffffu);
        if (next >= count) GPURT_THROW(Error, "PLOC round merged nothing (" + std::to_string(count) + " clusters)");
        count = next;
        made += static_cast<std::uint32_t>(sum >> 32);
        ids.swap(next_ids);
        boxes.swap(next_boxes);
    }

    ploc_treelets(n, nodes, leaf_box.data(), opt);

    // The layout: each node's place, the kept nodes, the leaves at their slots.
    bvh.nodes.resize(sub[inner - 1].kept);
    const PlocLayout out{bvh.nodes.data(), bvh.prim_order.data(), bvh.leaf_prims.data()};
    for (std::uint32_t q = 0; q < inner; ++q)
        bvh.depth = std::max(bvh.depth, ploc_emit(q, n, nodes, leaf_box.data(), sorted.data(), scene, out));
    if (bvh.depth > k_bvh_max_depth)
        GPURT_THROW(Error, "PLOC tree of depth " + std::to_string(bvh.depth) + " exceeds the traversal's " +
                               std::to_string(k_bvh_max_depth) + " levels");
    return bvh;
}

}  // namespace gpurt
