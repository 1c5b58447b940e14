#pragma once
/// \file cuda/bvh_build.cuh
/// The BVH built on the GPU (issue 16, part 1): PLOC (ploc.hpp) over the spheres and
/// triangles of a scene already on the device. Boxes and Morton codes, CUB's radix sort, then
/// rounds of nearest-neighbour search and merge (one CUB prefix sum a round) until one
/// cluster is left, then the node layout of bvh.hpp that the traversal reads. The steps are
/// ploc.hpp's, the very functions the host reference (cpu/ploc_builder.hpp) runs, so the two
/// trees are equal node for node (tests/gpu/test_gpu_bvh_build.cu). Needs nvcc. It includes
/// CUB: a file that includes it must not say `using namespace gpurt` at global scope (nvcc's
/// generated code names CUB's `cuda::std`, which gpurt::cuda would then make ambiguous).
#include "gpurt/cpu/ploc_builder.hpp"  // PlocOptions (host code, no threads)
#include "gpurt/cuda/check.hpp"
#include "gpurt/cuda/device_bvh.hpp"
#include "gpurt/ploc.hpp"

#include <cub/device/device_radix_sort.cuh>
#include <cub/device/device_reduce.cuh>
#include <cub/device/device_scan.cuh>

#include <algorithm>
#include <string>
#include <vector>

namespace gpurt::cuda {

/// Where a device build spent its time (CUDA events), in milliseconds.
struct GpuBvhBuildTimes {
    float codes_ms = 0.0f;    ///< primitive boxes, bounds of their centres, Morton codes
    float sort_ms = 0.0f;     ///< the radix sort of the codes
    float cluster_ms = 0.0f;  ///< leaves and the rounds of PLOC (with one count read back a round)
    float layout_ms = 0.0f;   ///< the collapse into leaves, bvh.hpp's node layout, leaf slots and the depth
    float total_ms = 0.0f;
    int rounds = 0;
};

namespace detail {

constexpr int k_build_block = 256;

inline unsigned build_grid(std::uint32_t n) { return (n + k_build_block - 1) / k_build_block; }

struct AabbUnionOp {
    __device__ Aabb operator()(const Aabb& a, const Aabb& b) const { return ploc_union(a, b); }
};

template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_boxes_kernel(const SceneView scene, std::uint32_t n, Aabb* prim_box, Aabb* centre) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= n) return;
    const Aabb b = ploc_prim_box(scene, i);
    prim_box[i] = b;
    const Vec3 c = b.center();
    centre[i] = Aabb{c, c};
}

template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_codes_kernel(std::uint32_t n, const Aabb* prim_box, const Aabb* centres, std::uint32_t* code,
                                  std::uint32_t* index) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= n) return;
    code[i] = ploc_morton(prim_box[i], *centres);
    index[i] = i;
}

template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_leaves_kernel(std::uint32_t n, const std::uint32_t* sorted, const Aabb* prim_box, Aabb* leaf_box,
                                   Aabb* boxes, std::uint32_t* ids) {
    const std::uint32_t s = blockIdx.x * blockDim.x + threadIdx.x;
    if (s >= n) return;
    const Aabb b = prim_box[sorted[s]];
    leaf_box[s] = b;
    boxes[s] = b;
    ids[s] = s;
}

template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_nearest_kernel(std::uint32_t count, const Aabb* boxes, int radius, std::uint32_t* nearest) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= count) return;
    nearest[i] = ploc_nearest(i, count, boxes, radius);
}

template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_flags_kernel(std::uint32_t count, const std::uint32_t* nearest, std::uint64_t* flags) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i > count) return;
    flags[i] = i < count ? ploc_flags(i, nearest) : 0u;  // flags[count] = 0: the scan's last entry is the total
}

template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_merge_kernel(std::uint32_t count, const std::uint32_t* nearest, const std::uint64_t* scan,
                                  const std::uint32_t* ids, const Aabb* boxes, std::uint32_t* next_ids,
                                  Aabb* next_boxes, const PlocNodes nodes, std::uint32_t leaf_count,
                                  std::uint32_t made) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= count) return;
    ploc_merge(i, nearest, scan, ids, boxes, next_ids, next_boxes, nodes, leaf_count, made);
}

