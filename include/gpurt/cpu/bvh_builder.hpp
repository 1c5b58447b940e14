#pragma once
/// \file cpu/bvh_builder.hpp
/// Host-side BVH construction: top-down binned SAH (Wald, "On fast Construction of
/// SAH-based Bounding Volume Hierarchies", RT 2007) on all cores, producing the two-boxes-
/// per-node layout of bvh.hpp. Deterministic: the tree, and the order of its nodes in
/// memory (depth first, left before right), do not depend on the thread count.
#include "gpurt/bvh_arrays.hpp"
#include "gpurt/cpu/wide_bvh.hpp"
#include "gpurt/scene.hpp"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <chrono>
#include <memory>
#include <new>
#include <system_error>
#include <utility>
#include <thread>
#include <vector>

namespace gpurt {

/// Where a build spent its time, in milliseconds (for benchmarks; see bench/bvh_build.cpp).
struct BvhBuildTimes {
    double refs_ms = 0.0;    ///< primitive boxes and centroids
    double root_ms = 0.0;    ///< bounds and the root's split (binning + partition of all refs)
    double tree_ms = 0.0;    ///< the rest of the tree, in parallel, and the compaction of its nodes
    double finish_ms = 0.0;  ///< leaf order and leaf primitives
};

struct BvhBuildOptions {
    int threads = 0;                 ///< 0: std::thread::hardware_concurrency()
    int max_leaf_size = 8;           ///< larger ranges are always split (unless inseparable)
    float traversal_cost = 1.0f;     ///< SAH cost of one node visit, relative to one primitive test
    BvhBuildTimes* times = nullptr;  ///< filled in when not null
    /// build_scene_bvh also collapses the tree into the host's 8-wide one (cpu/wide_bvh.hpp),
    /// which the CPU then traces; false keeps the CPU on the binary nodes (which the GPU
    /// always traces). Ignored by nvcc-compiled code, which never sees the wide tree.
    bool host_wide = true;
};

namespace detail {

constexpr int k_bins = 32;
constexpr std::uint32_t k_parallel_min_prims = 4096;  // smaller subtrees run on the thread that split them

struct BuildRef {
    Aabb box;
    Vec3 centroid;
    std::uint32_t id;
};

/// Calls body(p) for p in [0, parts), on up to `parts` threads (the caller's among them).
template <class Body>
inline void parallel_parts(std::size_t parts, Body&& body) {
    std::vector<std::thread> pool;
    for (std::size_t p = 1; p < parts; ++p) {
        auto part = [&, p] { body(p); };
        try {
            pool.emplace_back(part);
        } catch (const std::system_error&) {
            part();  // no thread to be had (a memory or process limit): do it here
        }
    }
    if (parts > 0) body(std::size_t(0));
    for (std::thread& t : pool) t.join();
}

/// Calls body(begin, end) over [0, count) split into one contiguous chunk per thread.
template <class Body>
inline void parallel_chunks(std::size_t count, int threads, Body&& body) {
    const std::size_t parts =
        std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(threads), count / 16384));
    if (parts == 1) {
        body(std::size_t(0), count);
        return;
    }
    const std::size_t step = (count + parts - 1) / parts;
    parallel_parts(parts, [&](std::size_t p) { body(p * step, std::min(count, (p + 1) * step)); });
}

