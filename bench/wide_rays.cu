// wide_rays: the compressed wide BVH (cwbvh.hpp) against the binary tree on the GPU, per ray kind
// (issue 16, part 2). The mesh-rays workload of shared/bench/PEERS.md (primary, shadow and
// reflection rays of one mesh) traced through the host's binned-SAH binary tree (the render
// kernels' tree) with the walk of bvh.hpp (its leaves postponed until a share of a warp's
// lanes hold one: that share swept) and, beside it, the walk before 2026-12-25 (kept here as
// `traverse_bvh_v0`); and through compressed wide trees collapsed from binary trees of leaves
// up to 1, 2 and 3 primitives with the traversal of cwbvh.hpp and the first one (kept here as
// `traverse_cwbvh_v0`: per slot decode and intersect_aabb), so that old and new run side by
// side. Every answer is checked against the host's binary traversal (`mis`). CUDA events,
// median of --runs launches after 3 warm-ups.
//
//   wide_rays MESH.obj [--runs 20] [--threads N] [--kind primary|shadow|reflection] [--quick]
// --kind traces one ray kind only and --quick one variant of each (for a profiler).
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cpu/cwbvh_builder.hpp"
#include "gpurt/cuda/device_bvh.hpp"
#include "gpurt/cuda/device_scene.hpp"
#include "gpurt/cuda/trace_rays.cuh"
#include "gpurt/io/obj.hpp"
#include "gpurt/scene.hpp"

#include "bench_util.hpp"
#include "gpu_timing.cuh"
#include "mesh_rays_workload.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

using gpurt::Cwbvh;
using gpurt::CwbvhNode;
using gpurt::CwbvhView;
using gpurt::Hit;
using gpurt::Ray;
using gpurt::Scene;
using gpurt::SceneView;
using namespace gpurt::bench;

