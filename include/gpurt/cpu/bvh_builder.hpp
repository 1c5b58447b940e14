#pragma once
/// \file cpu/bvh_builder.hpp
/// Host-side BVH construction: top-down binned SAH (Wald, "On fast Construction of
/// SAH-based Bounding Volume Hierarchies", RT 2007) on all cores, producing the two-boxes-
/// per-node layout of bvh.hpp. Deterministic: the tree does not depend on the thread count.
#include "gpurt/bvh.hpp"
#include "gpurt/scene_view.hpp"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace gpurt {

struct BvhBuildOptions {
    int threads = 0;            ///< 0: std::thread::hardware_concurrency()
    int max_leaf_size = 8;      ///< larger ranges are always split (unless inseparable)
    float traversal_cost = 1.0f;  ///< SAH cost of one node visit, relative to one primitive test
};

/// An owning BVH; view() hands the tracer plain pointers into it.
struct Bvh {
    std::vector<BvhNode> nodes;
    std::vector<std::uint32_t> prim_order;
    int depth = 0;  ///< levels of inner nodes on the deepest path

    BvhView view() const {
        return BvhView{nodes.data(), prim_order.data(), static_cast<std::uint32_t>(nodes.size()),
                       static_cast<std::uint32_t>(prim_order.size())};
    }
};

namespace detail {

constexpr int k_bins = 32;
constexpr std::uint32_t k_parallel_min_prims = 8192;

struct BuildRef {
    Aabb box;
    Vec3 centroid;
    std::uint32_t id;
};

struct ChildRef {
    Aabb box;
    std::int32_t index;
    std::uint32_t count;
};

class BvhBuilder {
public:
    BvhBuilder(std::vector<BuildRef>& refs, const BvhBuildOptions& opt, Bvh& out)
        : refs_(refs), opt_(opt), out_(out) {
        const int hw = opt.threads > 0 ? opt.threads : static_cast<int>(std::thread::hardware_concurrency());
        spare_threads_.store(std::max(0, hw - 1));
    }

    void build() {
        const std::uint32_t n = static_cast<std::uint32_t>(refs_.size());
        out_.nodes.assign(std::max<std::uint32_t>(1, n > 1 ? n - 1 : 1), BvhNode{});
        next_node_.store(1);
        if (n == 1) {
            const ChildRef leaf{refs_[0].box, 0, 1};
            set_child(out_.nodes[0], 0, leaf);
            set_child(out_.nodes[0], 1, leaf);
            max_depth_.store(1);
        } else {
            // The root is always an inner node, so traversal starts at nodes[0].
            std::uint32_t mid = 0;
            if (!choose_split(0, n, bounds(0, n), mid)) mid = n / 2;
            split_into(0, 0, mid, n, 1);
        }
        out_.nodes.resize(next_node_.load());
        out_.prim_order.resize(n);
        for (std::uint32_t i = 0; i < n; ++i) out_.prim_order[i] = refs_[i].id;
        out_.depth = max_depth_.load();
    }

private:
    struct Split {
        int axis = -1;
        int bin = 0;  ///< refs with bin index < bin go left
        float cost = infinity_f();
        Aabb centroid_box;
    };

    Aabb bounds(std::uint32_t begin, std::uint32_t end) const {
        Aabb b = Aabb::empty();
        for (std::uint32_t i = begin; i < end; ++i) b.extend(refs_[i].box);
        return b;
    }

    static int bin_of(const BuildRef& r, int axis, float lo, float scale) {
        const int b = static_cast<int>((component(r.centroid, axis) - lo) * scale);
        return std::min(k_bins - 1, std::max(0, b));
    }

    Split find_split(std::uint32_t begin, std::uint32_t end) const {
        Split best;
        Aabb cb = Aabb::empty();
        for (std::uint32_t i = begin; i < end; ++i) cb.extend(refs_[i].centroid);
        best.centroid_box = cb;
        for (int axis = 0; axis < 3; ++axis) {
            const float lo = component(cb.lo, axis), ext = component(cb.hi, axis) - lo;
            if (!(ext > 0.0f)) continue;
            const float scale = static_cast<float>(k_bins) / ext;
            Aabb boxes[k_bins];
            std::uint32_t counts[k_bins] = {};
            for (int b = 0; b < k_bins; ++b) boxes[b] = Aabb::empty();
            for (std::uint32_t i = begin; i < end; ++i) {
                const int b = bin_of(refs_[i], axis, lo, scale);
                boxes[b].extend(refs_[i].box);
                ++counts[b];
            }
            float right_cost[k_bins];
            Aabb acc = Aabb::empty();
            std::uint32_t cnt = 0;
            for (int b = k_bins - 1; b > 0; --b) {
                acc.extend(boxes[b]);
                cnt += counts[b];
                right_cost[b] = acc.half_area() * static_cast<float>(cnt);
            }
            acc = Aabb::empty();
            cnt = 0;
            for (int b = 1; b < k_bins; ++b) {
                acc.extend(boxes[b - 1]);
                cnt += counts[b - 1];
                if (cnt == 0 || cnt == end - begin) continue;
                const float cost = acc.half_area() * static_cast<float>(cnt) + right_cost[b];
                if (cost < best.cost) {
                    best.cost = cost;
                    best.axis = axis;
                    best.bin = b;
                }
            }
        }
        return best;
    }