inline double elapsed_ms(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

inline int thread_count(const BvhBuildOptions& opt) {
    return std::max(1, opt.threads > 0 ? opt.threads : static_cast<int>(std::thread::hardware_concurrency()));
}

struct ChildRef {
    Aabb box;
    std::int32_t index;
    std::uint32_t count;
};

/// Per-bin sums of one binning pass: primitive boxes and counts.
struct Bins {
    int n = k_bins;  ///< bins in use: fewer for small ranges, where clearing 32 would dominate
    Aabb box[3][k_bins];
    std::uint32_t count[3][k_bins];

    void clear(int bins_used) {
        n = bins_used;
        for (int a = 0; a < 3; ++a) {
            for (int b = 0; b < n; ++b) {
                box[a][b] = Aabb::empty();
                count[a][b] = 0;
            }
        }
    }
    void merge(const Bins& o) {
        for (int a = 0; a < 3; ++a) {
            for (int b = 0; b < n; ++b) {
                box[a][b].extend(o.box[a][b]);
                count[a][b] += o.count[a][b];
            }
        }
    }
};

/// What a range of refs is: its box and the box of its centroids (known from the parent's
/// bins, so no pass over the refs recomputes them).
struct Range {
    std::uint32_t begin, end;
    Aabb box;
    Aabb centroid_box;
    std::uint32_t count() const { return end - begin; }
};

class BvhBuilder {
public:
    BvhBuilder(PodVector<BuildRef>& refs, const BvhBuildOptions& opt, Bvh& out) : refs_(refs), opt_(opt), out_(out) {
        threads_ = thread_count(opt);
        // Up to 4 tasks a core: subtrees differ in size, and the operating system's scheduler
        // then balances the load that a one-thread-a-core split cannot foresee.
        spare_threads_.store(threads_ > 1 ? 4 * threads_ - 1 : 0);
    }

    void build() {
        const std::uint32_t n = static_cast<std::uint32_t>(refs_.size());
        auto t0 = std::chrono::steady_clock::now();
        // A subtree over c refs has at most c − 1 inner nodes, so each split owns a slice of
        // slots known in advance (node, then the left subtree's slots, then the right's): no
        // thread waits on another for a node index. The slots left unused (a leaf of k refs
        // leaves k − 1) are squeezed out at the end.
        out_.nodes.resize(n > 1 ? n - 1 : 1);
        used_.assign(out_.nodes.size(), 0);
        Range all{0, n, Aabb::empty(), Aabb::empty()};
        {
            std::vector<Range> part(static_cast<std::size_t>(threads_), all);
            std::atomic<int> slot{0};
            parallel_chunks(n, threads_, [&](std::size_t b, std::size_t e) {
                Range& r = part[static_cast<std::size_t>(slot.fetch_add(1))];
                for (std::size_t i = b; i < e; ++i) {
                    r.box.extend(refs_[i].box);
                    r.centroid_box.extend(refs_[i].centroid);
                }
            });
            for (const Range& r : part) {
                all.box.extend(r.box);
                all.centroid_box.extend(r.centroid_box);
            }
        }
        if (n == 1) {
            const ChildRef leaf{refs_[0].box, 0, 1};
            set_child(out_.nodes[0], 0, leaf);
            set_child(out_.nodes[0], 1, leaf);
            max_depth_.store(1);
        } else {
            // The root is always an inner node, so traversal starts at nodes[0].
            Range left, right;
            if (!choose_split(all, left, right)) split_in_half(all, left, right);
            if (opt_.times) opt_.times->root_ms = elapsed_ms(t0);
            t0 = std::chrono::steady_clock::now();
            used_[0] = 1;
            split_into(0, left, right, 1);
            compact_nodes();
            if (opt_.times) opt_.times->tree_ms = elapsed_ms(t0);
        }
        out_.prim_order.resize(n);
        parallel_chunks(n, threads_, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) out_.prim_order[i] = refs_[i].id;
        });
        out_.depth = max_depth_.load();
    }