namespace {

/// One leaf primitive tested against `r` (the benchmark kernels' leaf callbacks): a hit lowers
/// r.t_max and is kept in `best`, or, for occlusion (`Shadow`), sets `blocked` and returns -1
/// to stop the walk; returns the bound.
template <bool Shadow>
__device__ float leaf_step(const gpurt::LeafPrim& p, Ray& r, const gpurt::WatertightRay& w, Hit& best, bool& blocked) {
    float t;
    if (gpurt::intersect_leaf_prim(p, r, w, t)) {
        if (Shadow) {
            blocked = true;
            return -1.0f;
        }
        best = Hit{t, p.prim};
        r.t_max = t;
    }
    return r.t_max;
}

/// The first traversal of the wide tree (2026-12-22 to 2026-12-25), for the comparison only:
/// each slot's box decoded to floats and tested by intersect_aabb, leaves in slot order.
template <class LeafFn>
__device__ bool traverse_cwbvh_v0(const CwbvhView& bvh, const Ray& ray, LeafFn&& leaf) {
    using namespace gpurt;
    const RayInv inv = make_ray_inv(ray);
    const std::uint32_t oct_inv = 7u ^ cwbvh_octant(ray.dir);
    float t_max = ray.t_max;
    std::uint32_t stack_base[k_bvh_max_depth], stack_bits[k_bvh_max_depth];
    int top = 0;
    std::uint32_t node = 0;
    for (;;) {
        const CwbvhNode n = load_readonly(bvh.nodes + node);
        const float sx = cwbvh_scale(n.e[0]), sy = cwbvh_scale(n.e[1]), sz = cwbvh_scale(n.e[2]);
        std::uint32_t hits = 0, prim_mask = 0;
        for (int s = 0; s < 8; ++s) {
            const std::uint32_t meta = n.meta[s];
            if (meta == 0) continue;
            const Vec3 lo(cwbvh_decode(n.p.x, n.qlo_x[s], sx), cwbvh_decode(n.p.y, n.qlo_y[s], sy),
                          cwbvh_decode(n.p.z, n.qlo_z[s], sz));
            const Vec3 hi(cwbvh_decode(n.p.x, n.qhi_x[s], sx), cwbvh_decode(n.p.y, n.qhi_y[s], sy),
                          cwbvh_decode(n.p.z, n.qhi_z[s], sz));
            float t_enter;
            if (!intersect_aabb(inv, lo, hi, ray.t_min, t_max, t_enter)) continue;
            if (n.imask & (1u << s)) hits |= 1u << (24 + (static_cast<std::uint32_t>(s) ^ oct_inv));
            else prim_mask |= (meta >> 5) << (meta & 31u);
        }
        while (prim_mask != 0) {
            const int b = cwbvh_lsb(prim_mask);
            prim_mask &= prim_mask - 1u;
            t_max = leaf(n.prim_base + static_cast<std::uint32_t>(b), t_max);
            if (t_max < 0.0f) return true;
        }
        std::uint32_t base = n.child_base, bits = hits | n.imask;
        while ((bits >> 24) == 0) {
            if (top == 0) return true;
            --top;
            base = stack_base[top];
            bits = stack_bits[top];
        }
        const int b = cwbvh_msb(bits);
        bits &= ~(1u << b);
        const std::uint32_t slot = static_cast<std::uint32_t>(b - 24) ^ oct_inv;
        node = base + static_cast<std::uint32_t>(popcount_u32(bits & 0xffu & ((1u << slot) - 1u)));
        if ((bits >> 24) != 0) {
            if (top == k_bvh_max_depth) return false;
            stack_base[top] = base;
            stack_bits[top] = bits;
            ++top;
        }
    }
}

/// The binary walk before 2026-12-25 (leaves tested as soon as their parent's box test meets
/// them, the nearer first), for the comparison only.
template <class LeafFn>
__device__ bool traverse_bvh_v0(const gpurt::BvhView& bvh, const Ray& ray, LeafFn&& leaf) {
    using namespace gpurt;
    const RayInv inv = make_ray_inv(ray);
    float t_max = ray.t_max;
    std::int32_t stack[k_bvh_max_depth];
    int top = 0;
    std::int32_t node = 0;
    for (;;) {
        const BvhNode n = load_readonly(bvh.nodes + node);
        float t0, t1;
        bool hit0 = intersect_aabb(inv, n.lo0, n.hi0, ray.t_min, t_max, t0);
        bool hit1 = intersect_aabb(inv, n.lo1, n.hi1, ray.t_min, t_max, t1);
        bool leaf0 = hit0 && n.count0 > 0;
        bool leaf1 = hit1 && n.count1 > 0;
        if (leaf0 && leaf1 && t1 < t0) {
            t_max = leaf(static_cast<std::uint32_t>(n.index1), n.count1, t_max);
            if (t_max < 0.0f) return true;
            leaf1 = hit1 = false;
        }
        if (leaf0) {
            if (t0 <= t_max) {
                t_max = leaf(static_cast<std::uint32_t>(n.index0), n.count0, t_max);
                if (t_max < 0.0f) return true;
            }
            hit0 = false;
        }
        if (leaf1) {
            if (t1 <= t_max) {
                t_max = leaf(static_cast<std::uint32_t>(n.index1), n.count1, t_max);
                if (t_max < 0.0f) return true;
            }
            hit1 = false;
        }
        hit0 = hit0 && t0 <= t_max;
        hit1 = hit1 && t1 <= t_max;
        if (hit0 && hit1) {
            const bool first0 = t0 <= t1;
            if (top >= k_bvh_max_depth) return false;
            stack[top++] = first0 ? n.index1 : n.index0;
            node = first0 ? n.index0 : n.index1;
        } else if (hit0) {
            node = n.index0;
        } else if (hit1) {
            node = n.index1;
        } else {
            if (top == 0) return true;
            node = stack[--top];
        }
    }
}

/// Closest hit or occlusion through the binary tree: the walk before (Pct < 0) or bvh.hpp's
/// with its leaves postponed until Pct % of a warp's lanes hold one; the leaves as
/// intersect.hpp tests them (no shapes).
template <int Pct, bool Shadow>
__global__ void __launch_bounds__(128)
    binary_kernel(const gpurt::BvhView bvh, const Ray* __restrict__ rays, Hit* __restrict__ hits,
                  std::uint8_t* __restrict__ occ, std::uint32_t count) {
    using namespace gpurt;
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= count) return;
    const Ray ray = load_readonly(rays + i);
    const WatertightRay w = make_watertight_ray(ray.dir);
    Ray r = ray;
    Hit best = no_hit(ray.t_max);
    bool blocked = false;
    auto leaf = [&](std::uint32_t first, std::uint32_t n, float t_max) {
        r.t_max = t_max;
        for (std::uint32_t k = first; k < first + n; ++k)
            if (leaf_step<Shadow>(load_readonly(bvh.leaf_prims + k), r, w, best, blocked) < 0.0f) return -1.0f;
        return r.t_max;
    };
    if (Pct < 0) traverse_bvh_v0(bvh, ray, leaf);
    else traverse_bvh<(Pct < 0 ? 0 : Pct)>(bvh, ray, leaf);
    if (Shadow) occ[i] = blocked ? 1 : 0;
    else hits[i] = best;
}