/// The collapse of the inner nodes one round made, [begin, end): their children are older.
template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_collapse_kernel(std::uint32_t begin, std::uint32_t end, std::uint32_t leaf_count,
                                     const PlocNodes nodes, const Aabb* leaf_box, PlocSubtree* sub,
                                     const PlocOptions opt) {
    const std::uint32_t q = begin + blockIdx.x * blockDim.x + threadIdx.x;
    if (q >= end) return;
    auto subtree = [&](std::uint32_t id) {
        return id < leaf_count ? ploc_leaf_subtree(leaf_box[id]) : sub[id - leaf_count];
    };
    sub[q] = ploc_collapse(nodes.box[q], subtree(nodes.left[q]), subtree(nodes.right[q]), opt, q == leaf_count - 2);
}

template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_place_kernel(std::uint32_t leaf_count, const PlocNodes nodes, const PlocSubtree* sub,
                                  PlocPlace* place) {
    const std::uint32_t x = blockIdx.x * blockDim.x + threadIdx.x;
    if (x >= 2 * leaf_count - 1) return;
    place[x] = ploc_place(x, leaf_count, nodes, sub);
}

template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_layout_kernel(std::uint32_t leaf_count, const PlocNodes nodes, const PlocSubtree* sub,
                                   const PlocPlace* place, const Aabb* leaf_box, BvhNode* out) {
    const std::uint32_t q = blockIdx.x * blockDim.x + threadIdx.x;
    if (q >= leaf_count - 1 || !place[leaf_count + q].kept) return;
    out[place[leaf_count + q].index] = ploc_layout_node(q, leaf_count, nodes, sub, place, leaf_box);
}

template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_slots_kernel(const SceneView scene, std::uint32_t leaf_count, const std::uint32_t* sorted,
                                  const PlocPlace* place, std::uint32_t* prim_order, LeafPrim* leaf_prims, int* depth) {
    const std::uint32_t s = blockIdx.x * blockDim.x + threadIdx.x;
    if (s >= leaf_count) return;
    const PlocPlace p = place[s];
    prim_order[p.first] = sorted[s];
    leaf_prims[p.first] = ploc_leaf_prim(scene, sorted[s]);
    atomicMax(depth, p.depth);
}

template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_single_leaf_kernel(const SceneView scene, BvhNode* out, std::uint32_t* order, LeafPrim* leaf) {
    const Aabb b = ploc_prim_box(scene, 0);
    BvhNode n{};
    n.lo0 = n.lo1 = b.lo;
    n.hi0 = n.hi1 = b.hi;
    n.count0 = n.count1 = 1;
    *out = n;
    *order = 0;
    *leaf = ploc_leaf_prim(scene, 0);
}

}  // namespace detail

/// Builds BVHs on the device; keeps its scratch arrays between builds (a second build of
/// the same size allocates nothing but the tree it returns). Use on one thread at a time.
class DeviceBvhBuilder {
public:
    explicit DeviceBvhBuilder(const PlocOptions& opt = {}) : opt_(opt) { check_ploc_options(opt); }