private:
    static int bin_of(const Vec3& centroid, int axis, float lo, float scale, int n) {
        const int b = static_cast<int>((component(centroid, axis) - lo) * scale);
        return std::min(n - 1, std::max(0, b));
    }

    static int bins_for(std::uint32_t count) {
        return static_cast<int>(std::min<std::uint32_t>(k_bins, std::max<std::uint32_t>(4, count / 2)));
    }

    void bin_range(std::uint32_t begin, std::uint32_t end, const Aabb& cb, int n, Bins& bins) const {
        bins.clear(n);
        float lo[3], scale[3];
        for (int a = 0; a < 3; ++a) {
            lo[a] = component(cb.lo, a);
            const float ext = component(cb.hi, a) - lo[a];
            scale[a] = ext > 0.0f ? static_cast<float>(n) / ext : 0.0f;
        }
        for (std::uint32_t i = begin; i < end; ++i) {
            const BuildRef& r = refs_[i];
            for (int a = 0; a < 3; ++a) {
                const int b = bin_of(r.centroid, a, lo[a], scale[a], n);
                bins.box[a][b].extend(r.box);
                ++bins.count[a][b];
            }
        }
    }

    /// One binning pass over the range, spread over threads when the range is large.
    void bin(const Range& r, Bins& bins) const {
        constexpr std::uint32_t k_chunk = 65536;
        const int parts =
            static_cast<int>(std::min<std::uint32_t>(static_cast<std::uint32_t>(threads_), r.count() / k_chunk));
        const int n = bins_for(r.count());
        if (parts <= 1) {
            bin_range(r.begin, r.end, r.centroid_box, n, bins);
            return;
        }
        std::vector<Bins> partial(static_cast<std::size_t>(parts));
        std::vector<std::thread> pool;
        const std::uint32_t step = (r.count() + parts - 1) / parts;
        for (int p = 0; p < parts; ++p) {
            const std::uint32_t b = r.begin + p * step, e = std::min(r.end, b + step);
            auto part = [&, b, e, p, n] { bin_range(b, e, r.centroid_box, n, partial[p]); };
            try {
                pool.emplace_back(part);
            } catch (const std::system_error&) {
                part();  // no thread to be had: bin this part here
            }
        }
        for (std::thread& t : pool) t.join();
        bins = partial[0];
        for (int p = 1; p < parts; ++p) bins.merge(partial[p]);
    }

    /// Decides by the SAH whether `r` is split; if so partitions its refs and describes the
    /// two sides. False (refs untouched) when a leaf is cheaper and small enough.
    bool choose_split(const Range& r, Range& left, Range& right) {
        const std::uint32_t count = r.count();
        Bins bins;
        bin(r, bins);
        const int nb = bins.n;
        int best_axis = -1, best_bin = 0;
        float best_cost = infinity_f();
        for (int a = 0; a < 3; ++a) {
            if (!(component(r.centroid_box.hi, a) > component(r.centroid_box.lo, a))) continue;
            float right_cost[k_bins];
            Aabb acc = Aabb::empty();
            std::uint32_t cnt = 0;
            for (int b = nb - 1; b > 0; --b) {
                acc.extend(bins.box[a][b]);
                cnt += bins.count[a][b];
                right_cost[b] = acc.half_area() * static_cast<float>(cnt);
            }
            acc = Aabb::empty();
            cnt = 0;
            for (int b = 1; b < nb; ++b) {
                acc.extend(bins.box[a][b - 1]);
                cnt += bins.count[a][b - 1];
                if (cnt == 0 || cnt == count) continue;
                const float cost = acc.half_area() * static_cast<float>(cnt) + right_cost[b];
                if (cost < best_cost) {
                    best_cost = cost;
                    best_axis = a;
                    best_bin = b;
                }
            }
        }
        if (best_axis < 0) {
            // All centroids coincide: no plane separates them.
            if (count <= static_cast<std::uint32_t>(opt_.max_leaf_size)) return false;
            split_in_half(r, left, right);
            return true;
        }
        const float split_cost = opt_.traversal_cost + best_cost / std::max(r.box.half_area(), 1e-30f);
        if (split_cost >= static_cast<float>(count) && count <= static_cast<std::uint32_t>(opt_.max_leaf_size))
            return false;
        const float lo = component(r.centroid_box.lo, best_axis);
        const float scale = static_cast<float>(nb) / (component(r.centroid_box.hi, best_axis) - lo);
        auto goes_left = [&](const BuildRef& ref) { return bin_of(ref.centroid, best_axis, lo, scale, nb) < best_bin; };
        // Partition in place, gathering each side's centroid box on the way.
        Aabb left_c = Aabb::empty(), right_c = Aabb::empty();
        std::uint32_t i = r.begin, j = r.end;
        for (;;) {
            while (i < j && goes_left(refs_[i])) left_c.extend(refs_[i++].centroid);
            while (i < j && !goes_left(refs_[j - 1])) right_c.extend(refs_[--j].centroid);
            if (i >= j) break;
            std::swap(refs_[i], refs_[j - 1]);
        }
        left = Range{r.begin, i, Aabb::empty(), left_c};
        right = Range{i, r.end, Aabb::empty(), right_c};
        for (int b = 0; b < nb; ++b) (b < best_bin ? left : right).box.extend(bins.box[best_axis][b]);
        return true;
    }

    /// Splits the range in two halves by primitive id (deterministic), recomputing boxes.
    void split_in_half(const Range& r, Range& left, Range& right) {
        std::sort(refs_.begin() + r.begin, refs_.begin() + r.end,
                  [](const BuildRef& a, const BuildRef& b) { return a.id < b.id; });
        const std::uint32_t mid = r.begin + r.count() / 2;
        left = Range{r.begin, mid, Aabb::empty(), Aabb::empty()};
        right = Range{mid, r.end, Aabb::empty(), Aabb::empty()};
        for (Range* side : {&left, &right}) {
            for (std::uint32_t i = side->begin; i < side->end; ++i) {
                side->box.extend(refs_[i].box);
                side->centroid_box.extend(refs_[i].centroid);
            }
        }
    }

    /// Makes the child for range `r`: a leaf, or inner node `slot` (the first of the
    /// r.count() − 1 slots reserved for this subtree), split further.
    ChildRef make_child(const Range& r, int depth, std::int32_t slot) {
        Range left, right;
        if (r.count() == 1 || depth >= k_bvh_max_depth - 1 || !choose_split(r, left, right)) {
            note_depth(depth);
            return ChildRef{r.box, static_cast<std::int32_t>(r.begin), r.count()};
        }
        used_[static_cast<std::size_t>(slot)] = 1;
        split_into(slot, left, right, depth + 1);
        return ChildRef{r.box, slot, 0};
    }

    /// Fills `node` with the children made from `l` and `r`; the left subtree takes the
    /// slots after `node`, the right one those after the left's l.count() − 1.
    void split_into(std::int32_t node, const Range& l, const Range& r, int depth) {
        // Both sides are non-empty (choose_split and split_in_half never make an empty one);
        // an empty left side would hand the right one the parent's own slot.
        assert(l.count() > 0 && r.count() > 0);
        const std::int32_t left_slot = node + 1;
        const std::int32_t right_slot = node + static_cast<std::int32_t>(l.count());
        ChildRef left, right;
        std::thread t;
        if (l.count() + r.count() >= k_parallel_min_prims && take_thread()) {
            try {
                t = std::thread([&] { left = make_child(l, depth, left_slot); });
            } catch (const std::system_error&) {
                spare_threads_.fetch_add(1);  // no thread to be had: build both sides here
            }
        }
        if (!t.joinable()) left = make_child(l, depth, left_slot);
        right = make_child(r, depth, right_slot);
        if (t.joinable()) {
            t.join();
            spare_threads_.fetch_add(1);
        }
        set_child(out_.nodes[node], 0, left);
        set_child(out_.nodes[node], 1, right);
    }

    /// Grows a box by a few ulps outward. A ray whose direction has a zero component and
    /// whose origin lies exactly on that face of a box would otherwise see the slab as
    /// empty (0 · 1/tiny = 0), and lose primitives on the box's edge (a leak the watertight
    /// tests catch). The cost is nil: boxes grow by about 1e-6 of their coordinates.
    static Aabb padded(const Aabb& b) {
        constexpr float k_rel = 1.0f / (1 << 20), k_abs = 1e-30f;
        auto grow = [](float v, float sign) { return v + sign * ((v < 0.0f ? -v : v) * k_rel + k_abs); };
        return Aabb{Vec3(grow(b.lo.x, -1.0f), grow(b.lo.y, -1.0f), grow(b.lo.z, -1.0f)),
                    Vec3(grow(b.hi.x, 1.0f), grow(b.hi.y, 1.0f), grow(b.hi.z, 1.0f))};
    }

    static void set_child(BvhNode& n, int which, const ChildRef& child) {
        const ChildRef c{padded(child.box), child.index, child.count};
        if (which == 0) {
            n.lo0 = c.box.lo;
            n.hi0 = c.box.hi;
            n.index0 = c.index;
            n.count0 = c.count;
        } else {
            n.lo1 = c.box.lo;
            n.hi1 = c.box.hi;
            n.index1 = c.index;
            n.count1 = c.count;
        }
    }

    /// Drops the unused slots: the nodes keep their depth-first order, child indices follow.
    void compact_nodes() {
        const std::size_t m = out_.nodes.size();
        const std::size_t parts = std::max<std::size_t>(1, std::min<std::size_t>(threads_, m / 16384));
        const std::size_t step = (m + parts - 1) / parts;
        std::vector<std::uint32_t> before(parts + 1, 0);  // used slots in the parts before part p
        parallel_parts(parts, [&](std::size_t p) {
            std::uint32_t c = 0;
            for (std::size_t i = p * step; i < std::min(m, (p + 1) * step); ++i) c += used_[i];
            before[p + 1] = c;
        });
        for (std::size_t p = 0; p < parts; ++p) before[p + 1] += before[p];
        PodVector<std::uint32_t> index(m);  // new index of each used slot
        parallel_parts(parts, [&](std::size_t p) {
            std::uint32_t k = before[p];
            for (std::size_t i = p * step; i < std::min(m, (p + 1) * step); ++i)
                if (used_[i]) index[i] = k++;
        });
        PodVector<BvhNode> nodes(before[parts]);
        parallel_parts(parts, [&](std::size_t p) {
            for (std::size_t i = p * step; i < std::min(m, (p + 1) * step); ++i) {
                if (!used_[i]) continue;
                BvhNode n = out_.nodes[i];
                if (n.count0 == 0) n.index0 = static_cast<std::int32_t>(index[static_cast<std::size_t>(n.index0)]);
                if (n.count1 == 0) n.index1 = static_cast<std::int32_t>(index[static_cast<std::size_t>(n.index1)]);
                nodes[index[i]] = n;
            }
        });
        out_.nodes.swap(nodes);
    }

    bool take_thread() {
        int s = spare_threads_.load();
        while (s > 0) {
            if (spare_threads_.compare_exchange_weak(s, s - 1)) return true;
        }
        return false;
    }

    void note_depth(int depth) {
        int d = max_depth_.load();
        while (depth > d && !max_depth_.compare_exchange_weak(d, depth)) {}
    }

    PodVector<BuildRef>& refs_;
    const BvhBuildOptions& opt_;
    Bvh& out_;
    int threads_ = 1;
    std::vector<std::uint8_t> used_;  ///< per node slot: 1 when an inner node was made there
    // Apart on cache lines of their own: threads of the build touch them, and nothing else.
    alignas(64) std::atomic<int> spare_threads_{0};
    alignas(64) std::atomic<int> max_depth_{0};
};

}  // namespace detail

