// Whole images: every scene in scenes/, the golden set and generated benchmark scenes,
// rendered on the GPU (include/gpurt/cuda/render.cuh), against the CPU renderer
// (include/gpurt/cpu/render.hpp) and the committed golden PNGs. Acceptance (issue 3): at
// least 99.9 % of pixels within 1/255 in every channel. Also the error paths: out of device
// memory and a kernel fault become gpurt::CudaError.
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cpu/render.hpp"
#include "gpurt/cuda/device_scene.hpp"
#include "gpurt/cuda/render.cuh"
#include "gpurt/io/scene_file.hpp"
#include "gpurt/io/scene_generator.hpp"

#include "golden_cases.hpp"  // tests/golden
#include "gpu_harness.cuh"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

// stb_image comes with gpurt/io/scene_file.hpp (io/stb_image.hpp: one static copy per
// translation unit); a second copy here would not compile.
#include "gpurt/io/stb_image.hpp"

using namespace gpurt;

namespace {

struct ImageDiff {
    std::size_t pixels = 0, exact = 0, within1 = 0;
    int max_diff = 0;
    double fraction_within1() const { return pixels ? double(within1) / double(pixels) : 0.0; }
};

ImageDiff compare(const Image& a, const Image& b) {
    ImageDiff d;
    if (a.width != b.width || a.height != b.height) return d;
    d.pixels = static_cast<std::size_t>(a.width) * a.height;
    for (std::size_t i = 0; i < d.pixels; ++i) {
        int m = 0;
        for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(int(a.rgb[i * 3 + c]) - int(b.rgb[i * 3 + c])));
        d.exact += m == 0;
        d.within1 += m <= 1;
        d.max_diff = std::max(d.max_diff, m);
    }
    return d;
}

/// One summary line per comparison, grep-able by tools/gpu-suite.sh ("IMAGE name ...").
void report(const std::string& name, const ImageDiff& d, const RayCounts& cpu, const RayCounts& gpu, float gpu_ms) {
    std::printf(
        "IMAGE %-26s pixels %8zu exact %8zu within1/255 %8zu (%.4f %%) max %3d  rays cpu %llu gpu %llu  gpu %.3f ms\n",
        name.c_str(), d.pixels, d.exact, d.within1, 100.0 * d.fraction_within1(), d.max_diff,
        static_cast<unsigned long long>(cpu.total()), static_cast<unsigned long long>(gpu.total()), gpu_ms);
    std::fflush(stdout);
}

/// Renders `scene` on both sides and checks the 99.9 % criterion.
ImageDiff gpu_against_cpu(const std::string& name, const Scene& scene, Image* gpu_out = nullptr) {
    Image cpu, gpu;
    const CpuRenderResult rc = render_cpu(make_view(scene), scene.camera, scene.settings, cpu);
    cuda::DeviceScene d_scene(make_view(scene));
    cuda::FrameRenderer renderer;
    RayCounts gc{};
    const cuda::FrameTiming t = renderer.render(d_scene.view(), scene.camera, scene.settings, gpu, gc);
    const ImageDiff d = compare(cpu, gpu);
    report(name, d, rc.counts, gc, t.total_ms);
    EXPECT_EQ(d.pixels, static_cast<std::size_t>(scene.camera.width) * scene.camera.height);
    EXPECT_GE(d.fraction_within1(), 0.999)
        << name << ": " << d.pixels - d.within1 << " pixels differ by more than 1/255";
    EXPECT_EQ(rc.counts.primary, gc.primary) << name;
    // A grazing hit decided the other way changes a subtree; the totals stay within 0.1 %.
    EXPECT_NEAR(double(gc.total()), double(rc.counts.total()), 1e-3 * double(rc.counts.total()) + 8) << name;
    if (gpu_out) *gpu_out = gpu;
    return d;
}

/// Reads `path` into `s`. Mesh scenes (format 1.1) name OBJ files in ../shared/meshes,
/// which the device machine does not have: those return false (printed as skipped); any
/// other reading error is a failure and throws.
bool read_unless_mesh_missing(const std::string& path, Scene& s) {
    try {
        s = read_scene_file(path);
        return true;
    } catch (const Error& e) {
        const std::string what = e.what();
        if (what.find(".obj") == std::string::npos) throw;
        std::printf("IMAGE %-26s skipped: %s\n", std::filesystem::path(path).stem().string().c_str(), what.c_str());
        return false;
    }
}

