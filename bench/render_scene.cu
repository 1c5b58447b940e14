// render_scene: times whole frames of a scene file on the GPU (issue 4's full render:
// rays per second over every kind of ray) and checks the frame against the CPU renderer.
//
//   render_scene SCENE.txt [--runs 10] [--accel bvh|none] [--size WxH] [--png OUT.png] [--no-cpu] [--sweep]
//                [--film] [--spp N] [--per-launch K]
// --per-launch K: at most K samples a launch (KernelOptions::samples_per_launch; default all).
// --sweep (depth 3 or 4, with a BVH): also times the BVH kernel under each register cap,
// __launch_bounds__(128, 1 / 5 / 6 / 8) (the library takes 6 for a BVH larger than the L2,
// else none), and with the L1/shared carveout at its largest L1; each frame is compared byte
// for byte with the library default's.
// GPU time: CUDA events around the render kernel (and with the copy of the frame back),
// median of --runs frames after 2 warm-up frames. CPU: one frame on all cores.
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cpu/render.hpp"
#include "gpurt/cuda/device_scene.hpp"
#include "gpurt/cuda/render.cuh"
#include "gpurt/io/png.hpp"
#include "gpurt/io/scene_file.hpp"

#include "bench_util.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

using namespace gpurt;
using namespace gpurt::bench;

namespace {

/// Median kernel time of render_kernel_persistent<Capacity, MinBlocks, true> (BVH) over
/// `runs` frames after 2 warm-ups, with the carveout set to `carveout` (-1: the driver's
/// choice); `attr` receives the kernel's attributes, `differing` the bytes of its frame that
/// differ from `reference`.
template <int Capacity, int MinBlocks>
double time_variant(const SceneView& view, const Camera& cam, const RenderSettings& settings, int runs, int carveout,
                    const Image& reference, cudaFuncAttributes& attr, std::size_t& differing) {
    const auto kernel = cuda::detail::render_kernel_persistent<Capacity, MinBlocks, true, false, false>;
    GPURT_CUDA_CHECK(cudaFuncSetAttribute(kernel, cudaFuncAttributePreferredSharedMemoryCarveout, carveout));
    GPURT_CUDA_CHECK(cudaFuncGetAttributes(&attr, kernel));
    const std::size_t bytes = static_cast<std::size_t>(cam.width) * cam.height * 3;
    cuda::DeviceBuffer<float> rgb(bytes);
    cuda::DeviceBuffer<unsigned long long> counts(cuda::k_device_counter_count);
    cudaEvent_t a, b;
    GPURT_CUDA_CHECK(cudaEventCreate(&a));
    GPURT_CUDA_CHECK(cudaEventCreate(&b));
    std::vector<double> times;
    for (int i = 0; i < runs + 2; ++i) {
        GPURT_CUDA_CHECK(cudaMemset(counts.data(), 0, counts.bytes()));
        GPURT_CUDA_CHECK(cudaEventRecord(a));
        cuda::FrameOut out;
        out.rgbf = rgb.data();
        out.pitch = cam.width;
        cuda::detail::launch_persistent<Capacity, MinBlocks, true>(view, cam, settings, 0, 0, cam.width, cam.height,
                                                                   out, counts.data(), nullptr);
        GPURT_CUDA_CHECK(cudaEventRecord(b));
        GPURT_CUDA_CHECK(cudaEventSynchronize(b));
        float ms = 0.0f;
        GPURT_CUDA_CHECK(cudaEventElapsedTime(&ms, a, b));
        if (i >= 2) times.push_back(ms);
    }
    std::vector<float> host(bytes);
    rgb.download(host.data(), bytes);
    differing = 0;
    for (std::size_t i = 0; i < bytes; ++i) differing += to_byte(host[i]) != reference.rgb[i];
    cudaEventDestroy(a);
    cudaEventDestroy(b);
    return median(times);
}

/// The sweep of --sweep for stack capacity `Capacity` (depth Capacity − 1).
template <int Capacity>
void sweep_variants(const SceneView& view, const Camera& cam, const RenderSettings& settings, int runs, double rays,
                    const Image& reference) {
    struct Row {
        const char* name;
        int min_blocks, carveout;
    };
    const Row rows[] = {{"no cap (ptxas)", 1, -1},
                        {"minblocks5", 5, -1},
                        {"minblocks6 (large BVH)", 6, -1},
                        {"minblocks6 maxL1", 6, cudaSharedmemCarveoutMaxL1},
                        {"minblocks8", 8, -1},
                        {"no cap (again)", 1, -1}};
    for (const Row& r : rows) {
        cudaFuncAttributes attr{};
        std::size_t differing = 0;
        double ms = 0.0;
        if (r.min_blocks == 1)
            ms = time_variant<Capacity, 1>(view, cam, settings, runs, r.carveout, reference, attr, differing);
        else if (r.min_blocks == 5)
            ms = time_variant<Capacity, 5>(view, cam, settings, runs, r.carveout, reference, attr, differing);
        else if (r.min_blocks == 6)
            ms = time_variant<Capacity, 6>(view, cam, settings, runs, r.carveout, reference, attr, differing);
        else ms = time_variant<Capacity, 8>(view, cam, settings, runs, r.carveout, reference, attr, differing);
        std::printf(
            "sweep %-20s %3d regs %5zu B local: kernel %.3f ms (%.3g rays/s), %zu bytes differ from the library "
            "default\n",
            r.name, attr.numRegs, static_cast<std::size_t>(attr.localSizeBytes), ms, rays / (ms * 1e-3), differing);
    }
    // The carveout stays with the kernel: give the library's default back its driver choice.
    GPURT_CUDA_CHECK(cudaFuncSetAttribute(cuda::detail::render_kernel_persistent<Capacity, 6, true, false, false>,
                                          cudaFuncAttributePreferredSharedMemoryCarveout, -1));
}

}  // namespace

