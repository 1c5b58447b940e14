// cpu_rays: the "mesh-rays" workload (shared/bench/PEERS.md) on the CPU, through gpurt's
// binary BVH, its 8-wide host BVH (cpu/wide_bvh.hpp) and, where the build found Embree 3,
// Embree's rtcIntersect1 / rtcOccluded1, all on the same rays and threads. Prints Mrays/s
// (median of the frames) per ray kind and the ratios; checks that the wide tree finds what
// the binary one finds. A benchmark, not a test: nothing here fails on a time.
//
//   gpurt_cpu_rays MESH.obj [--threads N] [--frames 5] [--isa avx2|sse|scalar] [--csv FILE]
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cpu/wide_bvh.hpp"
#include "gpurt/io/obj.hpp"
#include "gpurt/scene.hpp"

#include "bench_util.hpp"
#include "mesh_rays_workload.hpp"

#if GPURT_CPU_RAYS_HAS_EMBREE
#include "embree_scene.hpp"  // tests/support

#include <embree3/rtcore.h>
#endif

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace gpurt;
using namespace gpurt::bench;

namespace {

/// Median time in ms of `frames` passes of trace(i) over rays [0, count) on `threads` threads.
template <class Trace>
double time_frames(std::size_t count, int threads, int frames, Trace&& trace) {
    std::vector<double> times;
    for (int f = 0; f < frames; ++f) {
        const double t0 = now_ms();
        parallel_chunks(count, threads, 1024, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) trace(i);
        });
        times.push_back(now_ms() - t0);
    }
    return median(times);
}

}  // namespace

int main(int argc, char** argv) try {
    if (argc < 2) {
        std::fprintf(
            stderr, "usage: gpurt_cpu_rays MESH.obj [--threads N] [--frames N] [--isa avx2|sse|scalar] [--csv FILE]\n");
        return 2;
    }
    const std::string mesh_path = argv[1];
    int threads = hardware_threads(), frames = 5;
    SimdIsa isa = best_simd_isa();
    std::string csv;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
        if (a == "--threads") {
            threads = std::max(1, std::atoi(next().c_str()));
        } else if (a == "--frames") {
            frames = std::max(1, std::atoi(next().c_str()));
        } else if (a == "--csv") {
            csv = next();
        } else if (a == "--isa") {
            const std::string n = next();
            if (n == "avx2") isa = SimdIsa::avx2;
            else if (n == "sse") isa = SimdIsa::sse;
            else if (n == "scalar") isa = SimdIsa::scalar;
            else {
                std::fprintf(stderr, "gpurt_cpu_rays: --isa avx2, sse or scalar\n");
                return 2;
            }
            if (!simd_isa_supported(isa)) {
                std::fprintf(stderr, "gpurt_cpu_rays: this CPU (or build) has no %s\n", simd_isa_name(isa));
                return 2;
            }
        } else {
            std::fprintf(stderr, "gpurt_cpu_rays: unknown option %s\n", a.c_str());
            return 2;
        }
    }
    Scene scene;
    scene.triangles = load_obj(mesh_path);
    scene.materials.push_back(Material{1.0f, 0.0f, 0.0f, 1.0f, 0.0f});
    BvhBuildOptions bopt;
    bopt.threads = threads;
    bopt.host_wide = false;
    const double b0 = now_ms();
    build_scene_bvh(scene, bopt);
    const double binary_ms = now_ms() - b0;
    const double w0 = now_ms();
    const std::shared_ptr<WideBvh> wide = build_wide_bvh(scene.bvh.view(), isa);
    const double collapse_ms = now_ms() - w0;
    const SceneView bin = make_view(scene);
    SceneView wv = bin;
    wv.bvh.host = wide.get();

    const MeshRaysSetup setup = mesh_rays_setup(scene.triangles);
    const std::vector<Ray> primary = primary_rays(setup);
    std::vector<Hit> hits(primary.size());
    parallel_chunks(primary.size(), threads, 1024, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) hits[i] = closest_hit(bin, primary[i]);
    });
    std::vector<Ray> shadow, reflection;
    secondary_rays(setup, scene.triangles, primary, hits, shadow, reflection);

#if GPURT_CPU_RAYS_HAS_EMBREE
    const std::string config = "threads=" + std::to_string(threads);
    RTCDevice dev = rtcNewDevice(config.c_str());
    const double e0 = now_ms();
    test::EmbreeScene esc(dev, RTC_SCENE_FLAG_NONE, RTC_BUILD_QUALITY_HIGH);
    esc.attach_triangles(scene.triangles, RTC_BUILD_QUALITY_HIGH);
    esc.commit();
    const double embree_ms = now_ms() - e0;