std::vector<std::string> scene_files() {
    std::vector<std::string> files;
    const std::filesystem::path dir = std::filesystem::path(gputest::source_dir()) / "scenes";
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
        if (e.path().extension() == ".txt") files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    return files;
}

}  // namespace

TEST(GpuRender, EverySceneMatchesTheCpu) {
    GPURT_REQUIRE_GPU();
    const std::vector<std::string> files = scene_files();
    ASSERT_FALSE(files.empty()) << "no scenes in " << gputest::source_dir() << "/scenes";
    int rendered = 0;
    for (const std::string& f : files) {
        const std::string name = std::filesystem::path(f).stem().string();
        Scene s;
        if (!read_unless_mesh_missing(f, s)) continue;
        if (s.object_count() > 20000) {  // a mesh: brute force would take minutes on the CPU
            build_scene_bvh(s);
        }
        gpu_against_cpu(name, s);
        ++rendered;
    }
    EXPECT_GE(rendered, 4) << "the four v1.0 scenes of issue 2 at least";
}

TEST(GpuRender, EverySceneThroughItsBvhMatchesTheBruteForceCpu) {
    GPURT_REQUIRE_GPU();
    for (const std::string& f : scene_files()) {
        Scene brute;
        if (!read_unless_mesh_missing(f, brute)) continue;
        if (brute.object_count() > 20000) continue;  // meshes: EverySceneMatchesTheCpu covers them
        Scene with_bvh = brute;
        build_scene_bvh(with_bvh);
        Image cpu, gpu;
        render_cpu(make_view(brute), brute.camera, brute.settings, cpu);
        cuda::DeviceScene d_scene(make_view(with_bvh));
        cuda::FrameRenderer renderer;
        RayCounts gc{};
        const cuda::FrameTiming t = renderer.render(d_scene.view(), with_bvh.camera, with_bvh.settings, gpu, gc);
        const ImageDiff d = compare(cpu, gpu);
        report(std::filesystem::path(f).stem().string() + "+bvh", d, RayCounts{}, gc, t.total_ms);
        EXPECT_GE(d.fraction_within1(), 0.999) << f;
    }
}

TEST(GpuRender, GoldenSetMatchesCpuAndCommittedPngs) {
    GPURT_REQUIRE_GPU();
    // The golden tests' cases (tests/golden/golden_cases.hpp); a missing reference skips its case.
    int compared = 0;
    for (const golden::Case& c : golden::k_cases) {
        const std::string scene_path = golden::scene_path(gputest::source_dir(), c);
        const std::string ref_path = golden::ref_path(gputest::source_dir(), c);
        if (!std::filesystem::exists(scene_path) || !std::filesystem::exists(ref_path)) continue;
        Scene s = read_scene_file(scene_path);
        golden::set_image_size(s, c.width, c.height);
        Image gpu;
        gpu_against_cpu(std::string("golden/") + c.name, s, &gpu);
        int w = 0, h = 0, n = 0;
        unsigned char* px = stbi_load(ref_path.c_str(), &w, &h, &n, 3);
        ASSERT_NE(px, nullptr) << ref_path;
        Image ref(w, h);
        std::copy(px, px + static_cast<std::size_t>(w) * h * 3, ref.rgb.begin());
        stbi_image_free(px);
        const ImageDiff d = compare(gpu, ref);
        report(std::string("golden-png/") + c.name, d, RayCounts{}, RayCounts{}, 0.0f);
        EXPECT_GE(d.fraction_within1(), 0.999) << c.name << " against " << ref_path;
        ++compared;
    }
    RecordProperty("golden_compared", compared);
}

TEST(GpuRender, GeneratedBenchScenesMatchTheCpu) {
    GPURT_REQUIRE_GPU();
    struct Row {
        int objects, lights, depth;
        bool spheres_only;
    };
    const Row rows[] = {{111, 5, 4, false}, {222, 1, 4, false}, {20, 1, 0, false}, {50, 3, 4, true},
                        {20, 3, 2, true},   {111, 8, 7, false}, {40, 2, 12, false}};
    for (const Row& r : rows) {
        GeneratorOptions o;
        o.objects = r.objects;
        o.lights = r.lights;
        o.depth = r.depth;
        o.spheres_only = r.spheres_only;
        o.width = o.height = 350;
        const Scene s = generate_scene(o);
        char name[64];
        std::snprintf(name, sizeof name, "gen-%d%s-l%d-d%d", r.objects, r.spheres_only ? "s" : "", r.lights, r.depth);
        gpu_against_cpu(name, s);
    }
}

