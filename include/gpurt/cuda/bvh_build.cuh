#pragma once
/// \file cuda/bvh_build.cuh
/// The BVH built on the GPU (issue 16, part 1): PLOC (ploc.hpp) over the spheres and
/// triangles of a scene already on the device. Boxes and Morton codes, CUB's radix sort, then
/// rounds of nearest-neighbour search and merge (one CUB prefix sum a round) until one
/// cluster is left, then the node layout of bvh.hpp that the traversal reads. The cluster
/// count lives on the device (PlocRoundState): the host queues the rounds without waiting
/// for each one's count (it reads the counts back behind the GPU, only to shrink the next
/// launches), and the last rounds, once few clusters are left, run in one kernel of one block
/// (ploc_tail_kernel) instead of four launches each. The steps are
/// ploc.hpp's, the very functions the host reference (cpu/ploc_builder.hpp) runs, so the two
/// trees are equal node for node (tests/gpu/test_gpu_bvh_build.cu). Needs nvcc. It includes
/// CUB: a file that includes it must not say `using namespace gpurt` at global scope (nvcc's
/// generated code names CUB's `cuda::std`, which gpurt::cuda would then make ambiguous).
#include "gpurt/cpu/ploc_builder.hpp"  // PlocOptions (host code, no threads)
#include "gpurt/cuda/check.hpp"
#include "gpurt/cuda/device_bvh.hpp"
#include "gpurt/ploc.hpp"

#include <cub/block/block_scan.cuh>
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
    float cluster_ms = 0.0f;  ///< leaves and the rounds of PLOC
    float layout_ms = 0.0f;   ///< the collapse into leaves, bvh.hpp's node layout, leaf slots and the depth
    float total_ms = 0.0f;
    int rounds = 0;
    int tail_rounds = 0;  ///< of those, the rounds the one-block tail kernel ran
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
    const Aabb b = sphere_triangle_box(scene, i);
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

/// The state of the rounds, on the device: clusters left, inner nodes made, rounds done, and
/// an error flag (a round merged nothing: impossible by ploc_nearest's total order). Round r
/// reads the clusters of buffer r % 2 and writes those of buffer (r + 1) % 2.
struct PlocRoundState {
    std::uint32_t count;
    std::uint32_t made;
    std::uint32_t rounds;
    std::uint32_t error;
};

/// The two cluster buffers (boxes and ids) the rounds alternate between.
struct PlocClusters {
    Aabb* boxes[2];
    std::uint32_t* ids[2];
};

template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_nearest_kernel(const PlocRoundState* st, const PlocClusters c, int radius,
                                    std::uint32_t* nearest) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    const std::uint32_t count = st->count;
    if (count <= 1 || i >= count) return;
    nearest[i] = ploc_nearest(i, count, c.boxes[st->rounds & 1u], radius);
}

/// flags[0 .. bound]: ploc_flags of the clusters, 0 beyond them (so the scan's entry `bound`
/// is the total whatever the count below the bound).
template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_flags_kernel(const PlocRoundState* st, std::uint32_t bound, const std::uint32_t* nearest,
                                  std::uint64_t* flags) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i > bound) return;
    const std::uint32_t count = st->count;
    flags[i] = count > 1 && i < count ? ploc_flags(i, nearest) : 0u;
}

/// The end of a round: the next count and the nodes made, from the scan's total.
__device__ inline void ploc_advance(PlocRoundState& s, std::uint64_t total, std::uint32_t* round_start) {
    const std::uint32_t next = static_cast<std::uint32_t>(total & 0xffffffffu);
    if (next >= s.count) {  // merged nothing: stop, the host reports it
        s.error = 1;
        s.count = 1;
        return;
    }
    s.count = next;
    s.made += static_cast<std::uint32_t>(total >> 32);
    ++s.rounds;
    round_start[s.rounds] = s.made;
}

