#pragma once
/// \file cpu/cwbvh_builder.hpp
/// The compressed 8-wide BVH (cwbvh.hpp) made from a binary tree (cpu/bvh_builder.hpp's, or the
/// GPU builder's brought back): each wide node takes a binary node's two children and opens
/// the largest inner one (by surface) while the children fit in 8 slots; leaves of more than
/// three primitives are cut into pieces of three, each with its own box. Children then go to
/// slots by direction (the paper's greedy assignment), and the boxes are quantized to the
/// node's grid and checked in float. Deterministic; host only.
#include "gpurt/bvh_arrays.hpp"
#include "gpurt/cwbvh.hpp"
#include "gpurt/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace gpurt {

/// An owning compressed wide BVH; view() hands the tracer plain pointers into it.
struct Cwbvh {
    PodVector<CwbvhNode> nodes;
    PodVector<LeafPrim> prims;
    int depth = 0;  ///< levels of wide nodes on the deepest path

    CwbvhView view() const {
        return CwbvhView{nodes.data(), prims.data(), static_cast<std::uint32_t>(nodes.size()),
                         static_cast<std::uint32_t>(prims.size())};
    }
};

namespace detail {

/// A child of a wide node as the collapse sees it: a binary inner node, or a leaf range.
struct WideEntry {
    bool inner;
    std::uint32_t index;  ///< binary node index (inner) or first leaf slot
    std::uint32_t count;  ///< primitives (leaf)
    Aabb box;
};

inline int wide_slots(const WideEntry& e) { return e.inner ? 1 : static_cast<int>((e.count + 2) / 3); }

inline void binary_children(const Bvh& bvh, std::uint32_t node, WideEntry out[2]) {
    const BvhNode& n = bvh.nodes[node];
    out[0] = WideEntry{n.count0 == 0, static_cast<std::uint32_t>(n.index0), n.count0, Aabb{n.lo0, n.hi0}};
    out[1] = WideEntry{n.count1 == 0, static_cast<std::uint32_t>(n.index1), n.count1, Aabb{n.lo1, n.hi1}};
}

/// Box of a leaf primitive (a shape's is not in its record: the leaf's box stands for it).
inline Aabb leaf_prim_box(const LeafPrim& p, const Aabb& leaf_box) {
    if (p.radius > 0.0f) return Aabb{p.a - Vec3(p.radius), p.a + Vec3(p.radius)};
    if (p.radius < 0.0f) return leaf_box;
    return Aabb{min_v(min_v(p.a, p.b), p.c), max_v(max_v(p.a, p.b), p.c)};
}

/// Quantizes axis k of `boxes` (m of them) within [lo, hi] to bytes; returns the exponent
/// byte. The exact grid box (lo + q · 2^e, floor and ceil in double) holds each box, which
/// traverse_cwbvh's multiply-add test relies on; so does the decoded float box (checked with
/// cwbvh_decode itself).
inline std::uint8_t quantize_axis(const Aabb* boxes, int m, int k, float lo, float hi, std::uint8_t* qlo,
                                  std::uint8_t* qhi) {
    const double ext = static_cast<double>(hi) - static_cast<double>(lo);
    int e0 = ext > 0.0 ? static_cast<int>(std::ceil(std::log2(ext / 255.0))) : -126;
    e0 = std::max(-126, std::min(127, e0));
    for (int e = e0; e <= std::min(127, e0 + 3); ++e) {
        const std::uint8_t eb = static_cast<std::uint8_t>(e + 127);
        const float scale = cwbvh_scale(eb);
        bool ok = true;
        for (int i = 0; i < m && ok; ++i) {
            const float blo = boxes[i].lo[k], bhi = boxes[i].hi[k];
            double a = std::floor((static_cast<double>(blo) - lo) / scale);
            int ql = static_cast<int>(std::max(0.0, std::min(255.0, a)));
            while (ql > 0 && cwbvh_decode(lo, static_cast<std::uint8_t>(ql), scale) > blo) --ql;
            double b = std::ceil((static_cast<double>(bhi) - lo) / scale);
            int qh = static_cast<int>(std::max(0.0, std::min(255.0, b)));
            while (qh < 255 && cwbvh_decode(lo, static_cast<std::uint8_t>(qh), scale) < bhi) ++qh;
            ok = cwbvh_decode(lo, static_cast<std::uint8_t>(ql), scale) <= blo &&
                 cwbvh_decode(lo, static_cast<std::uint8_t>(qh), scale) >= bhi;
            qlo[i] = static_cast<std::uint8_t>(ql);
            qhi[i] = static_cast<std::uint8_t>(qh);
        }
        if (ok) return eb;
    }
    GPURT_THROW(Error, "a wide BVH node's boxes cannot be quantized (extent " + std::to_string(ext) + ")");
}

}  // namespace detail