namespace {

/// Renders `scene` (a device view) with the default kernel, then with each of `variants`, and
/// expects the same pixels and ray counts, bit for bit, and one primary ray a pixel.
void expect_variants_match_default(cuda::FrameRenderer& renderer, const SceneView& scene, const Camera& cam,
                                   const RenderSettings& settings, const std::vector<cuda::KernelOptions>& variants,
                                   const std::string& label) {
    const std::uint64_t pixels = static_cast<std::uint64_t>(cam.width) * cam.height;
    Image base;
    RayCounts cb{};
    renderer.render(scene, cam, settings, base, cb);
    EXPECT_EQ(cb.primary, pixels) << label << " default";
    for (std::size_t v = 0; v < variants.size(); ++v) {
        Image img;
        RayCounts c{};
        renderer.render(scene, cam, settings, img, c, {}, variants[v]);
        EXPECT_EQ(img.rgb, base.rgb) << label << " variant " << v;
        EXPECT_EQ(c.total(), cb.total()) << label << " variant " << v;
        EXPECT_EQ(c.primary, pixels) << label << " variant " << v;
    }
}

}  // namespace

TEST(GpuRender, EveryKernelVariantGivesTheSameImage) {
    GPURT_REQUIRE_GPU();
    // Stack sizes, persistent warps or one block per tile, register limits: the same pixels
    // and the same ray counts, bit for bit (each pixel runs the same code).
    GeneratorOptions o;
    o.width = 203;  // not a multiple of the tile or block sides
    o.height = 157;
    for (int depth = 0; depth <= 9; ++depth) {
        o.depth = depth;
        const Scene s = generate_scene(o);
        cuda::FrameRenderer renderer;
        std::vector<cuda::KernelOptions> variants(3);
        variants[0].stack = cuda::StackMode::full;
        variants[1].persistent = false;
        variants[2].persistent = false;
        variants[2].stack = cuda::StackMode::full;
        if (depth == 4) {
            for (int mb : {1, 6, 8})
                for (bool persistent : {true, false}) {
                    cuda::KernelOptions k;
                    k.min_blocks = mb;
                    k.persistent = persistent;
                    variants.push_back(k);
                }
        }
        const cuda::DeviceScene d(make_view(s));
        expect_variants_match_default(renderer, d.view(), s.camera, s.settings, variants,
                                      "depth " + std::to_string(depth));

        // The BVH kernels: this BVH is small, so the default has no register cap; against it the
        // kernel for BVHs beyond the L2 (8 blocks an SM) at every depth, both launch shapes,
        // and at depth 4 the explicit caps 1, 6 and 8.
        Scene sb = s;
        build_scene_bvh(sb);
        std::vector<cuda::KernelOptions> bvh_variants(2);
        bvh_variants[0].large_bvh_kernel = true;
        bvh_variants[1].large_bvh_kernel = true;
        bvh_variants[1].persistent = false;
        if (depth == 4) {
            for (int mb : {1, 6, 8}) {
                cuda::KernelOptions k;
                k.min_blocks = mb;
                bvh_variants.push_back(k);
            }
        }
        const cuda::DeviceScene db(make_view(sb));
        expect_variants_match_default(renderer, db.view(), sb.camera, sb.settings, bvh_variants,
                                      "BVH, depth " + std::to_string(depth));
    }
}

TEST(GpuErrors, OutOfDeviceMemoryIsACudaError) {
    GPURT_REQUIRE_GPU();
    try {
        cuda::DeviceBuffer<char> huge(std::size_t(1) << 50);  // 1 PiB
        FAIL() << "a 1 PiB allocation succeeded";
    } catch (const CudaError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("cudaMalloc"), std::string::npos) << what;
        EXPECT_NE(what.find("cudaErrorMemoryAllocation"), std::string::npos) << what;
        EXPECT_NE(e.where().find("device_buffer.hpp"), std::string::npos) << e.where();
    }
    // The context is still usable afterwards.
    cuda::DeviceBuffer<int> small(16);
    small.fill_bytes(0);
    GPURT_CUDA_CHECK(cudaDeviceSynchronize());
}

