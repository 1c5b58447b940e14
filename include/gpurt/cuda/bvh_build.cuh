#pragma once
/// \file cuda/bvh_build.cuh
/// The BVH built on the GPU (issue 16, part 1): PLOC (ploc.hpp) over the spheres and
/// triangles of a scene already on the device. Boxes and Morton codes, CUB's radix sort, then
/// rounds of nearest-neighbour search and merge until one cluster is left (tiles of clusters
/// with their neighbours in shared memory and a single-pass prefix sum: ploc_round_tile), all
/// of them in one cooperative launch (ploc_rounds_kernel; a launch a round where the device
/// cannot), the last ones, once few clusters are left, in one block (ploc_tail_kernel); then
/// the node layout of bvh.hpp that the traversal reads, every node at once (ploc_emit_kernel).
/// The cluster count lives on the device (PlocRoundState), and the host waits once, at the
/// end. The steps are
/// ploc.hpp's, the very functions the host reference (cpu/ploc_builder.hpp) runs, so the two
/// trees are equal node for node (tests/gpu/test_gpu_bvh_build.cu). Needs nvcc. It includes
/// CUB: a file that includes it must not say `using namespace gpurt` at global scope (nvcc's
/// generated code names CUB's `cuda::std`, which gpurt::cuda would then make ambiguous).
#include "gpurt/cpu/ploc_builder.hpp"  // PlocOptions (host code, no threads)
#include "gpurt/cuda/check.hpp"
#include "gpurt/cuda/device_bvh.hpp"
#include "gpurt/ploc.hpp"
#include "gpurt/ploc_treelet.hpp"

#include <cooperative_groups.h>
#include <cub/block/block_scan.cuh>
#include <cub/device/device_radix_sort.cuh>
#include <cub/device/device_reduce.cuh>
#include <cuda/atomic>

#include <algorithm>
#include <cstdint>
#include <string>