/// The compressed wide tree over the leaves of binary tree `bvh` (its leaf records copied
/// into wide leaf order). Throws Error if it would be deeper than the traversal's stack.
inline Cwbvh build_cwbvh(const Bvh& bvh) {
    using detail::WideEntry;
    Cwbvh out;
    if (bvh.nodes.empty()) return out;
    struct Work {
        std::uint32_t binary, wide;
        int depth;
    };
    std::vector<Work> work{{0u, 0u, 1}};
    out.nodes.resize(1);
    while (!work.empty()) {
        const Work w = work.back();
        work.pop_back();
        out.depth = std::max(out.depth, w.depth);
        // The collapse: open the largest inner entry while the children fit in 8 slots.
        std::vector<WideEntry> entries(2);
        detail::binary_children(bvh, w.binary, entries.data());
        const BvhNode& b0 = bvh.nodes[w.binary];
        if (bvh_leaf_twice(b0)) entries.pop_back();  // one primitive, twice
        for (;;) {
            int slots = 0;
            for (const WideEntry& e : entries) slots += detail::wide_slots(e);
            int best = -1;
            float best_area = -1.0f;
            for (std::size_t i = 0; i < entries.size(); ++i) {
                if (!entries[i].inner) continue;
                WideEntry c[2];
                detail::binary_children(bvh, entries[i].index, c);
                if (slots - 1 + detail::wide_slots(c[0]) + detail::wide_slots(c[1]) > 8) continue;
                const float a = entries[i].box.half_area();
                if (a > best_area) {
                    best_area = a;
                    best = static_cast<int>(i);
                }
            }
            if (best < 0) break;
            WideEntry c[2];
            detail::binary_children(bvh, entries[static_cast<std::size_t>(best)].index, c);
            entries[static_cast<std::size_t>(best)] = c[0];
            entries.push_back(c[1]);
        }
        // Leaves cut into pieces of at most three primitives, each with its own box.
        std::vector<WideEntry> kids;
        for (const WideEntry& e : entries) {
            if (e.inner) {
                kids.push_back(e);
                continue;
            }
            for (std::uint32_t k = 0; k < e.count; k += 3) {
                WideEntry piece{false, e.index + k, std::min<std::uint32_t>(3, e.count - k), Aabb::empty()};
                for (std::uint32_t j = 0; j < piece.count; ++j)
                    piece.box.extend(detail::leaf_prim_box(bvh.leaf_prims[piece.index + j], e.box));
                kids.push_back(piece);
            }
        }
        const int m = static_cast<int>(kids.size());  // <= 8
        // Slots by direction: greedily the (child, slot) pair whose child lies farthest along
        // the slot's direction from the node's centre.
        Aabb box = Aabb::empty();
        for (const WideEntry& e : kids) box.extend(e.box);
        const Vec3 centre = box.center();
        int slot_of[8], kid_in[8];
        std::fill(slot_of, slot_of + 8, -1);
        std::fill(kid_in, kid_in + 8, -1);
        for (int round = 0; round < m; ++round) {
            float best = -infinity_f();
            int bk = -1, bs = -1;
            for (int k = 0; k < m; ++k) {
                if (slot_of[k] >= 0) continue;
                const Vec3 d = kids[static_cast<std::size_t>(k)].box.center() - centre;
                for (int s = 0; s < 8; ++s) {
                    if (kid_in[s] >= 0) continue;
                    const float score = ((s & 1) ? d.x : -d.x) + ((s & 2) ? d.y : -d.y) + ((s & 4) ? d.z : -d.z);
                    if (score > best || bk < 0) {
                        best = score;
                        bk = k;
                        bs = s;
                    }
                }
            }
            slot_of[bk] = bs;
            kid_in[bs] = bk;
        }
        // The node: grid, inner children contiguous in slot order, leaves' primitives likewise.
        CwbvhNode n{};
        n.p = box.lo;
        Aabb ordered[8];
        int order_n = 0;
        for (int s = 0; s < 8; ++s)
            if (kid_in[s] >= 0) ordered[order_n++] = kids[static_cast<std::size_t>(kid_in[s])].box;
        std::uint8_t ql[3][8] = {}, qh[3][8] = {};
        for (int k = 0; k < 3; ++k)
            n.e[k] = detail::quantize_axis(ordered, order_n, k, box.lo[k], box.hi[k], ql[k], qh[k]);
        n.child_base = static_cast<std::uint32_t>(out.nodes.size());
        n.prim_base = static_cast<std::uint32_t>(out.prims.size());
        std::vector<Work> children;
        int at = 0;
        for (int s = 0; s < 8; ++s) {
            if (kid_in[s] < 0) continue;
            const WideEntry& e = kids[static_cast<std::size_t>(kid_in[s])];
            n.qlo_x[s] = ql[0][at], n.qlo_y[s] = ql[1][at], n.qlo_z[s] = ql[2][at];
            n.qhi_x[s] = qh[0][at], n.qhi_y[s] = qh[1][at], n.qhi_z[s] = qh[2][at];
            ++at;
            if (e.inner) {
                n.imask |= static_cast<std::uint8_t>(1u << s);
                n.meta[s] = static_cast<std::uint8_t>((1u << 5) | (24u + static_cast<std::uint32_t>(s)));
                children.push_back(
                    Work{e.index, n.child_base + static_cast<std::uint32_t>(children.size()), w.depth + 1});
            } else {
                const std::uint32_t offset = static_cast<std::uint32_t>(out.prims.size()) - n.prim_base;
                n.meta[s] = static_cast<std::uint8_t>((((1u << e.count) - 1u) << 5) | offset);
                for (std::uint32_t j = 0; j < e.count; ++j) out.prims.push_back(bvh.leaf_prims[e.index + j]);
            }
        }
        out.nodes[w.wide] = n;
        out.nodes.resize(out.nodes.size() + children.size());
        for (auto it = children.rbegin(); it != children.rend(); ++it) work.push_back(*it);
    }
    if (out.depth > k_bvh_max_depth)
        GPURT_THROW(Error, "wide BVH of depth " + std::to_string(out.depth) + " exceeds the traversal's stack");
    return out;
}

}  // namespace gpurt