TEST(GpuErrorsDeathTest, KernelFaultIsACudaError) {
    GPURT_REQUIRE_GPU();
    // A fault poisons the CUDA context, so it runs in a child process (re-executed binary).
    ::testing::FLAGS_gtest_death_test_style = "threadsafe";
    EXPECT_EXIT(
        {
            GeneratorOptions o;
            o.width = o.height = 64;
            const Scene s = generate_scene(o);
            cuda::DeviceScene d(make_view(s));
            SceneView bad = d.view();
            bad.spheres = reinterpret_cast<const Sphere*>(std::uintptr_t(0x10));  // not device memory
            cuda::FrameRenderer renderer;
            Image img;
            RayCounts c{};
            try {
                renderer.render(bad, s.camera, s.settings, img, c);
            } catch (const CudaError& e) {
                std::fprintf(stderr, "CudaError: %s\n", e.what());
                std::exit(1);
            }
            std::exit(0);
        },
        ::testing::ExitedWithCode(1), "CudaError: .*(cudaErrorIllegalAddress|illegal memory access)");
}

TEST(GpuRender, FloatFilmAndSamplesMatchTheCpu) {
    GPURT_REQUIRE_GPU();
    // The float film path (the copy back of linear floats) and several samples per pixel,
    // jittered or not: the same pixel path on both sides (pixel.hpp).
    GeneratorOptions o;
    o.objects = 60;
    o.lights = 3;
    o.depth = 3;
    o.width = 161;
    o.height = 123;
    Scene s = generate_scene(o);
    build_scene_bvh(s);
    cuda::DeviceScene d(make_view(s));
    cuda::FrameRenderer renderer;
    for (int samples : {1, 4, 9}) {
        for (bool jitter : {false, true}) {
            RenderSettings rs = s.settings;
            rs.samples = samples;
            rs.jitter = jitter;
            rs.seed = 12345u;
            rs.background = Vec3(0.1f, 0.2f, 0.3f);
            Film cpu, gpu;
            const CpuRenderResult rc = render_cpu(make_view(s), s.camera, rs, cpu);
            RayCounts gc{};
            renderer.render(d.view(), s.camera, rs, gpu, gc);
            ASSERT_EQ(gpu.rgb.size(), cpu.rgb.size());
            EXPECT_EQ(gc.primary, static_cast<std::uint64_t>(s.camera.width) * s.camera.height * samples);
            EXPECT_EQ(gc.primary, rc.counts.primary);
            const ImageDiff diff = compare(to_image(cpu), to_image(gpu));
            report("film-s" + std::to_string(samples) + (jitter ? "-jitter" : ""), diff, rc.counts, gc, 0.0f);
            EXPECT_GE(diff.fraction_within1(), 0.999) << samples << " samples, jitter " << jitter;
            // One launch for all samples (the default) or a launch per 1 or 4 of them: each
            // thread adds its pixel's samples into the frame in sample order, so the film is the
            // same value for value, and so are the ray counts.
            for (int per_launch : {1, 4}) {
                if (per_launch >= samples) continue;
                cuda::KernelOptions k;
                k.samples_per_launch = per_launch;
                Film split;
                RayCounts sc{};
                renderer.render(d.view(), s.camera, rs, split, sc, k);
                ASSERT_EQ(split.rgb.size(), gpu.rgb.size());
                EXPECT_EQ(std::memcmp(split.rgb.data(), gpu.rgb.data(), gpu.rgb.size() * sizeof(float)), 0)
                    << samples << " samples, " << per_launch << " a launch: not the same bits";
                EXPECT_EQ(sc.total(), gc.total()) << samples << " samples, " << per_launch << " a launch";
            }
            // The fused 8-bit path is the film's conversion, on the device.
            Image bytes;
            RayCounts bc{};
            renderer.render(d.view(), s.camera, rs, bytes, bc);
            const ImageDiff fused = compare(bytes, to_image(gpu));
            EXPECT_EQ(fused.max_diff <= 1, true) << "fused bytes against the film's";
            EXPECT_GE(fused.fraction_within1(), 1.0);
        }
    }
}