/// The merge of a round that reads state `st` and leaves the next one in `next` (the other of
/// two slots, so that no thread reads a state another one is writing); `total` is the scan's
/// entry `bound`. A round queued after the last (one cluster left) copies the state on.
template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_merge_kernel(const PlocRoundState* st, PlocRoundState* next, const std::uint32_t* nearest,
                                  const std::uint64_t* scan, const std::uint64_t* total, const PlocClusters c,
                                  const PlocNodes nodes, std::uint32_t leaf_count, std::uint32_t* round_start) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    const PlocRoundState s = *st;
    if (i == 0) {
        PlocRoundState after = s;
        if (s.count > 1) ploc_advance(after, *total, round_start);
        *next = after;
    }
    if (s.count <= 1 || i >= s.count) return;
    const std::uint32_t from = s.rounds & 1u;
    ploc_merge(i, nearest, scan, c.ids[from], c.boxes[from], c.ids[from ^ 1u], c.boxes[from ^ 1u], nodes, leaf_count,
               s.made);
}

constexpr int k_tail_block = 1024;

/// The rounds from the current state to one cluster, in one block (for few clusters: each
/// round is then worth less than the launches of a round across the GPU). The same steps as
/// the kernels above, with __syncthreads between them and a block-wide scan.
template <int = 0>  // a template, so that every .cu file may include this header
__global__ void __launch_bounds__(k_tail_block)
    ploc_tail_kernel(PlocRoundState* st, const PlocClusters c, int radius, std::uint32_t* nearest, std::uint64_t* scan,
                     const PlocNodes nodes, std::uint32_t leaf_count, std::uint32_t* round_start) {
    using BlockScan = cub::BlockScan<std::uint64_t, k_tail_block>;
    __shared__ typename BlockScan::TempStorage scan_temp;
    __shared__ PlocRoundState s;
    __shared__ std::uint64_t total;
    const std::uint32_t tid = threadIdx.x;
    if (tid == 0) s = *st;
    __syncthreads();
    for (;;) {
        const std::uint32_t count = s.count;
        if (count <= 1) break;
        const std::uint32_t from = s.rounds & 1u;
        const Aabb* boxes = c.boxes[from];
        for (std::uint32_t i = tid; i < count; i += k_tail_block) nearest[i] = ploc_nearest(i, count, boxes, radius);
        __syncthreads();
        // exclusive scan of the flags: each thread a run of `per` clusters
        const std::uint32_t per = (count + k_tail_block - 1) / k_tail_block;
        const std::uint32_t lo = tid * per < count ? tid * per : count, hi = lo + per < count ? lo + per : count;
        std::uint64_t mine = 0;
        for (std::uint32_t i = lo; i < hi; ++i) mine += ploc_flags(i, nearest);
        std::uint64_t before = 0, sum = 0;
        BlockScan(scan_temp).ExclusiveSum(mine, before, sum);
        for (std::uint32_t i = lo; i < hi; ++i) {
            scan[i] = before;
            before += ploc_flags(i, nearest);
        }
        if (tid == 0) total = sum;
        __syncthreads();
        for (std::uint32_t i = tid; i < count; i += k_tail_block)
            ploc_merge(i, nearest, scan, c.ids[from], c.boxes[from], c.ids[from ^ 1u], c.boxes[from ^ 1u], nodes,
                       leaf_count, s.made);
        __syncthreads();
        if (tid == 0) ploc_advance(s, total, round_start);
        __syncthreads();
    }
    if (tid == 0) *st = s;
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

/// The collapse of rounds [first, last) of `round_start` (device) in one block, round after
/// round: for the last rounds, each of a few nodes.
template <int = 0>  // a template, so that every .cu file may include this header
__global__ void __launch_bounds__(k_tail_block)
    ploc_collapse_tail_kernel(const std::uint32_t* round_start, std::uint32_t first, std::uint32_t last,
                              std::uint32_t leaf_count, const PlocNodes nodes, const Aabb* leaf_box, PlocSubtree* sub,
                              const PlocOptions opt) {
    auto subtree = [&](std::uint32_t id) {
        return id < leaf_count ? ploc_leaf_subtree(leaf_box[id]) : sub[id - leaf_count];
    };
    for (std::uint32_t r = first; r < last; ++r) {
        const std::uint32_t b = round_start[r], e = round_start[r + 1];
        for (std::uint32_t q = b + threadIdx.x; q < e; q += k_tail_block)
            sub[q] =
                ploc_collapse(nodes.box[q], subtree(nodes.left[q]), subtree(nodes.right[q]), opt, q == leaf_count - 2);
        __syncthreads();
    }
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
    leaf_prims[p.first] = sphere_triangle_leaf(scene, sorted[s]);
    atomicMax(depth, p.depth);
}

template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_single_leaf_kernel(const SceneView scene, BvhNode* out, std::uint32_t* order, LeafPrim* leaf) {
    const Aabb b = sphere_triangle_box(scene, 0);
    BvhNode n{};
    n.lo0 = n.lo1 = b.lo;
    n.hi0 = n.hi1 = b.hi;
    n.count0 = n.count1 = 1;
    *out = n;
    *order = 0;
    *leaf = sphere_triangle_leaf(scene, 0);
}

}  // namespace detail