namespace detail {

/// Builds from refs made by make_ref(i, ref) for i in [0, count), in parallel.
template <class MakeRef>
inline Bvh build_bvh_from(std::size_t count, const BvhBuildOptions& opt, MakeRef&& make_ref) {
    const auto t0 = std::chrono::steady_clock::now();
    PodVector<BuildRef> refs(count);
    parallel_chunks(count, thread_count(opt), [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) make_ref(i, refs[i]);
    });
    if (opt.times) opt.times->refs_ms = elapsed_ms(t0);
    Bvh bvh;
    if (refs.empty()) return bvh;
    BvhBuilder(refs, opt, bvh).build();
    return bvh;
}

/// Box of scene primitive `i` (spheres first, then triangles, then the bounded top-level
/// shapes in top_shapes order: their prim index comes from bvh_prim_index).
inline Aabb primitive_box(const SceneView& scene, std::size_t i) {
    if (i >= scene.sphere_count + scene.triangle_count) {
        const std::size_t k = i - scene.sphere_count - scene.triangle_count + scene.unbounded_shape_count;
        return shape_world_box(scene.shapes, scene.csg_ops, scene.top_shapes[k]);
    }
    return sphere_triangle_box(scene, static_cast<std::uint32_t>(i));
}

/// Hit::prim of build primitive `i` (primitive_box's numbering).
inline std::uint32_t bvh_prim_index(const SceneView& scene, std::size_t i) {
    const std::size_t base = scene.sphere_count + scene.triangle_count;
    if (i < base) return static_cast<std::uint32_t>(i);
    return static_cast<std::uint32_t>(base + scene.top_shapes[i - base + scene.unbounded_shape_count]);
}

}  // namespace detail