#endif

    std::printf("cpu_rays on %s: %zu triangles, %d threads, %s, median of %d frames\n", mesh_path.c_str(),
                scene.triangles.size(), threads, simd_isa_name(isa), frames);
    std::printf(
        "binary BVH %zu nodes (%.1f MB), build %.1f ms; wide BVH %zu nodes + %zu leaf blocks (%.1f MB), "
        "depth %d, collapse %.1f ms\n",
        scene.bvh.nodes.size(), scene.bvh.nodes.size() * sizeof(BvhNode) / 1e6, binary_ms, wide->nodes.size(),
        wide->blocks.size(), wide_bvh_bytes(*wide) / 1e6, wide->depth, collapse_ms);
#if GPURT_CPU_RAYS_HAS_EMBREE
    std::printf("embree 3 HIGH build %.1f ms\n", embree_ms);
    std::printf("%-11s %9s %9s %10s %10s %10s %8s %8s %8s\n", "kind", "rays", "hits", "binary", "wide", "embree", "w/b",
                "w/e", "differ");
#else
    std::printf("(built without Embree: no peer column)\n");
    std::printf("%-11s %9s %9s %10s %10s %8s %8s\n", "kind", "rays", "hits", "binary", "wide", "w/b", "differ");
#endif
    FILE* out = csv.empty() ? nullptr : std::fopen(csv.c_str(), "a");
    const std::vector<Ray>* sets[3] = {&primary, &shadow, &reflection};
    const char* names[3] = {"primary", "shadow", "reflection"};
    for (int k = 0; k < 3; ++k) {
        const std::vector<Ray>& rays = *sets[k];
        const bool any = k == 1;
        std::vector<Hit> hb(rays.size()), hw(rays.size());
        auto run = [&](const SceneView& v, std::vector<Hit>& h) {
            return time_frames(rays.size(), threads, frames, [&](std::size_t i) {
                h[i] = any ? Hit{0.0f, occluded(v, rays[i]) ? 0u : k_no_hit} : closest_hit(v, rays[i]);
            });
        };
        const double ms_b = run(bin, hb);
        const double ms_w = run(wv, hw);
        std::size_t n_hits = 0, differ = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
            n_hits += hb[i].found();
            differ += hb[i].prim != hw[i].prim || hb[i].t != hw[i].t;
        }
        const double mb = rays.size() / (ms_b * 1e3), mw = rays.size() / (ms_w * 1e3);
#if GPURT_CPU_RAYS_HAS_EMBREE
        std::vector<unsigned> eh(rays.size());
        const double ms_e = time_frames(rays.size(), threads, frames, [&](std::size_t i) {
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            eh[i] = any ? (esc.occluded(rays[i], ctx) ? 1u : 0u) : esc.closest(rays[i], ctx).prim;
        });
        const double me = rays.size() / (ms_e * 1e3);
        std::printf("%-11s %9zu %9zu %10.1f %10.1f %10.1f %8.2f %8.2f %8zu\n", names[k], rays.size(), n_hits, mb, mw,
                    me, mw / mb, mw / me, differ);
        if (out)
            std::fprintf(out, "%s,%zu,%s,%d,%s,%zu,%zu,%.2f,%.2f,%.2f,%zu\n", mesh_path.c_str(), scene.triangles.size(),
                         names[k], threads, simd_isa_name(isa), rays.size(), n_hits, mb, mw, me, differ);
#else
        std::printf("%-11s %9zu %9zu %10.1f %10.1f %8.2f %8zu\n", names[k], rays.size(), n_hits, mb, mw, mw / mb,
                    differ);
        if (out)
            std::fprintf(out, "%s,%zu,%s,%d,%s,%zu,%zu,%.2f,%.2f,,%zu\n", mesh_path.c_str(), scene.triangles.size(),
                         names[k], threads, simd_isa_name(isa), rays.size(), n_hits, mb, mw, differ);
#endif
    }
    std::printf(
        "(Mrays/s; w/b = wide over binary, w/e = wide over Embree; differ = rays whose wide hit is not the "
        "binary one)\n");
    if (out) std::fclose(out);
#if GPURT_CPU_RAYS_HAS_EMBREE
    rtcReleaseDevice(dev);
#endif
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "gpurt_cpu_rays: %s\n", e.what());
    return 1;
}
