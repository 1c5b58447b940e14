// mesh_rays: the "mesh-rays" workload of shared/bench/PEERS.md on gpurt's GPU and CPU
// paths. Prints BVH build time and Mrays/s for primary, shadow and reflection rays, checks
// that the GPU finds the CPU's hits, and appends a CSV row per measurement.
//
//   mesh_rays MESH.obj [--runs 25] [--cpu-frames 5] [--threads N] [--csv FILE] [--no-cpu]
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cuda/device_buffer.hpp"
#include "gpurt/cuda/device_scene.hpp"
#include "gpurt/cuda/trace_rays.cuh"
#include "gpurt/io/obj.hpp"
#include "gpurt/scene.hpp"

#include "bench_util.hpp"
#include "gpu_timing.cuh"
#include "mesh_rays_workload.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

using namespace gpurt;
using namespace gpurt::bench;

namespace {

struct KindResult {
    const char* kind;
    std::size_t rays = 0;
    std::size_t hits = 0;  ///< hits, or occluded rays for shadow rays
    double gpu_ms = 0.0, cpu_ms = 0.0;
    std::size_t mismatches = 0;  ///< GPU vs CPU: hit/miss or primitive differs
};

}  // namespace

int main(int argc, char** argv) try {
    if (argc < 2) {
        std::fprintf(stderr,
                     "usage: mesh_rays MESH.obj [--runs N] [--cpu-frames N] [--threads N] [--csv FILE] [--no-cpu]\n");
        return 2;
    }
    const std::string mesh_path = argv[1];
    int runs = 25, cpu_frames = 5, threads = hardware_threads();
    bool run_cpu = true;
    std::string csv;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
        if (a == "--runs") runs = std::atoi(next().c_str());
        else if (a == "--cpu-frames") cpu_frames = std::atoi(next().c_str());
        else if (a == "--threads") threads = std::atoi(next().c_str());
        else if (a == "--csv") csv = next();
        else if (a == "--no-cpu") run_cpu = false;
        else {
            std::fprintf(stderr, "mesh_rays: unknown option %s\n", a.c_str());
            return 2;
        }
    }

    Scene scene;
    double t0 = now_ms();
    scene.triangles = load_obj(mesh_path);
    const double load_ms = now_ms() - t0;
    scene.materials.push_back(Material{1.0f, 0.0f, 0.0f, 1.0f, 0.0f});

    // BVH build on all cores: median of 5 builds.
    std::vector<double> builds;
    BvhBuildOptions bopt;
    bopt.threads = threads;
    for (int i = 0; i < 5; ++i) {
        t0 = now_ms();
        build_scene_bvh(scene, bopt);
        builds.push_back(now_ms() - t0);
    }
    const double build_ms = median(builds);
    const SceneView host_view = make_view(scene);

    const MeshRaysSetup setup = mesh_rays_setup(scene.triangles);
    const std::vector<Ray> primary = primary_rays(setup);
    std::vector<Hit> cpu_hits(primary.size());
    parallel_chunks(primary.size(), threads, 1024, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) cpu_hits[i] = closest_hit(host_view, primary[i]);
    });
    std::vector<Ray> shadow, reflection;
    secondary_rays(setup, scene.triangles, primary, cpu_hits, shadow, reflection);

    cudaDeviceProp prop{};
    GPURT_CUDA_CHECK(cudaGetDeviceProperties(&prop, 0));
    cuda::DeviceScene dscene(make_view(scene));
    const SceneView dview = dscene.view();

    KindResult results[3] = {{"primary"}, {"shadow"}, {"reflection"}};
    const std::vector<Ray>* sets[3] = {&primary, &shadow, &reflection};
    for (int k = 0; k < 3; ++k) {
        const std::vector<Ray>& rays = *sets[k];
        KindResult& r = results[k];
        r.rays = rays.size();
        const auto n = static_cast<std::uint32_t>(rays.size());
        cuda::DeviceBuffer<Ray> d_rays;
        d_rays.upload(rays.data(), rays.size());
        std::vector<Hit> ref(rays.size());
        std::vector<std::uint8_t> ref_occ(rays.size());
        if (k == 1) {
            cuda::DeviceBuffer<std::uint8_t> d_occ(rays.size());
            r.gpu_ms = gpu_median_ms(runs, [&] { cuda::launch_occluded(dview, d_rays.data(), d_occ.data(), n); });
            std::vector<std::uint8_t> occ(rays.size());
            d_occ.download(occ.data(), occ.size());
            parallel_chunks(rays.size(), threads, 1024, [&](std::size_t b, std::size_t e) {
                for (std::size_t i = b; i < e; ++i) ref_occ[i] = occluded(host_view, rays[i]) ? 1 : 0;
            });
            for (std::size_t i = 0; i < occ.size(); ++i) {
                r.hits += occ[i];
                r.mismatches += occ[i] != ref_occ[i];
            }
        } else {
            cuda::DeviceBuffer<Hit> d_hits(rays.size());
            r.gpu_ms = gpu_median_ms(runs, [&] { cuda::launch_closest_hit(dview, d_rays.data(), d_hits.data(), n); });
            std::vector<Hit> hits(rays.size());
            d_hits.download(hits.data(), hits.size());
            parallel_chunks(rays.size(), threads, 1024, [&](std::size_t b, std::size_t e) {
                for (std::size_t i = b; i < e; ++i) ref[i] = closest_hit(host_view, rays[i]);
            });
            for (std::size_t i = 0; i < hits.size(); ++i) {
                r.hits += hits[i].found();
                r.mismatches += hits[i].prim != ref[i].prim;
            }
        }
        if (run_cpu) {
            std::vector<double> frames;
            for (int f = 0; f < cpu_frames; ++f) {
                t0 = now_ms();
                parallel_chunks(rays.size(), threads, 1024, [&](std::size_t b, std::size_t e) {
                    if (k == 1) {
                        for (std::size_t i = b; i < e; ++i) ref_occ[i] = occluded(host_view, rays[i]) ? 1 : 0;
                    } else {
                        for (std::size_t i = b; i < e; ++i) ref[i] = closest_hit(host_view, rays[i]);
                    }
                });
                frames.push_back(now_ms() - t0);
            }
            r.cpu_ms = median(frames);
        }
    }

    std::printf(
        "mesh-rays on %s: %zu triangles, load %.0f ms, BVH build %.1f ms (%d threads, median of 5), %zu nodes, depth "
        "%d\n",
        mesh_path.c_str(), scene.triangles.size(), load_ms, build_ms, threads, scene.bvh.nodes.size(), scene.bvh.depth);
    std::printf("GPU: %s, %d SMs; GPU median of %d launches after 3 warm-up, CPU median of %d frames on %d threads\n",
                prop.name, prop.multiProcessorCount, runs, cpu_frames, threads);
    std::printf("%-11s %10s %10s %10s %12s %12s %10s\n", "kind", "rays", "hits", "gpu_ms", "gpu_Mrays/s", "cpu_Mrays/s",
                "mismatch");
    FILE* out = csv.empty() ? nullptr : std::fopen(csv.c_str(), "a");
    for (const KindResult& r : results) {
        const double g = r.gpu_ms > 0 ? r.rays / (r.gpu_ms * 1e3) : 0.0;
        const double c = r.cpu_ms > 0 ? r.rays / (r.cpu_ms * 1e3) : 0.0;
        std::printf("%-11s %10zu %10zu %10.3f %12.1f %12.1f %10zu\n", r.kind, r.rays, r.hits, r.gpu_ms, g, c,
                    r.mismatches);
        if (out)
            std::fprintf(out, "%s,%zu,%s,%zu,%zu,%.4f,%.1f,%.4f,%.1f,%zu,%.2f\n", mesh_path.c_str(),
                         scene.triangles.size(), r.kind, r.rays, r.hits, r.gpu_ms, g, r.cpu_ms, c, r.mismatches,
                         build_ms);
    }
    if (out) std::fclose(out);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "mesh_rays: %s\n", e.what());
    return 1;
}
