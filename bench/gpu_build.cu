// gpu_build: the BVH built on the GPU (cuda/bvh_build.cuh, PLOC) against the host's binned-SAH
// build (cpu/bvh_builder.hpp) on one mesh (issue 16, part 1): build times (the GPU's by CUDA
// events, per stage, the median of --runs builds after 2 warm-ups; the host's the median of 5
// on all cores), SAH cost and node memory of both trees, and the mesh-rays workload of
// shared/bench/PEERS.md (primary, shadow, reflection rays) traced on the GPU through each tree.
//
//   gpu_build MESH.obj [--runs 20] [--radius 16] [--max-leaf 8] [--traversal-cost 1] [--treelets P:L:M]
//             [--treelet-sweep P:L:M:X,...] [--wide-leaf 3] [--threads N]
// --max-leaf and --traversal-cost set the GPU tree's collapse (PlocOptions); the host tree keeps its defaults.
// --treelets sets the treelet passes P, leaves L and least primitives M of a treelet root
// (ploc_treelet.hpp); --treelet-sweep builds and traces a tree for each P:L:M:X (X: --max-leaf)
// after the main table, the host tree's rays timed again beside each.
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cpu/cwbvh_builder.hpp"
#include "gpurt/cuda/bvh_build.cuh"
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
#include <utility>

// No `using namespace gpurt`: its `cuda` would make CUB's `cuda::std` in nvcc's generated stubs ambiguous.
using gpurt::build_scene_bvh;
using gpurt::Bvh;
using gpurt::bvh_sah_cost;
using gpurt::BvhBuildOptions;
using gpurt::BvhNode;
using gpurt::closest_hit;
using gpurt::Cwbvh;
using gpurt::CwbvhNode;
using gpurt::CwbvhView;
using gpurt::Hit;
using gpurt::load_obj;
using gpurt::make_view;
using gpurt::Material;
using gpurt::PlocOptions;
using gpurt::Ray;
using gpurt::Scene;
using gpurt::SceneView;
using namespace gpurt::bench;

namespace {

/// Median ms of closest-hit (or occluded) launches over `rays` through `scene`'s tree.
double trace_ms(const SceneView& scene, const std::vector<Ray>& rays, bool shadow, int runs) {
    gpurt::cuda::DeviceBuffer<Ray> d_rays;
    d_rays.upload(rays.data(), rays.size());
    const auto n = static_cast<std::uint32_t>(rays.size());
    if (shadow) {
        gpurt::cuda::DeviceBuffer<std::uint8_t> d_occ(rays.size());
        return gpu_median_ms(runs, [&] { gpurt::cuda::launch_occluded(scene, d_rays.data(), d_occ.data(), n); });
    }
    gpurt::cuda::DeviceBuffer<Hit> d_hits(rays.size());
    return gpu_median_ms(runs, [&] { gpurt::cuda::launch_closest_hit(scene, d_rays.data(), d_hits.data(), n); });
}

/// The same through a compressed wide BVH; `mismatch` counts rays whose answer differs from
/// `ref` (hit or not, and t beyond 1e-5 relative; occlusion for shadow rays).
double trace_wide_ms(const CwbvhView& bvh, const std::vector<Ray>& rays, bool shadow, int runs,
                     const std::vector<Hit>& ref_hits, const std::vector<std::uint8_t>& ref_occ,
                     std::size_t& mismatch) {
    gpurt::cuda::DeviceBuffer<Ray> d_rays;
    d_rays.upload(rays.data(), rays.size());
    const auto n = static_cast<std::uint32_t>(rays.size());
    mismatch = 0;
    if (shadow) {
        gpurt::cuda::DeviceBuffer<std::uint8_t> d_occ(rays.size());
        const double ms =
            gpu_median_ms(runs, [&] { gpurt::cuda::launch_occluded_cwbvh(bvh, d_rays.data(), d_occ.data(), n); });
        std::vector<std::uint8_t> occ(rays.size());
        d_occ.download(occ.data(), occ.size());
        for (std::size_t i = 0; i < occ.size(); ++i) mismatch += occ[i] != ref_occ[i];
        return ms;
    }
    gpurt::cuda::DeviceBuffer<Hit> d_hits(rays.size());
    const double ms =
        gpu_median_ms(runs, [&] { gpurt::cuda::launch_closest_hit_cwbvh(bvh, d_rays.data(), d_hits.data(), n); });
    std::vector<Hit> hits(rays.size());
    d_hits.download(hits.data(), hits.size());
    for (std::size_t i = 0; i < hits.size(); ++i) mismatch += hit_differs(hits[i], ref_hits[i]);
    return ms;
}

/// The times of `runs` builds of `view` (after whatever warm-up the caller did).
std::vector<gpurt::cuda::GpuBvhBuildTimes> timed_builds(gpurt::cuda::DeviceBvhBuilder& b, const SceneView& view,
                                                        int runs) {
    std::vector<gpurt::cuda::GpuBvhBuildTimes> t(static_cast<std::size_t>(runs));
    for (gpurt::cuda::GpuBvhBuildTimes& x : t) b.build(view, &x);
    return t;
}

/// The median of one stage over builds' times.
double median_of(const std::vector<gpurt::cuda::GpuBvhBuildTimes>& t, float gpurt::cuda::GpuBvhBuildTimes::*stage) {
    std::vector<double> v;
    for (const gpurt::cuda::GpuBvhBuildTimes& x : t) v.push_back(x.*stage);
    return median(v);
}

}  // namespace