/// Builds a BVH over all primitives of `scene` (spheres, then triangles: Hit::prim order,
/// then the bounded top-level shapes; unbounded ones stay outside), with their geometry
/// copied into leaf order.
inline Bvh build_bvh(const SceneView& scene, const BvhBuildOptions& opt = {}) {
    const std::size_t count =
        scene.sphere_count + scene.triangle_count + (scene.top_shape_count - scene.unbounded_shape_count);
    Bvh bvh = detail::build_bvh_from(count, opt, [&](std::size_t i, detail::BuildRef& r) {
        const Aabb b = detail::primitive_box(scene, i);
        r = detail::BuildRef{b, b.center(), detail::bvh_prim_index(scene, i)};
    });
    const auto t0 = std::chrono::steady_clock::now();
    bvh.leaf_prims.resize(bvh.prim_order.size());
    detail::parallel_chunks(bvh.prim_order.size(), detail::thread_count(opt), [&](std::size_t b, std::size_t e) {
        for (std::size_t k = b; k < e; ++k) {
            const std::uint32_t p = bvh.prim_order[k];
            LeafPrim& lp = bvh.leaf_prims[k];
            if (p >= scene.sphere_count + scene.triangle_count) {
                lp = LeafPrim{};  // zero padding: the arrays are uploaded byte for byte
                lp.prim = p;
                lp.radius = -1.0f;  // a shape: tested through scene.shapes
            } else {
                lp = sphere_triangle_leaf(scene, p);
            }
        }
    });
    if (opt.times) opt.times->finish_ms = detail::elapsed_ms(t0);
    return bvh;
}

/// Builds (or rebuilds) the scene's BVH over all its spheres and triangles (thesis §7.2).
/// Call again after changing the primitives.
inline void build_scene_bvh(Scene& scene, const BvhBuildOptions& opt = {}) {
    scene.bvh = Bvh{};
    scene.bvh = build_bvh(make_view(scene), opt);
#if !defined(__CUDACC__)
    // The wide tree's leaf blocks hold spheres and triangles only: a scene with format 1.3
    // shapes keeps the binary traversal on the host (intersect.hpp asks has_shapes too).
    if (opt.host_wide && !scene.bvh.nodes.empty() && scene.shapes.empty()) attach_wide_bvh(scene.bvh);
#endif
}

}  // namespace gpurt
