#pragma once
/// \file cpu/wide_bvh.hpp
/// The host's 8-wide BVH (issue 16, part 3): collapsed from the binary tree of
/// cpu/bvh_builder.hpp (each wide node takes its binary node's two children and keeps
/// opening the inner child of largest surface area until it has eight, the collapse of
/// Wald et al., "Getting Rid of Packets", RT 2008, and of Embree's BVH8), boxes stored as
/// structure of arrays so one AVX2 step tests all eight, leaves the binary tree's leaf ranges
/// with their triangles regrouped four to a block for a 4-lane watertight test. Traversed
/// one ray at a time, nearest child first (cpu/wide_traverse.inc), with the instruction set
/// picked at run time (cpu/simd.hpp). Answers exactly what the binary traversal answers:
/// the same box test, and a leaf test that computes each triangle's edge functions and t
/// with the scalar test's operations in its order (no fused multiply-add), falling back to
/// the scalar test itself for a lane whose edge function is exactly zero. Host only.
#include "gpurt/bvh_arrays.hpp"

#if !defined(__CUDACC__)
#include "gpurt/cpu/simd.hpp"
#include "gpurt/intersect.hpp"
#include "gpurt/io/parallel_for.hpp"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

namespace gpurt {

constexpr int k_wide = 8;         ///< children per wide node
constexpr int k_block_lanes = 4;  ///< primitives per leaf block
/// Binary subtrees of at most this many primitives are collapsed as parts of their own, on
/// the threads of build_wide_bvh (a fixed size, so that the tree does not depend on them).
constexpr std::uint32_t k_wide_part_prims = 2048;

/// Eight child boxes (structure of arrays: box[axis * 2 + 0] the low planes of axis x, y or z,
/// box[axis * 2 + 1] the high ones) and references. A child is an inner node (count == 0,
/// child = wide node index) or a leaf (count = its number of blocks, child = its first block).
/// Unused lanes have the empty box (lo = +inf, hi = −inf), which no ray enters.
/// 256 bytes for up to 8 children: 32 a child, as in the binary node's 64 for two.
struct alignas(32) WideNode {
    float box[6][k_wide];
    std::int32_t child[k_wide];
    std::uint32_t count[k_wide];
};
static_assert(sizeof(WideNode) == 256, "WideNode is 256 bytes");

/// Up to four primitives of one leaf, in leaf order. Triangle lanes hold the vertices
/// (v[vertex * 3 + axis][lane]); sphere lanes are tested from leaf_prims[slot + lane].
struct alignas(16) LeafBlock {
    float v[9][k_block_lanes];
    std::uint32_t prim[k_block_lanes];  ///< Hit::prim of each lane
    std::uint32_t slot;                 ///< leaf slot (leaf_prims index) of lane 0
    std::uint32_t triangle_mask;        ///< bit i: lane i is a triangle
    std::uint32_t sphere_mask;          ///< bit i: lane i is a sphere
    std::uint32_t pad;
};
static_assert(sizeof(LeafBlock) == 176, "LeafBlock is 176 bytes");

/// The wide tree and the traversal chosen for it; built by build_wide_bvh.
struct WideBvh : HostTraversal {
    PodVector<WideNode> nodes;  ///< nodes[0] is the root
    PodVector<LeafBlock> blocks;
    SimdIsa isa = SimdIsa::scalar;
    int depth = 0;  ///< wide levels on the deepest path (the root alone: 1)
};

/// Bytes of a wide tree (nodes and leaf blocks).
inline std::size_t wide_bvh_bytes(const WideBvh& w) {
    return w.nodes.size() * sizeof(WideNode) + w.blocks.size() * sizeof(LeafBlock);
}

}  // namespace gpurt

// One copy of the traversal per instruction set, each in its own namespace.
#define GPURT_WIDE_ISA 0
#define GPURT_WIDE_NS wide_scalar
#include "gpurt/cpu/wide_traverse.inc"
#undef GPURT_WIDE_ISA
#undef GPURT_WIDE_NS
#if GPURT_SIMD_X86
#define GPURT_WIDE_ISA 1
#define GPURT_WIDE_NS wide_sse
#include "gpurt/cpu/wide_traverse.inc"
#undef GPURT_WIDE_ISA
#undef GPURT_WIDE_NS
// No "fma" in the target: the leaf test must round each product as the scalar test does.
#if defined(__clang__)  // clang has no `#pragma GCC target`; this attribute does the same
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif
#define GPURT_WIDE_ISA 2
#define GPURT_WIDE_NS wide_avx2
#include "gpurt/cpu/wide_traverse.inc"
#undef GPURT_WIDE_ISA
#undef GPURT_WIDE_NS
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
#endif