/// Closest hit (Shadow false) or occlusion through `bvh` with traversal V (0: v0, 1: cwbvh.hpp's).
template <int V, bool Shadow>
__device__ void trace_one(const CwbvhView& bvh, const Ray& ray, Hit* hit, std::uint8_t* occ) {
    using namespace gpurt;
    const WatertightRay w = make_watertight_ray(ray.dir);
    Ray r = ray;
    Hit best = no_hit(ray.t_max);
    bool blocked = false;
    auto leaf = [&](std::uint32_t i, float t_max) {
        r.t_max = t_max;
        return leaf_step<Shadow>(load_readonly(bvh.prims + i), r, w, best, blocked);
    };
    if (V == 0) traverse_cwbvh_v0(bvh, ray, leaf);
    else traverse_cwbvh(bvh, ray, leaf);
    if (Shadow) *occ = blocked ? 1 : 0;
    else *hit = best;
}

template <int V, bool Shadow, int MinBlocks>
__global__ void __launch_bounds__(128, MinBlocks)
    wide_kernel(const CwbvhView bvh, const Ray* __restrict__ rays, Hit* __restrict__ hits,
                std::uint8_t* __restrict__ occ, std::uint32_t count) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= count) return;
    trace_one<V, Shadow>(bvh, gpurt::load_readonly(rays + i), hits + i, occ + i);
}

using WideLaunch = void (*)(const CwbvhView, const Ray*, Hit*, std::uint8_t*, std::uint32_t);

struct Variant {
    const char* name;
    WideLaunch closest, occluded;
};

template <int V, int MinBlocks>
Variant variant(const char* name) {
    return Variant{name, wide_kernel<V, false, MinBlocks>, wide_kernel<V, true, MinBlocks>};
}

struct RaySet {
    const char* kind;
    bool shadow;
    std::vector<Ray> rays;
    std::vector<Hit> ref_hits;
    std::vector<std::uint8_t> ref_occ;
};

std::size_t count_mismatch(const RaySet& s, const std::vector<Hit>& hits, const std::vector<std::uint8_t>& occ) {
    std::size_t m = 0;
    for (std::size_t i = 0; i < s.rays.size(); ++i) {
        if (s.shadow) m += occ[i] != s.ref_occ[i];
        else m += hit_differs(hits[i], s.ref_hits[i]);
    }
    return m;
}

}  // namespace