int main(int argc, char** argv) try {
    if (argc < 2) {
        std::fprintf(
            stderr,
            "usage: gpu_build MESH.obj [--runs N] [--radius R] [--max-leaf N] [--traversal-cost C] [--treelets P:L:M] "
            "[--treelet-sweep P:L:M:X,...] [--wide-leaf N] [--threads N]\n");
        return 2;
    }
    const std::string mesh_path = argv[1];
    int runs = 20, threads = hardware_threads(), wide_leaf = 3;
    PlocOptions popt;
    struct SweepCase {
        int passes, leaves, min_prims, max_leaf;
    };
    std::vector<SweepCase> sweep;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
        if (a == "--runs") runs = std::atoi(next().c_str());
        else if (a == "--radius") popt.radius = std::atoi(next().c_str());
        else if (a == "--max-leaf") popt.max_leaf_size = std::atoi(next().c_str());
        else if (a == "--traversal-cost") popt.traversal_cost = static_cast<float>(std::atof(next().c_str()));
        else if (a == "--treelets") {
            if (std::sscanf(next().c_str(), "%d:%d:%d", &popt.treelet_passes, &popt.treelet_leaves,
                            &popt.treelet_min_prims) != 3) {
                std::fprintf(stderr, "gpu_build: --treelets wants P:L:M\n");
                return 2;
            }
        } else if (a == "--treelet-sweep") {
            const std::string list = next();
            for (std::size_t at = 0; at < list.size();) {
                std::size_t end = list.find(',', at);
                if (end == std::string::npos) end = list.size();
                SweepCase o{};
                if (std::sscanf(list.substr(at, end - at).c_str(), "%d:%d:%d:%d", &o.passes, &o.leaves, &o.min_prims,
                                &o.max_leaf) != 4) {
                    std::fprintf(stderr, "gpu_build: --treelet-sweep wants P:L:M:X,...\n");
                    return 2;
                }
                sweep.push_back(o);
                at = end + 1;
            }
        } else if (a == "--wide-leaf") wide_leaf = std::atoi(next().c_str());
        else if (a == "--threads") threads = std::atoi(next().c_str());
        else {
            std::fprintf(stderr, "gpu_build: unknown option %s\n", a.c_str());
            return 2;
        }
    }

    Scene scene;
    scene.triangles = load_obj(mesh_path);
    scene.materials.push_back(Material{1.0f, 0.0f, 0.0f, 1.0f, 0.0f});

    // The host's binned-SAH build on all cores, median of 5 (its tree is the one traced today).
    std::vector<double> host_builds;
    BvhBuildOptions bopt;
    bopt.threads = threads;
    bopt.host_wide = false;
    for (int i = 0; i < 5; ++i) {
        const double t0 = now_ms();
        build_scene_bvh(scene, bopt);
        host_builds.push_back(now_ms() - t0);
    }
    const double host_build_ms = median(host_builds);

    cudaDeviceProp prop{};
    GPURT_CUDA_CHECK(cudaGetDeviceProperties(&prop, 0));
    gpurt::cuda::DeviceScene host_tree(make_view(scene));  // the host tree uploaded
    Scene bare = scene;
    bare.bvh = Bvh{};
    gpurt::cuda::DeviceScene gpu_tree(make_view(bare));  // the same arrays, no tree: the GPU builds it

    // GPU builds: the first (scratch allocated), then warm ones.
    gpurt::cuda::DeviceBvhBuilder builder(popt);
    double t0 = now_ms();
    gpurt::cuda::DeviceBvh first = builder.build(gpu_tree.view());
    GPURT_CUDA_CHECK(cudaDeviceSynchronize());
    const double first_ms = now_ms() - t0;
    first = gpurt::cuda::DeviceBvh{};
    for (int i = 0; i < 2; ++i) builder.build(gpu_tree.view());
    std::vector<double> total, codes, sort, cluster, treelet, layout, wall;
    gpurt::cuda::GpuBvhBuildTimes tm;
    for (int i = 0; i < runs; ++i) {
        t0 = now_ms();
        gpurt::cuda::DeviceBvh b = builder.build(gpu_tree.view(), &tm);
        wall.push_back(now_ms() - t0);
        total.push_back(tm.total_ms);
        codes.push_back(tm.codes_ms);
        sort.push_back(tm.sort_ms);
        cluster.push_back(tm.cluster_ms);
        treelet.push_back(tm.treelet_ms);
        layout.push_back(tm.layout_ms);
    }
    // Where the one-block tail kernel takes over the rounds (the tree is the same whatever it is).
    const std::uint32_t tails[] = {0u, 1024u, 2048u, 4096u, 8192u, 16384u};
    double tail_ms[6];
    int tail_rounds[6];
    for (int k = 0; k < 6; ++k) {
        builder.set_tail_clusters(tails[k]);
        builder.build(gpu_tree.view());  // warm-up
        const auto tt = timed_builds(builder, gpu_tree.view(), runs);
        tail_ms[k] = median_of(tt, &gpurt::cuda::GpuBvhBuildTimes::total_ms);
        tail_rounds[k] = tt.back().tail_rounds;
    }
    builder.set_tail_clusters(gpurt::cuda::DeviceBvhBuilder::k_default_tail_clusters);
    // The rounds a launch each instead of one cooperative launch (the same tree).
    builder.set_cooperative(false);
    builder.build(gpu_tree.view());  // warm-up
    const auto per_launch = timed_builds(builder, gpu_tree.view(), runs);
    builder.set_cooperative(true);
    gpurt::cuda::DeviceBvh built = builder.build(gpu_tree.view());
    const Bvh gpu_host_copy = built.download();
    gpu_tree.adopt_bvh(std::move(built));
    const double sah_host = bvh_sah_cost(scene.bvh.view()), sah_gpu = bvh_sah_cost(gpu_host_copy.view());
    const double node_mb_host = (scene.bvh.nodes.size() * sizeof(BvhNode)) / 1e6;
    const double node_mb_gpu = (gpu_host_copy.nodes.size() * sizeof(BvhNode)) / 1e6;

    // The compressed wide trees (cwbvh.hpp), made on the host from binary trees with leaves of
    // up to --wide-leaf (3: what one wide slot holds): the host's SAH tree and the GPU's PLOC tree.
    t0 = now_ms();
    Scene wide_src = bare;
    BvhBuildOptions wopt = bopt;
    wopt.max_leaf_size = wide_leaf;
    build_scene_bvh(wide_src, wopt);
    const Cwbvh wide_host = gpurt::build_cwbvh(wide_src.bvh);
    const double wide_build_ms = now_ms() - t0;
    PlocOptions wpopt = popt;
    wpopt.max_leaf_size = wide_leaf;
    const Cwbvh wide_ploc = gpurt::build_cwbvh(gpurt::cuda::DeviceBvhBuilder(wpopt).build(gpu_tree.view()).download());
    const gpurt::cuda::DeviceCwbvh d_wide_host(wide_host), d_wide_ploc(wide_ploc);
    const double wide_mb = wide_host.nodes.size() * sizeof(CwbvhNode) / 1e6;

    // Mesh-rays through every tree.
    const SceneView host_view = make_view(scene);
    const MeshRaysSetup setup = mesh_rays_setup(scene.triangles);
    const std::vector<Ray> primary = primary_rays(setup);
    std::vector<Hit> hits(primary.size());
    parallel_chunks(primary.size(), threads, 1024, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) hits[i] = closest_hit(host_view, primary[i]);
    });
    std::vector<Ray> shadow, reflection;
    secondary_rays(setup, scene.triangles, primary, hits, shadow, reflection);
    const std::vector<Ray>* sets[3] = {&primary, &shadow, &reflection};
    const char* kinds[3] = {"primary", "shadow", "reflection"};

    std::printf("gpu_build on %s: %zu triangles; GPU %s (%d SMs); host %d threads\n", mesh_path.c_str(),
                scene.triangles.size(), prop.name, prop.multiProcessorCount, threads);
    std::printf("host binned SAH: build %.1f ms (median of 5), SAH cost %.2f, %zu nodes (%.1f MB), depth %d\n",
                host_build_ms, sah_host, scene.bvh.nodes.size(), node_mb_host, scene.bvh.depth);
    std::printf(
        "GPU PLOC r=%d, leaves <= %d, traversal cost %g, treelets %d:%d:%d: build %.3f ms (events, median of %d; wall "
        "%.3f ms; first build with scratch %.1f ms), %d rounds\n",
        popt.radius, popt.max_leaf_size, static_cast<double>(popt.traversal_cost), popt.treelet_passes,
        popt.treelet_leaves, popt.treelet_min_prims, median(total), runs, median(wall), first_ms, tm.rounds);
    std::printf(
        "  stages: codes %.3f, sort %.3f, clustering %.3f, treelets %.3f, layout %.3f ms; %d of the rounds in the "
        "one-block tail\n",
        median(codes), median(sort), median(cluster), median(treelet), median(layout), tm.tail_rounds);
    std::printf("  a launch a round instead of one cooperative launch: %.3f ms (clustering %.3f)\n",
                median_of(per_launch, &gpurt::cuda::GpuBvhBuildTimes::total_ms),
                median_of(per_launch, &gpurt::cuda::GpuBvhBuildTimes::cluster_ms));
    std::printf("  tail from (clusters): ");
    for (int k = 0; k < 6; ++k)
        std::printf("%u: %.3f ms (%d rounds)%s", tails[k], tail_ms[k], tail_rounds[k], k < 5 ? ", " : "\n");
    std::printf("  SAH cost %.2f (%.3f x host), %zu nodes (%.1f MB, %.2f x host), depth %d\n", sah_gpu,
                sah_gpu / sah_host, gpu_host_copy.nodes.size(), node_mb_gpu, node_mb_gpu / node_mb_host,
                gpu_host_copy.depth);
    std::printf(
        "compressed wide BVH from the host tree of leaves <= %d: built in %.1f ms on the host (binary build on all "
        "cores, collapse on one), %zu nodes (%.1f MB, %.2f x the binary nodes' bytes), depth %d; from the PLOC tree: "
        "%zu nodes, depth %d\n",
        wide_leaf, wide_build_ms, wide_host.nodes.size(), wide_mb, wide_mb / node_mb_host, wide_host.depth,
        wide_ploc.nodes.size(), wide_ploc.depth);
    std::printf("Mrays/s on the GPU; x: against the host's binary tree; mismatch: rays whose answer differs from it\n");
    std::printf("%-11s %9s %10s %10s %7s %10s %7s %10s %7s %9s\n", "kind", "rays", "binary", "ploc", "x", "wide", "x",
                "wide_ploc", "x", "mismatch");
    for (int k = 0; k < 3; ++k) {
        const std::vector<Ray>& rays = *sets[k];
        std::vector<Hit> ref_hits(k == 1 ? 0 : rays.size());
        std::vector<std::uint8_t> ref_occ(k == 1 ? rays.size() : 0);
        parallel_chunks(rays.size(), threads, 1024, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                if (k == 1) ref_occ[i] = gpurt::occluded(host_view, rays[i]) ? 1 : 0;
                else ref_hits[i] = closest_hit(host_view, rays[i]);
            }
        });
        const double h = trace_ms(host_tree.view(), rays, k == 1, runs);
        const double g = trace_ms(gpu_tree.view(), rays, k == 1, runs);
        std::size_t mis_w = 0, mis_wp = 0;
        const double w = trace_wide_ms(d_wide_host.view(), rays, k == 1, runs, ref_hits, ref_occ, mis_w);
        const double wp = trace_wide_ms(d_wide_ploc.view(), rays, k == 1, runs, ref_hits, ref_occ, mis_wp);
        const double n = static_cast<double>(rays.size());
        std::printf("%-11s %9zu %10.1f %10.1f %7.3f %10.1f %7.3f %10.1f %7.3f %4zu/%-4zu\n", kinds[k], rays.size(),
                    n / (h * 1e3), n / (g * 1e3), h / g, n / (w * 1e3), h / w, n / (wp * 1e3), h / wp, mis_w, mis_wp);
    }

    // Treelet settings side by side: each tree built --runs times, then the three kinds traced
    // through it and, right before, through the host tree again.
    if (!sweep.empty())
        std::printf(
            "treelet sweep (passes:leaves:least primitives:max leaf): build ms, treelet ms, SAH x host, nodes, "
            "depth, primary / shadow / reflection x host tree\n");
    for (const SweepCase& c : sweep) {
        PlocOptions o = popt;
        o.treelet_passes = c.passes;
        o.treelet_leaves = c.leaves;
        o.treelet_min_prims = c.min_prims;
        o.max_leaf_size = c.max_leaf;
        gpurt::cuda::DeviceBvhBuilder b(o);
        for (int i = 0; i < 2; ++i) b.build(gpu_tree.view());
        const auto bt = timed_builds(b, gpu_tree.view(), runs);
        gpurt::cuda::DeviceBvh t = b.build(gpu_tree.view());
        const Bvh copy = t.download();
        gpu_tree.adopt_bvh(std::move(t));
        double x[3];
        for (int k = 0; k < 3; ++k) {
            const double h = trace_ms(host_tree.view(), *sets[k], k == 1, runs);
            x[k] = h / trace_ms(gpu_tree.view(), *sets[k], k == 1, runs);
        }
        const double sah = bvh_sah_cost(copy.view());
        std::printf("  %d:%d:%d:%d  %.3f ms  %.3f ms  SAH %.3f x  %zu nodes  depth %d  %.3f / %.3f / %.3f\n", c.passes,
                    c.leaves, c.min_prims, c.max_leaf, median_of(bt, &gpurt::cuda::GpuBvhBuildTimes::total_ms),
                    median_of(bt, &gpurt::cuda::GpuBvhBuildTimes::treelet_ms), sah / sah_host, copy.nodes.size(),
                    copy.depth, x[0], x[1], x[2]);
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "gpu_build: %s\n", e.what());
    return 1;
}