    /// Makes the child for refs [begin, end): a leaf, or a new inner node split further.
    ChildRef make_child(std::uint32_t begin, std::uint32_t end, int depth) {
        const Aabb box = bounds(begin, end);
        const std::uint32_t count = end - begin;
        std::uint32_t mid = 0;
        if (count == 1 || depth >= k_bvh_max_depth - 1 || !choose_split(begin, end, box, mid)) {
            note_depth(depth);
            return ChildRef{box, static_cast<std::int32_t>(begin), count};
        }
        const std::int32_t node = static_cast<std::int32_t>(next_node_.fetch_add(1));
        split_into(node, begin, mid, end, depth + 1);
        return ChildRef{box, node, 0};
    }

    /// Decides whether refs [begin, end) are split and partitions them at `mid` if so.
    /// False (refs untouched) when a leaf is cheaper by the SAH and small enough.
    bool choose_split(std::uint32_t begin, std::uint32_t end, const Aabb& box, std::uint32_t& mid) {
        const std::uint32_t count = end - begin;
        const Split s = find_split(begin, end);
        if (s.axis >= 0) {
            const float split_cost = opt_.traversal_cost + s.cost / std::max(box.half_area(), 1e-30f);
            if (split_cost >= static_cast<float>(count) && count <= static_cast<std::uint32_t>(opt_.max_leaf_size))
                return false;
            const float lo = component(s.centroid_box.lo, s.axis);
            const float scale = static_cast<float>(k_bins) / (component(s.centroid_box.hi, s.axis) - lo);
            auto it = std::partition(refs_.begin() + begin, refs_.begin() + end, [&](const BuildRef& r) {
                return bin_of(r, s.axis, lo, scale) < s.bin;
            });
            mid = static_cast<std::uint32_t>(it - refs_.begin());
            return true;
        }
        // All centroids coincide: no plane separates them. Split the range in half when it
        // is too big for a leaf (ordered by id, so the result stays deterministic).
        if (count <= static_cast<std::uint32_t>(opt_.max_leaf_size)) return false;
        std::sort(refs_.begin() + begin, refs_.begin() + end,
                  [](const BuildRef& a, const BuildRef& b) { return a.id < b.id; });
        mid = begin + count / 2;
        return true;
    }

    /// Fills `node` with the children for refs [begin, mid) and [mid, end).
    void split_into(std::int32_t node, std::uint32_t begin, std::uint32_t mid, std::uint32_t end, int depth) {
        ChildRef left, right;
        if (end - begin >= k_parallel_min_prims && take_thread()) {
            std::thread t([&] { left = make_child(begin, mid, depth); });
            right = make_child(mid, end, depth);
            t.join();
            spare_threads_.fetch_add(1);
        } else {
            left = make_child(begin, mid, depth);
            right = make_child(mid, end, depth);
        }
        set_child(out_.nodes[node], 0, left);
        set_child(out_.nodes[node], 1, right);
    }

    static void set_child(BvhNode& n, int which, const ChildRef& c) {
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

    bool take_thread() {
        int s = spare_threads_.load();
        while (s > 0) {
            if (spare_threads_.compare_exchange_weak(s, s - 1)) return true;
        }
        return false;
    }

    void note_depth(int depth) {
        int d = max_depth_.load();
        while (depth > d && !max_depth_.compare_exchange_weak(d, depth)) {
        }
    }

    std::vector<BuildRef>& refs_;
    const BvhBuildOptions& opt_;
    Bvh& out_;
    std::atomic<std::uint32_t> next_node_{0};
    std::atomic<int> spare_threads_{0};
    std::atomic<int> max_depth_{0};
};

}  // namespace detail

/// Builds a BVH over primitives given by their boxes (index i = primitive i).
inline Bvh build_bvh(const std::vector<Aabb>& boxes, const BvhBuildOptions& opt = {}) {
    std::vector<detail::BuildRef> refs(boxes.size());
    for (std::size_t i = 0; i < boxes.size(); ++i)
        refs[i] = detail::BuildRef{boxes[i], boxes[i].center(), static_cast<std::uint32_t>(i)};
    Bvh bvh;
    if (refs.empty()) return bvh;
    detail::BvhBuilder(refs, opt, bvh).build();
    return bvh;
}

/// Boxes of the scene's primitives in SceneView order: spheres, then triangles.
inline std::vector<Aabb> primitive_boxes(const SceneView& scene) {
    std::vector<Aabb> boxes;
    boxes.reserve(scene.sphere_count + scene.triangle_count);
    for (std::uint32_t i = 0; i < scene.sphere_count; ++i) {
        const Sphere& s = scene.spheres[i];
        boxes.push_back(Aabb{s.center - Vec3(s.radius), s.center + Vec3(s.radius)});
    }
    for (std::uint32_t i = 0; i < scene.triangle_count; ++i) {
        const Triangle& t = scene.triangles[i];
        Aabb b = Aabb::empty();
        b.extend(t.a);
        b.extend(t.b);
        b.extend(t.c);
        boxes.push_back(b);
    }
    return boxes;
}

}  // namespace gpurt