int main(int argc, char** argv) try {
    if (argc < 2) {
        std::fprintf(stderr, "usage: wide_rays MESH.obj [--runs N] [--threads N] [--kind K] [--quick]\n");
        return 2;
    }
    const std::string mesh_path = argv[1];
    int runs = 20, threads = hardware_threads();
    std::string only;
    bool quick = false;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
        if (a == "--runs") runs = std::atoi(next().c_str());
        else if (a == "--threads") threads = std::atoi(next().c_str());
        else if (a == "--kind") only = next();
        else if (a == "--quick") quick = true;
        else {
            std::fprintf(stderr, "wide_rays: unknown option %s\n", a.c_str());
            return 2;
        }
    }
    Scene scene;
    scene.triangles = gpurt::load_obj(mesh_path);
    scene.materials.push_back(gpurt::Material{1.0f, 0.0f, 0.0f, 1.0f, 0.0f});
    gpurt::BvhBuildOptions bopt;
    bopt.threads = threads;
    bopt.host_wide = false;  // the host's answers from the binary traversal
    gpurt::build_scene_bvh(scene, bopt);
    const SceneView host_view = gpurt::make_view(scene);
    gpurt::cuda::DeviceScene d_scene(host_view);

    // Wide trees from binary trees of leaves <= 1, 2, 3.
    std::vector<Cwbvh> wide;
    std::vector<gpurt::cuda::DeviceCwbvh> d_wide;
    const int leaf_sizes[3] = {1, 2, 3};
    for (int l : leaf_sizes) {
        Scene src = scene;
        gpurt::BvhBuildOptions wopt = bopt;
        wopt.max_leaf_size = l;
        gpurt::build_scene_bvh(src, wopt);
        wide.push_back(gpurt::build_cwbvh(src.bvh));
    }
    for (const Cwbvh& w : wide) d_wide.emplace_back(w);

    const MeshRaysSetup setup = mesh_rays_setup(scene.triangles);
    std::vector<RaySet> sets(3);
    sets[0] = RaySet{"primary", false, primary_rays(setup), {}, {}};
    sets[1].kind = "shadow";
    sets[1].shadow = true;
    sets[2].kind = "reflection";
    {
        std::vector<Hit> hits(sets[0].rays.size());
        parallel_chunks(hits.size(), threads, 1024, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) hits[i] = gpurt::closest_hit(host_view, sets[0].rays[i]);
        });
        secondary_rays(setup, scene.triangles, sets[0].rays, hits, sets[1].rays, sets[2].rays);
    }
    for (RaySet& s : sets) {
        if (s.shadow) s.ref_occ.resize(s.rays.size());
        else s.ref_hits.resize(s.rays.size());
        parallel_chunks(s.rays.size(), threads, 1024, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                if (s.shadow) s.ref_occ[i] = gpurt::occluded(host_view, s.rays[i]) ? 1 : 0;
                else s.ref_hits[i] = gpurt::closest_hit(host_view, s.rays[i]);
            }
        });
    }

    cudaDeviceProp prop{};
    GPURT_CUDA_CHECK(cudaGetDeviceProperties(&prop, 0));
    std::printf("wide_rays on %s: %zu triangles; GPU %s (%d SMs)\n", mesh_path.c_str(), scene.triangles.size(),
                prop.name, prop.multiProcessorCount);
    std::printf("binary tree: %zu nodes (%.1f MB), depth %d\n", scene.bvh.nodes.size(),
                scene.bvh.nodes.size() * sizeof(gpurt::BvhNode) / 1e6, scene.bvh.depth);
    for (int k = 0; k < 3; ++k)
        std::printf("wide tree from leaves <= %d: %zu nodes (%.1f MB, %.2f x binary), %zu leaf records, depth %d\n",
                    leaf_sizes[k], wide[k].nodes.size(), wide[k].nodes.size() * sizeof(CwbvhNode) / 1e6,
                    static_cast<double>(wide[k].nodes.size() * sizeof(CwbvhNode)) /
                        static_cast<double>(scene.bvh.nodes.size() * sizeof(gpurt::BvhNode)),
                    wide[k].prims.size(), wide[k].depth);

    std::vector<Variant> variants;
    if (quick) variants = {variant<0, 1>("wide old"), variant<1, 1>("wide")};
    else variants = {variant<0, 1>("wide old"), variant<1, 1>("wide"), variant<1, 8>("wide lb8")};
    using BinLaunch = void (*)(const gpurt::BvhView, const Ray*, Hit*, std::uint8_t*, std::uint32_t);
    struct BinVariant {
        const char* name;
        BinLaunch closest, occluded;
    };
    const BinVariant bins[] = {
        {"bin old", binary_kernel<-1, false>, binary_kernel<-1, true>},
        {"bin 0%", binary_kernel<0, false>, binary_kernel<0, true>},
        {"bin 20%", binary_kernel<20, false>, binary_kernel<20, true>},
        {"bin 30%", binary_kernel<30, false>, binary_kernel<30, true>},
        {"bin 40%", binary_kernel<40, false>, binary_kernel<40, true>},
        {"bin 50%", binary_kernel<50, false>, binary_kernel<50, true>},
        {"bin 100%", binary_kernel<100, false>, binary_kernel<100, true>},
    };
    std::printf(
        "Mrays/s; x: against the binary walk before 2026-12-25 (bin old) on the same rays; binary: the library's "
        "kernel (cuda/trace_rays.cuh, postponing at %d %%); bin N%%: postponing at N %%; mis: answers unlike the "
        "host's\n",
        gpurt::k_bvh_postpone_percent);
    std::printf("%-11s %9s %9s %9s %7s | %-9s %5s %9s %7s %5s\n", "kind", "rays", "bin old", "binary", "x", "variant",
                "leaf", "Mrays/s", "x", "mis");
    for (RaySet& s : sets) {
        if (!only.empty() && only != s.kind) continue;
        const auto n = static_cast<std::uint32_t>(s.rays.size());
        const unsigned grid = (n + 127) / 128;
        gpurt::cuda::DeviceBuffer<Ray> d_rays;
        d_rays.upload(s.rays.data(), s.rays.size());
        gpurt::cuda::DeviceBuffer<Hit> d_hits(s.rays.size());
        gpurt::cuda::DeviceBuffer<std::uint8_t> d_occ(s.rays.size());
        // Times one launch and counts its answers unlike the host's.
        const auto run = [&](const std::function<void()>& launch, std::size_t& mis) {
            const double ms = gpu_median_ms(runs, launch);
            std::vector<Hit> hits(s.shadow ? 0 : n);
            std::vector<std::uint8_t> occ(s.shadow ? n : 0);
            if (s.shadow) d_occ.download(occ.data(), n);
            else d_hits.download(hits.data(), n);
            mis = count_mismatch(s, hits, occ);
            return ms;
        };
        const gpurt::BvhView bv = d_scene.view().bvh;
        std::size_t mis_old = 0, mis_lib = 0;
        const BinLaunch old_fn = s.shadow ? bins[0].occluded : bins[0].closest;
        const double old_ms = run(
            [&] {
                old_fn<<<grid, 128>>>(bv, d_rays.data(), d_hits.data(), d_occ.data(), n);
                GPURT_CUDA_CHECK_LAUNCH("binary_kernel<<<...>>>");
            },
            mis_old);
        const double lib_ms = run(
            [&] {
                if (s.shadow) gpurt::cuda::launch_occluded(d_scene.view(), d_rays.data(), d_occ.data(), n);
                else gpurt::cuda::launch_closest_hit(d_scene.view(), d_rays.data(), d_hits.data(), n);
            },
            mis_lib);
        std::printf("%-11s %9u %9.1f %9.1f %7.3f | %-9s %5s %9s %7s %2zu/%zu\n", s.kind, n, n / (old_ms * 1e3),
                    n / (lib_ms * 1e3), old_ms / lib_ms, "", "", "", "", mis_old, mis_lib);
        const auto row = [&](const char* name, const char* leaf, double ms, std::size_t mis) {
            std::printf("%-11s %9s %9s %9s %7s | %-9s %5s %9.1f %7.3f %5zu\n", "", "", "", "", "", name, leaf,
                        n / (ms * 1e3), old_ms / ms, mis);
        };
        for (std::size_t v = 1; v < (quick ? 1 : sizeof bins / sizeof bins[0]); ++v) {
            const BinLaunch fn = s.shadow ? bins[v].occluded : bins[v].closest;
            std::size_t mis = 0;
            const double ms = run(
                [&] {
                    fn<<<grid, 128>>>(bv, d_rays.data(), d_hits.data(), d_occ.data(), n);
                    GPURT_CUDA_CHECK_LAUNCH("binary_kernel<<<...>>>");
                },
                mis);
            row(bins[v].name, "-", ms, mis);
        }
        for (const Variant& v : variants) {
            for (int k = quick ? 2 : 0; k < 3; ++k) {
                if (std::string(v.name) != "wide" && k != 2) continue;  // the others: leaves <= 3 only
                const CwbvhView view = d_wide[static_cast<std::size_t>(k)].view();
                const WideLaunch fn = s.shadow ? v.occluded : v.closest;
                std::size_t mis = 0;
                const double ms = run(
                    [&] {
                        fn<<<grid, 128>>>(view, d_rays.data(), d_hits.data(), d_occ.data(), n);
                        GPURT_CUDA_CHECK_LAUNCH("wide_kernel<<<...>>>");
                    },
                    mis);
                row(v.name, std::to_string(leaf_sizes[k]).c_str(), ms, mis);
            }
        }
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "wide_rays: %s\n", e.what());
    return 1;
}