/// Builds BVHs on the device; keeps its scratch arrays between builds (a second build of
/// the same size allocates nothing but the tree it returns). Use on one thread at a time.
class DeviceBvhBuilder {
public:
    /// Clusters at or below which the rounds go to the one-block tail kernel.
    static constexpr std::uint32_t k_default_tail_clusters = 4096;

    explicit DeviceBvhBuilder(const PlocOptions& opt = {}) : opt_(opt) { check_ploc_options(opt); }

    /// Sets the clusters at or below which the rounds run in one block (0: never; the
    /// benchmark sweeps it). The tree is the same whatever it is.
    void set_tail_clusters(std::uint32_t n) { tail_clusters_ = n; }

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
        Events<5> ev;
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
        const detail::PlocClusters clusters{{boxes_a_.data(), boxes_b_.data()}, {ids_a_.data(), ids_b_.data()}};
        const detail::PlocRoundState start{n, 0u, 0u, 0u};
        GPURT_CUDA_CHECK(cudaMemcpyAsync(state_.data(), &start, sizeof start, cudaMemcpyHostToDevice));  // slot 0
        GPURT_CUDA_CHECK(cudaMemsetAsync(round_start_d_.data(), 0, sizeof(std::uint32_t)));
        // Rounds across the GPU while many clusters are left: four launches each, queued without
        // waiting. Round q reads state slot q % 2 and writes the other. `bound` is the last count
        // the host has seen (the launches' size; the kernels read the true count): every
        // k_every-th round's state is read back into pinned memory behind the GPU, and the host
        // waits only when k_ahead of those are still on their way.
        constexpr int k_ring = 8, k_every = 2, k_ahead = 2;
        std::uint32_t bound = n;
        int queued = 0, asked = 0, seen = 0;
        Events<k_ring> ring;
        while (bound > std::max(tail_clusters_, 1u)) {
            detail::PlocRoundState* st = state_.data() + (queued & 1);
            detail::PlocRoundState* next = state_.data() + ((queued + 1) & 1);
            const unsigned gb = detail::build_grid(bound), gf = detail::build_grid(bound + 1);
            detail::ploc_nearest_kernel<><<<gb, detail::k_build_block>>>(st, clusters, opt_.radius, nearest_.data());
            detail::ploc_flags_kernel<><<<gf, detail::k_build_block>>>(st, bound, nearest_.data(), flags_.data());
            tb = temp_.size();
            GPURT_CUDA_CHECK(cub::DeviceScan::ExclusiveSum(temp_.data(), tb, flags_.data(), scan_.data(),
                                                           static_cast<int>(bound + 1)));
            detail::ploc_merge_kernel<><<<gb, detail::k_build_block>>>(st, next, nearest_.data(), scan_.data(),
                                                                       scan_.data() + bound, clusters, nodes, n,
                                                                       round_start_d_.data());
            GPURT_CUDA_CHECK_LAUNCH("PLOC round");
            ++queued;
            if (queued % k_every == 0) {
                GPURT_CUDA_CHECK(cudaMemcpyAsync(seen_.get() + asked % k_ring, next, sizeof(detail::PlocRoundState),
                                                 cudaMemcpyDeviceToHost));
                GPURT_CUDA_CHECK(cudaEventRecord(ring.e[asked % k_ring]));
                ++asked;
            }
            while (seen < asked) {
                if (asked - seen > k_ahead) {
                    GPURT_CUDA_CHECK(cudaEventSynchronize(ring.e[seen % k_ring]));
                } else {
                    const cudaError_t q = cudaEventQuery(ring.e[seen % k_ring]);
                    if (q == cudaErrorNotReady) break;
                    GPURT_CUDA_CHECK(q);
                }
                bound = std::min(bound, seen_.get()[seen % k_ring].count);
                ++seen;
            }
        }
        detail::PlocRoundState* const last = state_.data() + (queued & 1);
        // The last rounds in one block.
        detail::ploc_tail_kernel<><<<1, detail::k_tail_block>>>(last, clusters, opt_.radius, nearest_.data(),
                                                                scan_.data(), nodes, n, round_start_d_.data());
        GPURT_CUDA_CHECK_LAUNCH("ploc_tail_kernel");
        detail::PlocRoundState end{};
        GPURT_CUDA_CHECK(cudaMemcpy(&end, last, sizeof end, cudaMemcpyDeviceToHost));
        if (end.error != 0 || end.count != 1 || end.made != n - 1)
            GPURT_THROW(Error, "PLOC round merged nothing (" + std::to_string(n) + " primitives, " +
                                   std::to_string(end.rounds) + " rounds)");
        const int rounds = static_cast<int>(end.rounds);
        round_start_.resize(end.rounds + 1u);
        GPURT_CUDA_CHECK(cudaMemcpy(round_start_.data(), round_start_d_.data(),
                                    round_start_.size() * sizeof(std::uint32_t), cudaMemcpyDeviceToHost));
        const int tail_rounds = rounds - std::min(rounds, queued);  // the rounds after those the host queued
        GPURT_CUDA_CHECK(cudaEventRecord(ev.e[3]));