namespace gpurt {

namespace detail {

/// A child of a wide node while it is being formed: a binary child reference and its box.
struct WideChild {
    Aabb box;
    std::int32_t index;
    std::uint32_t count;  ///< 0: binary inner node `index`; else leaf slots [index, index + count)
};

/// Blocks of a leaf of `count` primitives.
inline std::uint32_t leaf_block_count(std::uint32_t count) { return (count + k_block_lanes - 1) / k_block_lanes; }

/// Writes the blocks of leaf slots [first, first + count) to out[0 .. leaf_block_count(count)).
inline void fill_leaf_blocks(const BvhView& bin, std::uint32_t first, std::uint32_t count, LeafBlock* out) {
    for (std::uint32_t s = 0; s < count; s += k_block_lanes) {
        LeafBlock b{};
        b.slot = first + s;
        for (int l = 0; l < k_block_lanes; ++l) {
            for (int k = 0; k < 9; ++k) b.v[k][l] = 0.0f;
            b.prim[l] = k_no_hit;
            if (s + l >= count) continue;
            const LeafPrim& p = bin.leaf_prims[first + s + l];
            b.prim[l] = p.prim;
            if (p.radius > 0.0f) {
                b.sphere_mask |= 1u << l;
                continue;
            }
            b.triangle_mask |= 1u << l;
            const Vec3* vs[3] = {&p.a, &p.b, &p.c};
            for (int vi = 0; vi < 3; ++vi) {
                for (int ax = 0; ax < 3; ++ax) b.v[vi * 3 + ax][l] = (*vs[vi])[ax];
            }
        }
        out[s / k_block_lanes] = b;
    }
}

}  // namespace detail

/// Collapses the binary tree `bin` (nodes, leaf_prims) into an 8-wide tree whose traversal
/// uses `isa` (the best the CPU has by default; throws std::invalid_argument if the CPU
/// lacks it). Leaves are the binary leaves. The top of the tree, down to the binary subtrees
/// of at most k_wide_part_prims primitives, is collapsed on this thread, depth first; those
/// subtrees then on up to `threads` threads (0: one a hardware thread, at most 16;
/// io/parallel_for.hpp), each depth first, counted and then written in place, laid out after
/// the top in the order the top met them. The split does not depend on the thread count, so neither does
/// the tree: the same bytes on 1 thread or 16 (tests/unit/test_wide_bvh.cpp).
inline std::shared_ptr<WideBvh> build_wide_bvh(const BvhView& bin, SimdIsa isa = best_simd_isa(), int threads = 0) {
    if (!simd_isa_supported(isa)) throw std::invalid_argument("build_wide_bvh: this CPU lacks the instruction set");
    auto w = std::make_shared<WideBvh>();
    w->isa = isa;
    switch (isa) {
#if GPURT_SIMD_X86
        case SimdIsa::avx2:
            w->closest = wide_avx2::closest;
            w->occluded = wide_avx2::occluded;
            w->transmittance = wide_avx2::transmittance;
            break;
        case SimdIsa::sse:
            w->closest = wide_sse::closest;
            w->occluded = wide_sse::occluded;
            w->transmittance = wide_sse::transmittance;
            break;
#endif
        default:
            w->closest = wide_scalar::closest;
            w->occluded = wide_scalar::occluded;
            w->transmittance = wide_scalar::transmittance;
            break;
    }
    if (bin.node_count == 0) return w;

    // Work list of (wide node to fill, binary node it stands for, its depth), last in first out,
    // so the wide nodes are laid out depth first like the binary ones.
    struct Task {
        std::uint32_t wide;
        std::int32_t binary;
        int depth;
    };
    // Subtrees of at most k_block_lanes primitives become one leaf: their slots are one
    // contiguous range of prim_order (the builder partitions in place; checked here), and one
    // 4-lane block tests them all at the cost of a single box. The binary tree's leaves are
    // mostly of one or two primitives (its SAH counts a box test as one triangle test).
    std::vector<std::uint32_t> sub_first(bin.node_count), sub_count(bin.node_count), sub_prims(bin.node_count);
    {
        std::vector<std::int32_t> order, stack{0};
        order.reserve(bin.node_count);
        while (!stack.empty()) {
            const std::int32_t i = stack.back();
            stack.pop_back();
            order.push_back(i);
            const BvhNode& n = bin.nodes[i];
            if (n.count0 == 0) stack.push_back(n.index0);
            if (n.count1 == 0) stack.push_back(n.index1);
        }
        constexpr std::uint32_t k_mixed = 0xFFFFFFFFu;  // not one contiguous range
        for (auto it = order.rbegin(); it != order.rend(); ++it) {
            const BvhNode& n = bin.nodes[*it];
            auto range = [&](std::int32_t index, std::uint32_t count, std::uint32_t& f, std::uint32_t& c) {
                f = count > 0 ? static_cast<std::uint32_t>(index) : sub_first[index];
                c = count > 0 ? count : sub_count[index];
            };
            std::uint32_t f0, c0, f1, c1;
            range(n.index0, n.count0, f0, c0);
            range(n.index1, n.count1, f1, c1);
            const bool ok = c0 != k_mixed && c1 != k_mixed && (f0 + c0 == f1 || f1 + c1 == f0);
            sub_prims[*it] =
                (n.count0 > 0 ? n.count0 : sub_prims[n.index0]) + (n.count1 > 0 ? n.count1 : sub_prims[n.index1]);
            sub_first[*it] = std::min(f0, f1);
            sub_count[*it] = ok ? c0 + c1 : k_mixed;
        }
    }
    auto child_of = [&](const Vec3& lo, const Vec3& hi, std::int32_t index, std::uint32_t count) {
        if (count == 0 && sub_count[index] <= static_cast<std::uint32_t>(k_block_lanes))
            return detail::WideChild{Aabb{lo, hi}, static_cast<std::int32_t>(sub_first[index]), sub_count[index]};
        return detail::WideChild{Aabb{lo, hi}, index, count};
    };

    // A part of the collapse: a subtree (or the top) from its root, depth first, its wide nodes
    // numbered from 0 (the root) and its leaf blocks from 0. Run twice: first to count them
    // (`nodes` null), then to write them where the counts put them in the tree: node k at
    // slot(k) (the root at `root_slot`, the others from `node_base` on), block b at
    // `block_base` + b. So the subtrees are laid out one after the other in the order the top
    // met them, each depth first, and written once, in place, by the threads.
    struct Part {
        std::uint32_t root_slot = 0;
        std::int32_t binary = 0;
        int root_depth = 1;
        std::size_t node_base = 1, block_base = 0;
        std::uint32_t nodes = 0, blocks = 0;  // counted
        int depth = 0;
    };
    // With `defer`, an inner child over at most k_wide_part_prims primitives is not collapsed
    // but given its slot; `rest`, when given, collects those (in child order) as new parts.
    auto collapse = [&](Part& p, bool defer, std::vector<Part>* rest, WideNode* nodes, LeafBlock* blocks) {
        auto slot = [&](std::uint32_t k) { return k == 0 ? std::size_t{p.root_slot} : p.node_base + k - 1; };
        std::vector<Task> todo{Task{0, p.binary, p.root_depth}};
        std::uint32_t node_count = 1, block_count = 0;
        while (!todo.empty()) {
            const Task task = todo.back();
            todo.pop_back();
            p.depth = std::max(p.depth, task.depth);
            const BvhNode& n = bin.nodes[task.binary];
            detail::WideChild kids[k_wide];
            int k = 0;
            kids[k++] = child_of(n.lo0, n.hi0, n.index0, n.count0);
            if (!bvh_leaf_twice(n)) kids[k++] = child_of(n.lo1, n.hi1, n.index1, n.count1);
            while (k < k_wide) {
                int open = -1;
                float best = -1.0f;
                for (int i = 0; i < k; ++i) {
                    if (kids[i].count == 0 && kids[i].box.half_area() > best) {
                        best = kids[i].box.half_area();
                        open = i;
                    }
                }
                if (open < 0) break;  // all leaves
                const BvhNode& c = bin.nodes[kids[open].index];
                kids[open] = child_of(c.lo0, c.hi0, c.index0, c.count0);
                kids[k++] = child_of(c.lo1, c.hi1, c.index1, c.count1);
            }
            WideNode out{};
            std::uint32_t local[k_wide] = {};
            for (int i = 0; i < k_wide; ++i) {
                const bool used = i < k;
                for (int ax = 0; ax < 3; ++ax) {
                    out.box[ax * 2 + 0][i] = used ? kids[i].box.lo[ax] : infinity_f();
                    out.box[ax * 2 + 1][i] = used ? kids[i].box.hi[ax] : -infinity_f();
                }
                out.child[i] = 0;
                out.count[i] = 0;
                if (!used || kids[i].count == 0) continue;
                const std::uint32_t nb = detail::leaf_block_count(kids[i].count);
                out.child[i] = static_cast<std::int32_t>(p.block_base + block_count);
                out.count[i] = nb;
                if (blocks)
                    detail::fill_leaf_blocks(bin, static_cast<std::uint32_t>(kids[i].index), kids[i].count,
                                             blocks + p.block_base + block_count);
                block_count += nb;
            }
            // Inner children get their slots now, in order; pushed in reverse so the first is
            // filled (and its own children placed) next.
            for (int i = 0; i < k; ++i) {
                if (kids[i].count != 0) continue;
                local[i] = node_count++;
                out.child[i] = static_cast<std::int32_t>(slot(local[i]));
            }
            // An inner child left to a part of its own (with `defer`), not collapsed here.
            const auto deferred = [&](int i) {
                return defer && kids[i].count == 0 && sub_prims[kids[i].index] <= k_wide_part_prims;
            };
            for (int i = 0; i < k && rest; ++i) {
                if (deferred(i)) {
                    Part q;
                    q.root_slot = static_cast<std::uint32_t>(out.child[i]);
                    q.binary = kids[i].index;
                    q.root_depth = task.depth + 1;
                    rest->push_back(q);
                }
            }
            for (int i = k - 1; i >= 0; --i) {
                if (kids[i].count == 0 && !deferred(i)) todo.push_back(Task{local[i], kids[i].index, task.depth + 1});
            }
            if (nodes) nodes[slot(task.wide)] = out;
        }
        p.nodes = node_count;
        p.blocks = block_count;
    };

    // The top on this thread, counted; then each subtree it left, counted on the threads; then
    // the top and the subtrees written at their places.
    const std::size_t bands = threads > 0 ? static_cast<std::size_t>(threads) : detail::parallel_bands(16, 1);
    Part top;
    std::vector<Part> parts;
    collapse(top, true, &parts, nullptr, nullptr);
    std::atomic<std::size_t> next{0};
    auto take = [&](auto&& job) {
        next = 0;
        detail::parallel_for_bands(parts.size(), std::min(bands, std::max<std::size_t>(parts.size(), 1)),
                                   [&](std::size_t, std::size_t, std::size_t) {
                                       for (;;) {  // the next subtree not yet taken
                                           const std::size_t j = next.fetch_add(1);
                                           if (j >= parts.size()) break;
                                           job(j);
                                       }
                                   });
    };
    take([&](std::size_t j) { collapse(parts[j], false, nullptr, nullptr, nullptr); });
    std::size_t node_count = top.nodes, block_count = top.blocks;
    int depth = top.depth;
    for (Part& q : parts) {
        q.node_base = node_count;
        q.block_base = block_count;
        node_count += q.nodes - 1;  // its root has its slot in the top
        block_count += q.blocks;
        depth = std::max(depth, q.depth);
    }
    w->nodes.resize(node_count);
    w->blocks.resize(block_count);
    w->depth = depth;
    collapse(top, true, nullptr, w->nodes.data(), w->blocks.data());
    take([&](std::size_t j) { collapse(parts[j], false, nullptr, w->nodes.data(), w->blocks.data()); });
    // The traversal's stack holds seven entries a level (cpu/wide_traverse.inc).
    if (w->depth > k_bvh_max_depth) throw std::length_error("build_wide_bvh: tree deeper than k_bvh_max_depth");
    return w;
}

/// Gives `bvh` a wide tree over its own leaves: closest_hit, occluded and transmittance on
/// the host then trace it (the GPU keeps the binary nodes). `isa` as for build_wide_bvh.
inline void attach_wide_bvh(Bvh& bvh, SimdIsa isa = best_simd_isa()) {
    bvh.host.reset();
    bvh.host = build_wide_bvh(bvh.view(), isa);
}

}  // namespace gpurt
#endif  // !__CUDACC__