namespace gpurt::cuda {

/// Where a device build spent its time (CUDA events), in milliseconds.
struct GpuBvhBuildTimes {
    float codes_ms = 0.0f;    ///< primitive boxes, bounds of their centres, Morton codes
    float sort_ms = 0.0f;     ///< the radix sort of the codes
    float cluster_ms = 0.0f;  ///< leaves and the rounds of PLOC
    float treelet_ms = 0.0f;  ///< the treelet passes (none by default)
    float layout_ms = 0.0f;   ///< bvh.hpp's node layout, leaf slots and the depth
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
    std::uint32_t tail_rounds;  ///< of the rounds, those the one-block tail kernel ran
};

/// The two cluster buffers (boxes and ids) the rounds alternate between.
struct PlocClusters {
    Aabb* boxes[2];
    std::uint32_t* ids[2];
};

/// The end of a round: the next count and the nodes made, from the scan's total.
__device__ inline void ploc_advance(PlocRoundState& s, std::uint64_t total) {
    const std::uint32_t next = static_cast<std::uint32_t>(total & 0xffffffffu);
    if (next >= s.count) {  // merged nothing: stop, the host reports it
        s.error = 1;
        s.count = 1;
        return;
    }
    s.count = next;
    s.made += static_cast<std::uint32_t>(total >> 32);
    ++s.rounds;
}

/// What the host reads back at the end of a build, in one wait.
struct PlocFinish {
    PlocRoundState end;
    PlocSubtree root;
    int depth;
};

/// Clusters a block of the round kernel takes (one a thread).
constexpr int k_round_block = 256;

/// Tiles of k_round_block clusters that `count` clusters make.
GPURT_HD GPURT_INLINE std::uint32_t ploc_tiles(std::uint32_t count) {
    return (count + k_round_block - 1) / k_round_block;
}

/// The tiles of a round kernel publish their sums for the tiles after them (a single-pass
/// prefix sum with decoupled look-back, Merrill and Garland 2016): state 0 nothing yet, 1 the
/// tile's own sum in `aggregate`, 2 the sum of it and every tile before in `inclusive`. The
/// states alternate between two arrays by the round's parity: a round clears the other array
/// for the round after it.
struct PlocTiles {
    std::uint32_t* state[2];
    std::uint64_t* aggregate;
    std::uint64_t* inclusive;
};

__device__ inline void ploc_publish(std::uint32_t* state, std::uint64_t* value, std::uint64_t v, std::uint32_t s) {
    ::cuda::atomic_ref<std::uint64_t, ::cuda::thread_scope_device>(*value).store(v, ::cuda::memory_order_relaxed);
    ::cuda::atomic_ref<std::uint32_t, ::cuda::thread_scope_device>(*state).store(s, ::cuda::memory_order_release);
}

/// The sum of the flags of every tile before tile t (t > 0), by the 32 lanes of one warp, each
/// watching one of the 32 tiles before the window's end; publishes t's own sum first.
__device__ inline std::uint64_t ploc_look_back(const PlocTiles& tiles, std::uint32_t* state, std::uint32_t t,
                                               std::uint64_t aggregate) {
    const unsigned lane = threadIdx.x & 31u;
    if (lane == 0) ploc_publish(state + t, tiles.aggregate + t, aggregate, 1u);
    std::uint64_t before = 0;
    for (std::int64_t end = static_cast<std::int64_t>(t) - 1;; end -= 32) {
        const std::int64_t u = end - static_cast<std::int64_t>(lane);
        std::uint32_t s = 2u;  // before tile 0: a sum of nothing, complete
        std::uint64_t v = 0;
        if (u >= 0) {
            ::cuda::atomic_ref<std::uint32_t, ::cuda::thread_scope_device> st(state[u]);
            while ((s = st.load(::cuda::memory_order_acquire)) == 0u) {}
            std::uint64_t* from = s == 2u ? tiles.inclusive + u : tiles.aggregate + u;
            v = ::cuda::atomic_ref<std::uint64_t, ::cuda::thread_scope_device>(*from).load(
                ::cuda::memory_order_relaxed);
        }
        const unsigned complete = __ballot_sync(0xffffffffu, s == 2u);
        const unsigned stop = complete != 0u ? static_cast<unsigned>(__ffs(static_cast<int>(complete))) - 1u : 31u;
        std::uint64_t part = lane <= stop ? v : 0u;  // the tiles up to the nearest complete one
        for (int o = 16; o > 0; o >>= 1) part += __shfl_xor_sync(0xffffffffu, part, o);
        before += part;
        if (complete != 0u) break;
    }
    if (lane == 0) ploc_publish(state + t, tiles.inclusive + t, before + aggregate, 2u);
    return before;
}

/// Tile t of a round (PLOC++'s fused round, Meister and Bittner 2022) from state `s` (more than
/// one cluster, tile t not beyond them): the block holds the boxes of the tile's k_round_block
/// clusters and 2·radius on either side in shared memory (`smem`), finds the neighbours of its
/// clusters and radius on either side (those the mutual test reads), sums the flags over the
/// block and, by the look-back, over the tiles before, and merges. The thread of the last
/// cluster leaves the next state in `next`. `parity`: the round's index mod 2, for the tile
/// states.
template <class BlockScan>
__device__ inline void ploc_round_tile(const PlocRoundState& s, PlocRoundState* next, const PlocClusters& c, int radius,
                                       const PlocNodes& nodes, std::uint32_t leaf_count, const PlocTiles& tiles,
                                       std::uint32_t parity, const PlocOptions& opt, std::uint32_t t,
                                       typename BlockScan::TempStorage& scan_temp, std::uint64_t& block_before,
                                       unsigned char* smem) {
    const std::uint32_t tid = threadIdx.x;
    const std::uint32_t count = s.count, b = t * k_round_block;
    const std::uint32_t r = static_cast<std::uint32_t>(radius);
    const std::uint32_t box_lo = b > 2u * r ? b - 2u * r : 0u;
    const std::uint32_t box_hi = count - b > k_round_block + 2u * r ? b + k_round_block + 2u * r : count;
    const std::uint32_t near_lo = b > r ? b - r : 0u;
    const std::uint32_t near_hi = count - b > k_round_block + r ? b + k_round_block + r : count;
    Aabb* box_s = reinterpret_cast<Aabb*>(smem);
    std::uint32_t* near_s = reinterpret_cast<std::uint32_t*>(box_s + (k_round_block + 4u * r));
    const std::uint32_t from = s.rounds & 1u;
    for (std::uint32_t x = box_lo + tid; x < box_hi; x += k_round_block) box_s[x - box_lo] = c.boxes[from][x];
    __syncthreads();
    const PlocWindow<Aabb> boxes{box_s, box_lo};
    for (std::uint32_t x = near_lo + tid; x < near_hi; x += k_round_block)
        near_s[x - near_lo] = ploc_nearest(x, count, boxes, radius);
    __syncthreads();
    const PlocWindow<std::uint32_t> nearest{near_s, near_lo};
    const std::uint32_t i = b + tid;
    const std::uint64_t f = i < count ? ploc_flags(i, nearest) : 0u;
    std::uint64_t mine = 0, sum = 0;
    BlockScan(scan_temp).ExclusiveSum(f, mine, sum);
    if (tid < 32u) {
        std::uint64_t before = 0;
        if (t == 0) {
            if (tid == 0) ploc_publish(tiles.state[parity], tiles.inclusive, sum, 2u);
        } else {
            before = ploc_look_back(tiles, tiles.state[parity], t, sum);
        }
        if (tid == 0) block_before = before;
    }
    __syncthreads();
    if (i < count) {
        const std::uint64_t scan_i = block_before + mine;
        ploc_merge_at(i, nearest[i], f, scan_i, c.ids[from], boxes, c.ids[from ^ 1u], c.boxes[from ^ 1u], nodes,
                      leaf_count, s.made, opt);
        if (i == count - 1) {
            PlocRoundState after = s;
            ploc_advance(after, scan_i + f);
            *next = after;
        }
    }
    __syncthreads();  // the shared memory is free again
}

/// One round across the GPU in one launch: a block a tile. A round queued after the last (one
/// cluster left) copies the state on.
template <int = 0>  // a template, so that every .cu file may include this header
__global__ void __launch_bounds__(k_round_block)
    ploc_round_kernel(const PlocRoundState* st, PlocRoundState* next, const PlocClusters c, int radius,
                      const PlocNodes nodes, std::uint32_t leaf_count, const PlocTiles tiles, std::uint32_t parity,
                      const PlocOptions opt) {
    using BlockScan = cub::BlockScan<std::uint64_t, k_round_block>;
    __shared__ typename BlockScan::TempStorage scan_temp;
    __shared__ std::uint64_t block_before;
    extern __shared__ unsigned char ploc_shared[];  // the boxes, then the neighbours
    const std::uint32_t t = blockIdx.x;
    if (threadIdx.x == 0) tiles.state[parity ^ 1u][t] = 0u;  // for the next round (the last one to read it is done)
    const PlocRoundState s = *st;
    if (s.count <= 1) {
        if (t == 0 && threadIdx.x == 0) *next = s;
        return;
    }
    if (t * k_round_block >= s.count) return;
    ploc_round_tile<BlockScan>(s, next, c, radius, nodes, leaf_count, tiles, parity, opt, t, scan_temp, block_before,
                               ploc_shared);
}

/// Every round while more than `until` clusters (and more than one) are left, in one
/// cooperative launch: the blocks (all resident at once) take the tiles of a round in turn and
/// wait for each other between rounds (grid.sync, which also makes the round's writes visible
/// to the next). Round q reads state slot q % 2, as the launches of ploc_round_kernel do; the
/// state it stops at is left in slot 0.
template <int = 0>  // a template, so that every .cu file may include this header
__global__ void __launch_bounds__(k_round_block)
    ploc_rounds_kernel(PlocRoundState* state, const PlocClusters c, int radius, const PlocNodes nodes,
                       std::uint32_t leaf_count, const PlocTiles tiles, const PlocOptions opt, std::uint32_t until) {
    using BlockScan = cub::BlockScan<std::uint64_t, k_round_block>;
    __shared__ typename BlockScan::TempStorage scan_temp;
    __shared__ std::uint64_t block_before;
    extern __shared__ unsigned char ploc_shared[];
    cooperative_groups::grid_group grid = cooperative_groups::this_grid();
    for (std::uint32_t parity = 0;; parity ^= 1u) {
        const PlocRoundState s = state[parity];
        if (s.count <= until || s.count <= 1) {  // the same state, so the same answer, in every block
            if (parity == 1u && blockIdx.x == 0 && threadIdx.x == 0) state[0] = s;  // the end state in slot 0
            break;
        }
        const std::uint32_t tile_count = ploc_tiles(s.count);
        for (std::uint32_t t = blockIdx.x; t < tile_count; t += gridDim.x) {
            if (threadIdx.x == 0) tiles.state[parity ^ 1u][t] = 0u;  // for the next round
            ploc_round_tile<BlockScan>(s, state + (parity ^ 1u), c, radius, nodes, leaf_count, tiles, parity, opt, t,
                                       scan_temp, block_before, ploc_shared);
        }
        grid.sync();
    }
}

/// Shared memory of the round kernel for `radius`.
inline std::size_t ploc_round_shared(int radius) {
    const std::size_t r = static_cast<std::size_t>(radius);
    return (k_round_block + 4 * r) * sizeof(Aabb) + (k_round_block + 2 * r) * sizeof(std::uint32_t);
}

constexpr int k_tail_block = 1024;

/// The rounds from the current state to one cluster, in one block (for few clusters: each
/// round is then worth less than a launch across the GPU). The same steps as the round kernel,
/// with __syncthreads between them and a block-wide scan.
template <int = 0>  // a template, so that every .cu file may include this header
__global__ void __launch_bounds__(k_tail_block)
    ploc_tail_kernel(PlocRoundState* st, const PlocClusters c, int radius, std::uint32_t* nearest, std::uint64_t* scan,
                     const PlocNodes nodes, std::uint32_t leaf_count, const PlocOptions opt) {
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
            ploc_merge(i, nearest, scan, c.ids[from], boxes, c.ids[from ^ 1u], c.boxes[from ^ 1u], nodes, leaf_count,
                       s.made, opt);
        __syncthreads();
        if (tid == 0) {
            ploc_advance(s, total);
            ++s.tail_rounds;
        }
        __syncthreads();
    }
    if (tid == 0) *st = s;
}

