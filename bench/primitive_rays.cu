// primitive_rays: issue 15's performance comparison on the GPU (bench/primitives_workload.hpp):
// N mixed format 1.3 primitives against the same scene tessellated to triangles, closest hits of
// the same rays through each scene's BVH with cuda/trace_rays.cuh; prints the median kernel
// time per ray of both, their ratio (issue 15 asks ≤ 1.3), and checks the GPU's hits against
// the CPU's on both scenes.
//
//   primitive_rays [--count 100000] [--segments 16] [--rays 4000000] [--runs 15] [--kinds box,torus,...]
//                [--primitives-only]
// (--kinds: the kinds of primitives_workload.hpp the scene takes in turn; default all five;
// --primitives-only: the analytic scene alone, for comparing builds of the shape code)
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cuda/device_buffer.hpp"
#include "gpurt/cuda/device_scene.hpp"
#include "gpurt/cuda/trace_rays.cuh"

#include "bench_util.hpp"
#include "gpu_timing.cuh"
#include "primitives_workload.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

using namespace gpurt;
using namespace gpurt::bench;

namespace {

/// Rays whose GPU hit differs from the CPU's (hit/miss or primitive).
std::size_t mismatches(const SceneView& host, const std::vector<Ray>& rays, const std::vector<Hit>& gpu) {
    std::vector<std::size_t> bad(rays.size(), 0);
    parallel_chunks(rays.size(), hardware_threads(), 4096, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            const Hit h = closest_hit(host, rays[i]);
            bad[i] = h.found() != gpu[i].found() || (h.found() && h.prim != gpu[i].prim);
        }
    });
    std::size_t n = 0;
    for (std::size_t x : bad) n += x;
    return n;
}

}  // namespace

int main(int argc, char** argv) try {
    std::size_t count = 100000, nrays = 4000000;
    int segments = 16, runs = 15;
    std::vector<std::uint32_t> kinds;
    bool kinds_given = false, primitives_only = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const char* v = i + 1 < argc ? argv[i + 1] : "0";
        if (a == "--count") count = std::strtoull(v, nullptr, 10), ++i;
        else if (a == "--segments") segments = std::atoi(v), ++i;
        else if (a == "--rays") nrays = std::strtoull(v, nullptr, 10), ++i;
        else if (a == "--runs") runs = std::atoi(v), ++i;
        else if (a == "--kinds") kinds = parse_primitive_kinds(v), kinds_given = true, ++i;
        else if (a == "--primitives-only") primitives_only = true;
        else {
            std::fprintf(
                stderr,
                "usage: primitive_rays [--count N] [--segments N] [--rays N] [--runs N] [--kinds box,torus,...]\n"
                "                      [--primitives-only]\n");
            return 2;
        }
    }
    if (kinds_given && kinds.empty()) {
        std::fprintf(stderr, "--kinds: a comma-separated list of box, cylinder, cone, disc, torus\n");
        return 2;
    }
    Scene analytic = primitives_scene(count, 15, kinds);
    Scene tess = primitives_only ? Scene{} : tessellated_scene(analytic, segments);
    build_scene_bvh(analytic);
    if (!primitives_only) build_scene_bvh(tess);
    const std::vector<Ray> rays = primitives_rays(analytic, nrays);
    const auto n = static_cast<std::uint32_t>(rays.size());
    cudaDeviceProp prop{};
    GPURT_CUDA_CHECK(cudaGetDeviceProperties(&prop, 0));
    cuda::DeviceBuffer<Ray> d_rays;
    d_rays.upload(rays.data(), rays.size());
    cuda::DeviceBuffer<Hit> d_hits(rays.size());
    double ms[2];
    std::size_t bad[2], hits[2];
    const Scene* scenes[2] = {&analytic, &tess};
    const int sides = primitives_only ? 1 : 2;
    for (int k = 0; k < sides; ++k) {
        cuda::DeviceScene d(make_view(*scenes[k]));
        const SceneView dv = d.view();
        ms[k] = gpu_median_ms(runs, [&] { cuda::launch_closest_hit(dv, d_rays.data(), d_hits.data(), n); });
        std::vector<Hit> h(rays.size());
        d_hits.download(h.data(), h.size());
        bad[k] = mismatches(make_view(*scenes[k]), rays, h);
        hits[k] = 0;
        for (const Hit& x : h) hits[k] += x.found();
    }
    std::printf("%s: %zu primitives, %zu triangles (%d segments), %zu rays, median of %d\n", prop.name, count,
                tess.triangles.size(), segments, rays.size(), runs);
    std::printf("primitives: %.3f ns/ray (%.1f Mrays/s), %zu hits, %zu GPU/CPU mismatches\n", 1e6 * ms[0] / n,
                n / ms[0] / 1e3, hits[0], bad[0]);
    if (primitives_only) return bad[0] > n / 10000 ? 1 : 0;
    std::printf("triangles:  %.3f ns/ray (%.1f Mrays/s), %zu hits, %zu GPU/CPU mismatches\n", 1e6 * ms[1] / n,
                n / ms[1] / 1e3, hits[1], bad[1]);
    std::printf("ratio primitives / triangles: %.3f (issue 15: at most 1.3)\n", ms[0] / ms[1]);
    return bad[0] + bad[1] > n / 10000 ? 1 : 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "primitive_rays: %s\n", e.what());
    return 2;
}