int main(int argc, char** argv) try {
    if (argc < 2) {
        std::fprintf(stderr,
                     "usage: render_scene SCENE.txt [--runs N] [--accel bvh|none] [--size WxH] [--png OUT] [--no-cpu] "
                     "[--sweep] [--film] [--spp N] [--per-launch K]\n");
        return 2;
    }
    const std::string path = argv[1];
    int runs = 10, width = 0, height = 0;
    std::string accel = "bvh", png;
    bool cpu = true, sweep = false, film = false;
    int spp = 0;
    cuda::KernelOptions opt;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
        if (a == "--runs") runs = std::atoi(next().c_str());
        else if (a == "--accel") accel = next();
        else if (a == "--png") png = next();
        else if (a == "--no-cpu") cpu = false;
        else if (a == "--sweep") sweep = true;
        else if (a == "--film") film = true;  // also time the float film (4x the copy back)
        else if (a == "--spp") spp = std::atoi(next().c_str());
        else if (a == "--per-launch") opt.samples_per_launch = std::atoi(next().c_str());
        else if (a == "--size") {
            const std::string s = next();
            width = std::atoi(s.c_str());
            height = std::atoi(s.substr(s.find('x') + 1).c_str());
        } else {
            std::fprintf(stderr, "render_scene: unknown option %s\n", a.c_str());
            return 2;
        }
    }
    double t0 = now_ms();
    Scene scene = read_scene_file(path);
    const double read_ms = now_ms() - t0;
    if (!scene.shapes.empty())  // its kernels are the shape-free ones (cuda/render.cuh, kernel_view)
        GPURT_THROW(UsageError, "render_scene times scenes without format 1.3 shapes; render this one with gpurt");
    if (width > 0) {
        scene.camera.zoom *= static_cast<float>(width) / static_cast<float>(scene.camera.width);
        scene.camera.width = width;
        scene.camera.height = height;
    }
    double build_ms = 0.0;
    if (accel == "bvh") {
        std::vector<double> builds;
        for (int i = 0; i < 3; ++i) {
            t0 = now_ms();
            build_scene_bvh(scene);
            builds.push_back(now_ms() - t0);
        }
        build_ms = median(builds);
    }
    cudaDeviceProp prop{};
    GPURT_CUDA_CHECK(cudaGetDeviceProperties(&prop, 0));
    cuda::DeviceScene dscene(make_view(scene));
    cuda::FrameRenderer renderer;
    Image gpu_image;
    RayCounts counts{};
    if (spp > 0) scene.settings.samples = spp;
    const RenderSettings& settings = scene.settings;
    for (int i = 0; i < 2; ++i) renderer.render(dscene.view(), scene.camera, settings, gpu_image, counts, {}, opt);
    std::vector<double> kernel, total;
    for (int i = 0; i < runs; ++i) {
        const cuda::FrameTiming t = renderer.render(dscene.view(), scene.camera, settings, gpu_image, counts, {}, opt);
        kernel.push_back(t.kernel_ms);
        total.push_back(t.total_ms);
    }
    const double k_ms = median(kernel), t_ms = median(total);
    const double rays = static_cast<double>(counts.total());
    std::printf(
        "render_scene %s on %s: %dx%d depth %d, %zu spheres, %zu triangles, %zu lights, accel %s (build %.1f ms median "
        "of 3, read %.0f ms)\n",
        path.c_str(), prop.name, scene.camera.width, scene.camera.height, scene.settings.depth, scene.spheres.size(),
        scene.triangles.size(), scene.lights.size(), accel.c_str(), build_ms, read_ms);
    std::printf("rays: primary %llu shadow %llu reflection %llu refraction %llu total %llu (%.2f per pixel)\n",
                static_cast<unsigned long long>(counts.primary), static_cast<unsigned long long>(counts.shadow),
                static_cast<unsigned long long>(counts.reflection), static_cast<unsigned long long>(counts.refraction),
                static_cast<unsigned long long>(counts.total()),
                rays / (static_cast<double>(scene.camera.width) * scene.camera.height));
    std::printf("gpu: kernel %.3f ms (%.3g rays/s), with copy back %.3f ms (%.3g rays/s); median of %d\n", k_ms,
                rays / (k_ms * 1e-3), t_ms, rays / (t_ms * 1e-3), runs);
    if (film) {
        Film f;
        RayCounts fc{};
        std::vector<double> fk, ft;
        for (int i = 0; i < runs + 2; ++i) {
            const cuda::FrameTiming t = renderer.render(dscene.view(), scene.camera, settings, f, fc, opt);
            if (i >= 2) {
                fk.push_back(t.kernel_ms);
                ft.push_back(t.total_ms);
            }
        }
        const Image fb = to_image(f);
        std::size_t off = 0;
        for (std::size_t k = 0; k < fb.rgb.size(); ++k) off += std::abs(int(fb.rgb[k]) - int(gpu_image.rgb[k])) > 1;
        std::printf(
            "gpu film: kernel %.3f ms, with copy back of %.1f MB floats %.3f ms (bytes: %.3f ms); %zu "
            "values off by > 1/255 from the fused bytes\n",
            median(fk), f.rgb.size() * 4.0 / 1e6, median(ft), t_ms, off);
    }
    if (!png.empty()) write_png(gpu_image, png);
    if (sweep && dscene.view().bvh.node_count > 0 && (scene.settings.depth == 3 || scene.settings.depth == 4)) {
        if (scene.settings.depth == 3) sweep_variants<4>(dscene.view(), scene.camera, settings, runs, rays, gpu_image);
        else sweep_variants<5>(dscene.view(), scene.camera, settings, runs, rays, gpu_image);
    } else if (sweep) {
        std::printf("sweep: needs depth 3 or 4 and a BVH; skipped\n");
    }
    if (cpu) {
        Image cpu_image;
        t0 = now_ms();
        const CpuRenderResult r = render_cpu(make_view(scene), scene.camera, scene.settings, cpu_image);
        const double c_ms = now_ms() - t0;
        std::size_t off = 0, max_diff = 0;
        for (std::size_t p = 0; p < cpu_image.rgb.size() / 3; ++p) {
            std::size_t d = 0;
            for (int c = 0; c < 3; ++c) {
                const int a = cpu_image.rgb[3 * p + c], b = gpu_image.rgb[3 * p + c];
                d = std::max<std::size_t>(d, static_cast<std::size_t>(a > b ? a - b : b - a));
            }
            off += d > 1;
            max_diff = std::max(max_diff, d);
        }
        std::printf(
            "cpu: %.1f ms on %d threads (%.3g rays/s, %llu rays); gpu/cpu speed-up %.0fx; pixels off by > 1/255: %zu "
            "of %zu (%.4f %%), largest %zu\n",
            c_ms, hardware_threads(), static_cast<double>(r.counts.total()) / (c_ms * 1e-3),
            static_cast<unsigned long long>(r.counts.total()), c_ms / k_ms, off, cpu_image.rgb.size() / 3,
            100.0 * off / (cpu_image.rgb.size() / 3), max_diff);
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "render_scene: %s\n", e.what());
    return 1;
}