/// Threads a block of the treelet kernel has (a warp shares each treelet).
constexpr int k_treelet_block = 256;

/// One pass of treelet restructuring (ploc_treelet.hpp), bottom-up: a thread a leaf climbs
/// towards the root; at each inner node the first of its two children's threads to arrive
/// stops, the second goes on, so a node is taken once both subtrees below it are done. A warp
/// takes the treelets its threads stand at one after another, all 32 threads on each: one
/// finds its leaves (ploc_treelet_form, into shared memory); then a thread a leaf and a thread
/// a subset's area; then the subsets size by size, a group of threads on each subset's splits
/// where a size has few subsets (the one of all seven leaves: 32 threads on 63 splits); and
/// the thread that stands there rewrites the nodes (ploc_treelet_commit). What other threads
/// wrote in this launch is read past L1 (ploc_fresh), and each thread's writes are fenced
/// before its arrival is counted. `visits` (one counter an inner node) starts at zero.
template <int = 0>  // a template, so that every .cu file may include this header
__global__ void __launch_bounds__(k_treelet_block)
    ploc_treelet_kernel(const PlocRoundState* end, const PlocNodes nodes, std::uint32_t leaf_count,
                        const Aabb* leaf_box, std::uint32_t* visits, const PlocOptions opt) {
    if (end->error != 0 || end->made != leaf_count - 1) return;  // no whole tree (the host reports it)
    __shared__ PlocTreeletTable tables[k_treelet_block / 32];
    __shared__ PlocTreelet treelets[k_treelet_block / 32];
    // The subsets of seven leaves by size, then value; `by_size_first[k]`: where size k starts.
    __shared__ std::uint8_t by_size[k_treelet_subsets];
    __shared__ std::uint8_t by_size_first[k_treelet_max_leaves + 2];
    if (threadIdx.x > 0 && threadIdx.x < k_treelet_subsets) {
        const int size = __popc(threadIdx.x);
        int rank = 0;
        for (int x = 1; x < k_treelet_subsets; ++x) rank += __popc(x) < size || (__popc(x) == size && x < threadIdx.x);
        by_size[rank] = static_cast<std::uint8_t>(threadIdx.x);
    }
    if (threadIdx.x < k_treelet_max_leaves + 2) {
        int below = 0;
        for (int x = 1; x < k_treelet_subsets; ++x) below += __popc(x) < static_cast<int>(threadIdx.x);
        by_size_first[threadIdx.x] = static_cast<std::uint8_t>(below);
    }
    __syncthreads();
    PlocTreeletTable& tab = tables[threadIdx.x / 32u];
    PlocTreelet& t = treelets[threadIdx.x / 32u];
    const unsigned lane = threadIdx.x & 31u;
    const std::uint32_t root = 2u * leaf_count - 2u;
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    bool climbing = i < leaf_count;
    std::uint32_t id = i;
    for (;;) {
        bool take = false;
        if (climbing) {
            const std::uint32_t up = ploc_fresh(nodes.parent + id);
            __threadfence();  // this thread's rewrites below `up` before its arrival
            if (atomicAdd(visits + (up - leaf_count), 1u) == 0) {
                climbing = false;  // the other child's thread takes it
            } else {
                __threadfence();  // the other subtree's rewrites, as its thread left them
                id = up;
                take = ploc_treelet_root(up - leaf_count, nodes, opt);
            }
        }
        const unsigned taken = __ballot_sync(0xffffffffu, take);
        if (taken != 0) __syncwarp();  // the owners' acquire (their fence) ordered before lane 0's reads
        for (unsigned todo = taken; todo != 0; todo &= todo - 1u) {
            const int owner = __ffs(static_cast<int>(todo)) - 1;
            const std::uint32_t q = __shfl_sync(0xffffffffu, id, owner) - leaf_count;
            if (lane == 0) ploc_treelet_form(q, leaf_count, nodes, leaf_box, opt.treelet_leaves, t);
            __syncwarp();
            if (lane < static_cast<unsigned>(t.leaves))
                ploc_treelet_leaf(static_cast<int>(lane), t, leaf_count, nodes, tab);
            __syncwarp();
            const std::uint32_t all = (1u << t.leaves) - 1u;
            for (std::uint32_t s = lane; s <= all; s += 32u)
                if (popcount_u32(s) >= 2) ploc_treelet_area(s, tab);
            __syncwarp();
            for (int size = 2; size <= t.leaves; ++size) {
                const std::uint32_t first = by_size_first[size];
                const std::uint32_t count = by_size_first[size + 1] - first;  // of seven leaves (fewer: some skipped)
                const std::uint32_t splits = (1u << (size - 1)) - 1u;  // ploc_treelet_splits of a subset of `size`
                std::uint32_t g = 1;                                   // threads a subset, a power of two
                while (4u * g * count <= 64u && 2u * g <= splits) g *= 2u;
                for (std::uint32_t base = 0; base < count * g; base += 32u) {
                    const std::uint32_t slot = base + lane;
                    const std::uint32_t s = slot < count * g ? by_size[first + slot / g] : 0u;
                    const bool have = s != 0 && s <= all;
                    const std::uint32_t c = slot % g;
                    PlocTreeletPick p{infinity_f(), 0u};
                    if (have) p = ploc_treelet_best(s, c * splits / g, (c + 1u) * splits / g, tab, opt);
                    for (std::uint32_t o = 1; o < g; o <<= 1) {
                        const PlocTreeletPick other{__shfl_xor_sync(0xffffffffu, p.cost, o),
                                                    __shfl_xor_sync(0xffffffffu, p.key, o)};
                        if (ploc_treelet_before(other, p)) p = other;
                    }
                    if (have && c == 0) ploc_treelet_choose(s, p, tab, opt, s == all && q == leaf_count - 2u);
                }
                __syncwarp();
            }
            if (lane == static_cast<unsigned>(owner)) ploc_treelet_commit(t, tab, leaf_count, nodes, opt);
            __syncwarp();
        }
        if (climbing && id == root) climbing = false;
        if (!__any_sync(0xffffffffu, climbing)) break;
    }
}

