#pragma once
/// \file bvh_arrays.hpp
/// The owning host arrays of a BVH (nodes, leaf order, leaf primitives) and the view the
/// tracer takes of them. Built by cpu/bvh_builder.hpp; uploaded by cuda/device_scene.hpp.
#include "gpurt/bvh.hpp"

#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace gpurt {

/// An allocator whose value-less construct() default-initializes: resize() of a vector of
/// PODs then leaves the memory untouched instead of zeroing it, and the builder's worker
/// threads are the first to touch (and fault in) the pages they write. Zeroing the ~130 MB
/// of a 871k-triangle build on one thread otherwise costs more than the parallel build.
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = DefaultInitAllocator<U>;
    };
    DefaultInitAllocator() = default;
    template <class U>
    DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
    template <class U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

/// A std::vector whose resize() does not zero (see DefaultInitAllocator).
template <class T>
using PodVector = std::vector<T, DefaultInitAllocator<T>>;

/// An owning BVH; view() hands the tracer plain pointers into it.
struct Bvh {
    PodVector<BvhNode> nodes;
    PodVector<std::uint32_t> prim_order;
    PodVector<LeafPrim> leaf_prims;  ///< the primitives in prim_order, for the traversal
    int depth = 0;                   ///< levels of inner nodes on the deepest path
    /// The host's wide tree over the same leaves (cpu/wide_bvh.hpp), or null: the CPU then
    /// walks `nodes` with traverse_bvh. Shared, so a copied Bvh keeps it.
    std::shared_ptr<const HostTraversal> host;

    BvhView view() const {
        return BvhView{nodes.data(),
                       prim_order.data(),
                       leaf_prims.data(),
                       static_cast<std::uint32_t>(nodes.size()),
                       static_cast<std::uint32_t>(prim_order.size()),
                       host.get()};
    }
};

/// The SAH cost of a built tree (MacDonald and Booth): the expected work of one ray through
/// it, the area of every inner node times `traversal_cost` plus the area of every leaf times
/// its primitives, relative to the root's area. Lower is better; comparable between builders
/// (bench/gpu_build.cu writes it beside the build times).
inline double bvh_sah_cost(const BvhView& bvh, double traversal_cost = 1.0) {
    if (bvh.node_count == 0) return 0.0;
    auto area = [](const Vec3& lo, const Vec3& hi) {
        const Vec3 e = hi - lo;
        return static_cast<double>(e.x) * e.y + static_cast<double>(e.y) * e.z + static_cast<double>(e.z) * e.x;
    };
    const BvhNode& r = bvh.nodes[0];
    const double root = area(min_v(r.lo0, r.lo1), max_v(r.hi0, r.hi1));
    if (!(root > 0.0)) return 0.0;
    double sum = traversal_cost * root;
    for (std::uint32_t k = 0; k < bvh.node_count; ++k) {
        const BvhNode& n = bvh.nodes[k];
        sum += n.count0 > 0 ? area(n.lo0, n.hi0) * n.count0 : traversal_cost * area(n.lo0, n.hi0);
        sum += n.count1 > 0 ? area(n.lo1, n.hi1) * n.count1 : traversal_cost * area(n.lo1, n.hi1);
    }
    return sum / root;
}

}  // namespace gpurt