    /// The PLOC tree over `scene`'s spheres and triangles; `scene` must be a view of device
    /// arrays (DeviceScene::view()). Throws UsageError for a scene with format 1.3 shapes,
    /// CudaError on a CUDA failure, Error for a tree deeper than the traversal's stack.
    DeviceBvh build(const SceneView& scene, GpuBvhBuildTimes* times = nullptr) {
        if (scene.top_shape_count > 0) GPURT_THROW(UsageError, "the GPU BVH builder takes spheres and triangles only");
        DeviceBvh out;
        const std::uint32_t n = ploc_prim_count(scene);
        if (n == 0) return out;
        out.nodes.allocate(n > 1 ? n - 1 : 1);  // room for every inner node; node_count says how many are kept
        out.prim_order.allocate(n);
        out.leaf_prims.allocate(n);
        if (n == 1) {
            detail::ploc_single_leaf_kernel<>
                <<<1, 1>>>(scene, out.nodes.data(), out.prim_order.data(), out.leaf_prims.data());
            GPURT_CUDA_CHECK_LAUNCH("ploc_single_leaf_kernel");
            GPURT_CUDA_CHECK(cudaDeviceSynchronize());
            out.depth = 1;
            out.node_count = 1;
            return out;
        }
        reserve(n);
        Events ev;
        const unsigned g = detail::build_grid(n);
        GPURT_CUDA_CHECK(cudaEventRecord(ev.e[0]));

        // Boxes, bounds of the centres, codes.
        detail::ploc_boxes_kernel<><<<g, detail::k_build_block>>>(scene, n, prim_box_.data(), boxes_b_.data());
        GPURT_CUDA_CHECK_LAUNCH("ploc_boxes_kernel");
        std::size_t tb = temp_.size();
        GPURT_CUDA_CHECK(cub::DeviceReduce::Reduce(temp_.data(), tb, boxes_b_.data(), centres_.data(),
                                                   static_cast<int>(n), detail::AabbUnionOp{}, Aabb::empty()));
        detail::ploc_codes_kernel<>
            <<<g, detail::k_build_block>>>(n, prim_box_.data(), centres_.data(), code_.data(), index_.data());
        GPURT_CUDA_CHECK_LAUNCH("ploc_codes_kernel");
        GPURT_CUDA_CHECK(cudaEventRecord(ev.e[1]));

        // The stable radix sort over the 30 bits of the codes.
        tb = temp_.size();
        GPURT_CUDA_CHECK(cub::DeviceRadixSort::SortPairs(temp_.data(), tb, code_.data(), code_sorted_.data(),
                                                         index_.data(), sorted_.data(), static_cast<int>(n), 0, 30));
        GPURT_CUDA_CHECK(cudaEventRecord(ev.e[2]));

        // Leaves, then the rounds.
        detail::ploc_leaves_kernel<><<<g, detail::k_build_block>>>(n, sorted_.data(), prim_box_.data(),
                                                                   leaf_box_.data(), boxes_a_.data(), ids_a_.data());
        GPURT_CUDA_CHECK_LAUNCH("ploc_leaves_kernel");
        const PlocNodes nodes{left_.data(), right_.data(), node_box_.data(), parent_.data()};
        Aabb* boxes = boxes_a_.data();
        Aabb* next_boxes = boxes_b_.data();
        std::uint32_t* ids = ids_a_.data();
        std::uint32_t* next_ids = ids_b_.data();
        std::uint32_t count = n, made = 0;
        int rounds = 0;
        round_start_.assign(1, 0u);  // the inner nodes of round r: [round_start_[r], round_start_[r + 1])
        while (count > 1) {
            const unsigned gc = detail::build_grid(count), gf = detail::build_grid(count + 1);
            detail::ploc_nearest_kernel<><<<gc, detail::k_build_block>>>(count, boxes, opt_.radius, nearest_.data());
            detail::ploc_flags_kernel<><<<gf, detail::k_build_block>>>(count, nearest_.data(), flags_.data());
            tb = temp_.size();
            GPURT_CUDA_CHECK(cub::DeviceScan::ExclusiveSum(temp_.data(), tb, flags_.data(), scan_.data(),
                                                           static_cast<int>(count + 1)));
            detail::ploc_merge_kernel<><<<gc, detail::k_build_block>>>(count, nearest_.data(), scan_.data(), ids, boxes,
                                                                       next_ids, next_boxes, nodes, n, made);
            GPURT_CUDA_CHECK_LAUNCH("PLOC round");
            std::uint64_t total = 0;
            GPURT_CUDA_CHECK(cudaMemcpy(&total, scan_.data() + count, sizeof total, cudaMemcpyDeviceToHost));
            const std::uint32_t next = static_cast<std::uint32_t>(total & 0xffffffffu);
            made += static_cast<std::uint32_t>(total >> 32);
            if (next >= count) GPURT_THROW(Error, "PLOC round merged nothing (" + std::to_string(count) + " clusters)");
            count = next;
            round_start_.push_back(made);
            std::swap(boxes, next_boxes);
            std::swap(ids, next_ids);
            ++rounds;
        }
        GPURT_CUDA_CHECK(cudaEventRecord(ev.e[3]));

        // The collapse, round by round (children first); every id's place; the layout the
        // traversal reads; the leaves at their slots, and the depth.
        for (std::size_t r = 0; r + 1 < round_start_.size(); ++r) {
            const std::uint32_t b = round_start_[r], e = round_start_[r + 1];
            detail::ploc_collapse_kernel<><<<detail::build_grid(e - b), detail::k_build_block>>>(
                b, e, n, nodes, leaf_box_.data(), sub_.data(), opt_);
        }
        GPURT_CUDA_CHECK_LAUNCH("ploc_collapse_kernel");
        detail::ploc_place_kernel<>
            <<<detail::build_grid(2 * n - 1), detail::k_build_block>>>(n, nodes, sub_.data(), place_.data());
        GPURT_CUDA_CHECK_LAUNCH("ploc_place_kernel");
        detail::ploc_layout_kernel<><<<detail::build_grid(n - 1), detail::k_build_block>>>(
            n, nodes, sub_.data(), place_.data(), leaf_box_.data(), out.nodes.data());
        GPURT_CUDA_CHECK_LAUNCH("ploc_layout_kernel");
        GPURT_CUDA_CHECK(cudaMemsetAsync(depth_.data(), 0, sizeof(int)));
        detail::ploc_slots_kernel<><<<g, detail::k_build_block>>>(
            scene, n, sorted_.data(), place_.data(), out.prim_order.data(), out.leaf_prims.data(), depth_.data());
        GPURT_CUDA_CHECK_LAUNCH("ploc_slots_kernel");
        GPURT_CUDA_CHECK(cudaEventRecord(ev.e[4]));
        PlocSubtree root{};
        GPURT_CUDA_CHECK(cudaMemcpy(&root, sub_.data() + (n - 2), sizeof root, cudaMemcpyDeviceToHost));
        GPURT_CUDA_CHECK(cudaMemcpy(&out.depth, depth_.data(), sizeof(int), cudaMemcpyDeviceToHost));
        out.node_count = root.kept;
        if (out.depth > k_bvh_max_depth)
            GPURT_THROW(Error, "PLOC tree of depth " + std::to_string(out.depth) + " exceeds the traversal's " +
                                   std::to_string(k_bvh_max_depth) + " levels");
        if (times) {
            GPURT_CUDA_CHECK(cudaEventSynchronize(ev.e[4]));
            float* f[4] = {&times->codes_ms, &times->sort_ms, &times->cluster_ms, &times->layout_ms};
            for (int k = 0; k < 4; ++k) GPURT_CUDA_CHECK(cudaEventElapsedTime(f[k], ev.e[k], ev.e[k + 1]));
            GPURT_CUDA_CHECK(cudaEventElapsedTime(&times->total_ms, ev.e[0], ev.e[4]));
            times->rounds = rounds;
        }
        return out;
    }

private:
    struct Events {
        cudaEvent_t e[5] = {};
        Events() {
            for (cudaEvent_t& x : e) GPURT_CUDA_CHECK(cudaEventCreate(&x));
        }
        ~Events() {
            for (cudaEvent_t x : e) cudaEventDestroy(x);
        }
        Events(const Events&) = delete;
        Events& operator=(const Events&) = delete;
    };