/// The layout of every inner node at once (ploc_emit: each walks to the root for its place),
/// with the deepest leaf of each warp taken to `depth`.
template <int = 0>  // a template, so that every .cu file may include this header
__global__ void ploc_emit_kernel(const SceneView scene, std::uint32_t leaf_count, const PlocRoundState* end,
                                 const PlocNodes nodes, const Aabb* leaf_box, const std::uint32_t* sorted,
                                 const PlocLayout out, int* depth) {
    if (end->error != 0 || end->made != leaf_count - 1) return;  // no whole tree to lay out (the host reports it)
    const std::uint32_t q = blockIdx.x * blockDim.x + threadIdx.x;
    const int d = q < leaf_count - 1 ? ploc_emit(q, leaf_count, nodes, leaf_box, sorted, scene, out) : 0;
    int deepest = d;
    for (int o = 16; o > 0; o >>= 1) deepest = max(deepest, __shfl_xor_sync(0xffffffffu, deepest, o));
    if ((threadIdx.x & 31u) == 0 && deepest > 0) atomicMax(depth, deepest);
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
    /// Clusters at or below which the rounds go to the one-block tail kernel. With the rounds in
    /// one cooperative launch, 1,024 built fastest (the dragon 1.006 ms against 1.082 at 4,096
    /// and 1.026 with no tail, the bunny 0.340 against 0.403, on the H200; docs/performance.md).
    static constexpr std::uint32_t k_default_tail_clusters = 1024;

    explicit DeviceBvhBuilder(const PlocOptions& opt = {}) : opt_(opt) { check_ploc_options(opt); }

    /// Sets the clusters at or below which the rounds run in one block (0: never; the
    /// benchmark sweeps it). The tree is the same whatever it is.
    void set_tail_clusters(std::uint32_t n) { tail_clusters_ = n; }

    /// Whether the rounds across the GPU run in one cooperative launch (the default, where the
    /// device can) or in a launch each (the benchmark and the tests compare them). The tree is
    /// the same either way.
    void set_cooperative(bool on) { cooperative_ = on; }

    /// At most this many blocks in the cooperative launch (0: as many as the device holds at
    /// once); the tests take few, so that each block walks many tiles of a round.
    void set_cooperative_blocks(int max_blocks) { cooperative_blocks_ = max_blocks; }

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
        Events<6> ev;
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
        const PlocNodes nodes{left_.data(), right_.data(), node_box_.data(), sub_.data(), parent_.data()};
        const detail::PlocClusters clusters{{boxes_a_.data(), boxes_b_.data()}, {ids_a_.data(), ids_b_.data()}};
        const detail::PlocTiles tiles{
            {tile_state_.data(), tile_state_.data() + tiles_}, tile_sum_.data(), tile_sum_.data() + tiles_};
        const detail::PlocRoundState start{n, 0u, 0u, 0u, 0u};
        GPURT_CUDA_CHECK(cudaMemcpyAsync(state_.data(), &start, sizeof start, cudaMemcpyHostToDevice));  // slot 0
        GPURT_CUDA_CHECK(cudaMemsetAsync(tile_state_.data(), 0, tiles_ * sizeof(std::uint32_t)));        // round 0's
        const std::size_t shared = detail::ploc_round_shared(opt_.radius);
        const std::uint32_t until = std::max(tail_clusters_, 1u);
        detail::PlocRoundState* last = state_.data();
        bool rounds_done = n <= until;  // few enough clusters for the one-block tail from the start
        int coop_grid = cooperative_ && !rounds_done ? cooperative_grid(shared, n) : 0;
        if (cooperative_blocks_ > 0) coop_grid = std::min(coop_grid, cooperative_blocks_);
        if (coop_grid > 0) {
            // Every round across the GPU in one cooperative launch; the state it stops at is in slot 0.
            detail::PlocRoundState* state = state_.data();
            int radius = opt_.radius;
            std::uint32_t leaf_count = n;
            PlocOptions opt = opt_;
            std::uint32_t until_arg = until;
            PlocNodes nodes_arg = nodes;
            detail::PlocClusters clusters_arg = clusters;
            detail::PlocTiles tiles_arg = tiles;
            void* args[] = {&state, &clusters_arg, &radius, &nodes_arg, &leaf_count, &tiles_arg, &opt, &until_arg};
            const cudaError_t e = cudaLaunchCooperativeKernel(
                reinterpret_cast<const void*>(&detail::ploc_rounds_kernel<0>), dim3(static_cast<unsigned>(coop_grid)),
                dim3(detail::k_round_block), args, shared, nullptr);
            if (e == cudaSuccess) rounds_done = true;
            else (void)cudaGetLastError();  // not launched (too large where the GPU is shared, say): a launch a round
        }
        if (!rounds_done) {
            // Rounds across the GPU while many clusters are left, one launch each, queued without
            // waiting. Round q reads state slot q % 2 and writes the other. `bound` is the last count
            // the host has seen (the launches' size; the kernels read the true count): every
            // k_every-th round's state is read back into pinned memory behind the GPU, and the host
            // waits only when k_ahead of those are still on their way.
            constexpr int k_ring = 8, k_every = 2, k_ahead = 2;
            std::uint32_t bound = n;
            int queued = 0, asked = 0, seen = 0;
            Events<k_ring> ring;
            while (bound > until) {
                const unsigned parity = static_cast<unsigned>(queued) & 1u;
                detail::PlocRoundState* st = state_.data() + parity;
                detail::PlocRoundState* next = state_.data() + (parity ^ 1u);
                const unsigned grid = detail::ploc_tiles(bound);
                detail::ploc_round_kernel<><<<grid, detail::k_round_block, shared>>>(st, next, clusters, opt_.radius,
                                                                                     nodes, n, tiles, parity, opt_);
                GPURT_CUDA_CHECK_LAUNCH("ploc_round_kernel");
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
            last = state_.data() + (queued & 1);
        }
        // The last rounds in one block.
        detail::ploc_tail_kernel<>
            <<<1, detail::k_tail_block>>>(last, clusters, opt_.radius, nearest_.data(), scan_.data(), nodes, n, opt_);
        GPURT_CUDA_CHECK_LAUNCH("ploc_tail_kernel");
        GPURT_CUDA_CHECK(cudaEventRecord(ev.e[3]));

        // Treelet restructuring, a launch a pass, bottom-up from the leaves.
        for (int pass = 0; pass < opt_.treelet_passes; ++pass) {
            GPURT_CUDA_CHECK(cudaMemsetAsync(visits_.data(), 0, (n - 1) * sizeof(std::uint32_t)));
            detail::ploc_treelet_kernel<>
                <<<(n + detail::k_treelet_block - 1) / detail::k_treelet_block, detail::k_treelet_block>>>(
                    last, nodes, n, leaf_box_.data(), visits_.data(), opt_);
            GPURT_CUDA_CHECK_LAUNCH("ploc_treelet_kernel");
        }
        GPURT_CUDA_CHECK(cudaEventRecord(ev.e[4]));

        // The layout: every inner node at once (each finds its place by a walk to the root),
        // queued behind the rounds without a wait; it does nothing if the rounds failed.
        GPURT_CUDA_CHECK(cudaMemsetAsync(depth_.data(), 0, sizeof(int)));
        detail::ploc_emit_kernel<><<<detail::build_grid(n - 1), detail::k_build_block>>>(
            scene, n, last, nodes, leaf_box_.data(), sorted_.data(),
            {out.nodes.data(), out.prim_order.data(), out.leaf_prims.data()}, depth_.data());
        GPURT_CUDA_CHECK_LAUNCH("ploc_emit_kernel");
        GPURT_CUDA_CHECK(cudaEventRecord(ev.e[5]));
        // What the host needs back, in one wait: the end state, the root's collapse (how many
        // nodes the layout keeps) and the depth.
        detail::PlocFinish* fin = finish_.get();
        GPURT_CUDA_CHECK(cudaMemcpyAsync(&fin->end, last, sizeof fin->end, cudaMemcpyDeviceToHost));
        GPURT_CUDA_CHECK(cudaMemcpyAsync(&fin->root, sub_.data() + (n - 2), sizeof fin->root, cudaMemcpyDeviceToHost));
        GPURT_CUDA_CHECK(cudaMemcpyAsync(&fin->depth, depth_.data(), sizeof fin->depth, cudaMemcpyDeviceToHost));
        GPURT_CUDA_CHECK(cudaStreamSynchronize(nullptr));
        const detail::PlocRoundState end = fin->end;
        if (end.error != 0 || end.count != 1 || end.made != n - 1)
            GPURT_THROW(Error, "PLOC round merged nothing (" + std::to_string(n) + " primitives, " +
                                   std::to_string(end.rounds) + " rounds)");
        const int rounds = static_cast<int>(end.rounds);
        const int tail_rounds = static_cast<int>(end.tail_rounds);
        out.depth = fin->depth;
        out.node_count = fin->root.kept;
        if (out.depth > k_bvh_max_depth)
            GPURT_THROW(Error, "PLOC tree of depth " + std::to_string(out.depth) + " exceeds the traversal's " +
                                   std::to_string(k_bvh_max_depth) + " levels");
        if (times) {
            GPURT_CUDA_CHECK(cudaEventSynchronize(ev.e[5]));
            float* f[5] = {&times->codes_ms, &times->sort_ms, &times->cluster_ms, &times->treelet_ms,
                           &times->layout_ms};
            for (int k = 0; k < 5; ++k) GPURT_CUDA_CHECK(cudaEventElapsedTime(f[k], ev.e[k], ev.e[k + 1]));
            GPURT_CUDA_CHECK(cudaEventElapsedTime(&times->total_ms, ev.e[0], ev.e[5]));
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

    /// Blocks of the cooperative rounds kernel: as many as the device holds at once (0 where it
    /// cannot launch cooperatively), at most one a tile of the first round.
    static int cooperative_grid(std::size_t shared, std::uint32_t n) {
        int device = 0, coop = 0, sms = 0, per_sm = 0;
        GPURT_CUDA_CHECK(cudaGetDevice(&device));
        GPURT_CUDA_CHECK(cudaDeviceGetAttribute(&coop, cudaDevAttrCooperativeLaunch, device));
        if (coop == 0) return 0;
        GPURT_CUDA_CHECK(cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, device));
        GPURT_CUDA_CHECK(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&per_sm, detail::ploc_rounds_kernel<0>,
                                                                       detail::k_round_block, shared));
        const std::uint32_t tiles = detail::ploc_tiles(n);
        return static_cast<int>(std::min<std::uint32_t>(static_cast<std::uint32_t>(per_sm * sms), tiles));
    }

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
        scan_.allocate(n + 1);
        left_.allocate(n - 1);
        right_.allocate(n - 1);
        node_box_.allocate(n - 1);
        tiles_ = detail::ploc_tiles(n);
        tile_state_.allocate(2 * tiles_);
        tile_sum_.allocate(2 * tiles_);
        sorted_.allocate(n);
        sub_.allocate(n - 1);
        parent_.allocate(2 * n - 1);
        visits_.allocate(n - 1);
        depth_.allocate(1);
        state_.allocate(2);
        seen_.allocate(8);
        finish_.allocate(1);
        // CUB's scratch: the larger of the two calls' needs.
        std::size_t a = 0, b = 0;
        GPURT_CUDA_CHECK(cub::DeviceReduce::Reduce(nullptr, a, boxes_b_.data(), centres_.data(), static_cast<int>(n),
                                                   detail::AabbUnionOp{}, Aabb::empty()));
        GPURT_CUDA_CHECK(cub::DeviceRadixSort::SortPairs(nullptr, b, code_.data(), code_sorted_.data(), index_.data(),
                                                         ids_a_.data(), static_cast<int>(n), 0, 30));
        temp_.allocate(std::max({a, b, std::size_t{1}}));
        capacity_ = n;
    }

    /// Pinned host memory for what the GPU sends back behind its work (allocated by reserve).
    template <class T>
    struct Pinned {
        T* p = nullptr;
        Pinned() = default;
        ~Pinned() {
            if (p) cudaFreeHost(p);
        }
        Pinned(const Pinned&) = delete;
        Pinned& operator=(const Pinned&) = delete;
        void allocate(std::size_t n) {
            if (!p) GPURT_CUDA_CHECK(cudaMallocHost(&p, n * sizeof(T)));
        }
        T* get() const { return p; }
    };

    PlocOptions opt_;
    std::uint32_t tail_clusters_ = k_default_tail_clusters;
    bool cooperative_ = true;
    int cooperative_blocks_ = 0;
    std::uint32_t capacity_ = 0;
    DeviceBuffer<detail::PlocRoundState> state_;
    Pinned<detail::PlocRoundState> seen_;  ///< the states read back behind the rounds
    DeviceBuffer<Aabb> prim_box_, leaf_box_, boxes_a_, boxes_b_, centres_, node_box_;
    DeviceBuffer<std::uint32_t> code_, code_sorted_, index_, ids_a_, ids_b_, nearest_, left_, right_;
    std::uint32_t tiles_ = 0;  ///< round kernel blocks for `capacity_` clusters
    DeviceBuffer<std::uint32_t> tile_state_;
    DeviceBuffer<std::uint64_t> tile_sum_;
    DeviceBuffer<std::uint64_t> scan_;
    DeviceBuffer<std::uint32_t> sorted_;
    DeviceBuffer<PlocSubtree> sub_;
    DeviceBuffer<std::uint32_t> parent_;
    DeviceBuffer<std::uint32_t> visits_;  ///< the treelet pass's arrivals, one an inner node
    Pinned<detail::PlocFinish> finish_;
    DeviceBuffer<int> depth_;
    DeviceBuffer<std::uint8_t> temp_;
};

}  // namespace gpurt::cuda