        // The collapse, round by round (children first): a launch for each round of many nodes,
        // then one block for all the rounds after; every id's place; the layout the traversal
        // reads; the leaves at their slots, and the depth.
        std::size_t r = 0;
        for (; r + 1 < round_start_.size(); ++r) {
            const std::uint32_t b = round_start_[r], e = round_start_[r + 1];
            if (e - b < static_cast<std::uint32_t>(detail::k_tail_block)) break;
            detail::ploc_collapse_kernel<><<<detail::build_grid(e - b), detail::k_build_block>>>(
                b, e, n, nodes, leaf_box_.data(), sub_.data(), opt_);
        }
        if (r + 1 < round_start_.size())
            detail::ploc_collapse_tail_kernel<><<<1, detail::k_tail_block>>>(
                round_start_d_.data(), static_cast<std::uint32_t>(r),
                static_cast<std::uint32_t>(round_start_.size() - 1), n, nodes, leaf_box_.data(), sub_.data(), opt_);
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
            times->tail_rounds = tail_rounds;
        }
        return out;
    }

private:
    template <int N>
    struct Events {
        cudaEvent_t e[N] = {};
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
        state_.allocate(2);
        seen_.allocate(8);
        round_start_d_.allocate(n);  // at most n − 1 rounds (each merges once or more), and the 0 before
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

    /// Pinned host memory for the states read back behind the GPU (allocated by reserve).
    struct PinnedStates {
        detail::PlocRoundState* p = nullptr;
        PinnedStates() = default;
        ~PinnedStates() {
            if (p) cudaFreeHost(p);
        }
        PinnedStates(const PinnedStates&) = delete;
        PinnedStates& operator=(const PinnedStates&) = delete;
        void allocate(std::size_t n) {
            if (!p) GPURT_CUDA_CHECK(cudaMallocHost(&p, n * sizeof(detail::PlocRoundState)));
        }
        detail::PlocRoundState* get() const { return p; }
    };

    PlocOptions opt_;
    std::uint32_t tail_clusters_ = k_default_tail_clusters;
    std::uint32_t capacity_ = 0;
    DeviceBuffer<detail::PlocRoundState> state_;
    DeviceBuffer<std::uint32_t> round_start_d_;
    PinnedStates seen_;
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