    /// Scratch for `n` primitives (kept when already as large).
    void reserve(std::uint32_t n) {
        if (n <= capacity_) return;
        prim_box_.allocate(n);
        leaf_box_.allocate(n);
        boxes_a_.allocate(n);
        boxes_b_.allocate(n);
        centres_.allocate(1);
        code_.allocate(n);
        code_sorted_.allocate(n);
        index_.allocate(n);
        ids_a_.allocate(n);
        ids_b_.allocate(n);
        nearest_.allocate(n);
        flags_.allocate(n + 1);
        scan_.allocate(n + 1);
        left_.allocate(n - 1);
        right_.allocate(n - 1);
        node_box_.allocate(n - 1);
        parent_.allocate(2 * n - 1);
        sorted_.allocate(n);
        sub_.allocate(n - 1);
        place_.allocate(2 * n - 1);
        depth_.allocate(1);
        // CUB's scratch: the largest of the three calls' needs.
        std::size_t a = 0, b = 0, c = 0;
        GPURT_CUDA_CHECK(cub::DeviceReduce::Reduce(nullptr, a, boxes_b_.data(), centres_.data(), static_cast<int>(n),
                                                   detail::AabbUnionOp{}, Aabb::empty()));
        GPURT_CUDA_CHECK(cub::DeviceRadixSort::SortPairs(nullptr, b, code_.data(), code_sorted_.data(), index_.data(),
                                                         ids_a_.data(), static_cast<int>(n), 0, 30));
        GPURT_CUDA_CHECK(
            cub::DeviceScan::ExclusiveSum(nullptr, c, flags_.data(), scan_.data(), static_cast<int>(n + 1)));
        temp_.allocate(std::max({a, b, c, std::size_t{1}}));
        capacity_ = n;
    }

    PlocOptions opt_;
    std::uint32_t capacity_ = 0;
    DeviceBuffer<Aabb> prim_box_, leaf_box_, boxes_a_, boxes_b_, centres_, node_box_;
    DeviceBuffer<std::uint32_t> code_, code_sorted_, index_, ids_a_, ids_b_, nearest_, left_, right_, parent_;
    DeviceBuffer<std::uint64_t> flags_, scan_;
    DeviceBuffer<std::uint32_t> sorted_;
    DeviceBuffer<PlocSubtree> sub_;
    DeviceBuffer<PlocPlace> place_;
    std::vector<std::uint32_t> round_start_;
    DeviceBuffer<int> depth_;
    DeviceBuffer<std::uint8_t> temp_;
};

}  // namespace gpurt::cuda
