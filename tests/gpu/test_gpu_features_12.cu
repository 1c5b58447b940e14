// Scene format 1.2 on the GPU (SPEC §8, issue 12): random scenes using every feature
// (tests/support/random_scene_12.hpp: samples and jitter, background, area lights, checker,
// Fresnel, absorption, filtered shadows, smooth and textured meshes, look-at cameras) rendered
// on the CPU and on the GPU — one frame, tiles on two workers of device 0, and brute force —
// with at least 99.9 % of the pixels within 1/255 and the same primary ray count.
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cpu/render.hpp"
#include "gpurt/cuda/backend.cuh"
#include "gpurt/cuda/device_scene.hpp"
#include "gpurt/cuda/render.cuh"
#include "gpurt/io/scene_file.hpp"
#include "gpurt/render/renderer.hpp"

#include "gpu_harness.cuh"
#include "random_scene_12.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

// In a namespace of its own, its CUDA names spelled gpurt::cuda: with `using namespace gpurt`
// visible at global scope, CUB's `cuda::std` (cuda/bvh_build.cuh, through tile_render.cuh)
// would be ambiguous in nvcc's generated stubs.
namespace gpurt_test {

using namespace gpurt;

namespace {

/// The generator's files in a fresh temporary folder; removed with it.
class TempScene {
public:
    explicit TempScene(const random12::Scene12& s) {
        char tmpl[] = "/tmp/gpurt_gpu12_XXXXXX";
        if (const char* d = mkdtemp(tmpl)) dir_ = d;
        for (const auto& f : s.files) write(f.first, f.second);
        path = write("scene.txt", s.text);
    }
    ~TempScene() {
        for (const std::string& f : files_) std::remove(f.c_str());
        if (!dir_.empty()) rmdir(dir_.c_str());
    }
    std::string path;

private:
    std::string write(const std::string& name, const std::string& bytes) {
        const std::string p = dir_ + "/" + name;
        std::ofstream(p, std::ios::binary) << bytes;
        files_.push_back(p);
        return p;
    }
    std::string dir_;
    std::vector<std::string> files_;
};

/// Fraction of pixels whose bytes (clamp · 255 · round) differ by at most 1, and the largest
/// difference.
double within1(const Film& a, const Film& b, int& max_diff) {
    max_diff = 0;
    if (a.rgb.size() != b.rgb.size() || a.rgb.empty()) return 0.0;
    const std::size_t n = a.rgb.size() / 3;
    std::size_t ok = 0;
    for (std::size_t i = 0; i < n; ++i) {
        int m = 0;
        for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(int(to_byte(a.rgb[3 * i + c])) - int(to_byte(b.rgb[3 * i + c]))));
        ok += m <= 1;
        max_diff = std::max(max_diff, m);
    }
    return double(ok) / double(n);
}

void check_seed(std::uint64_t seed, bool mesh, bool emitters = false) {
    random12::Options opt;
    opt.width = 160;
    opt.height = 120;
    opt.mesh = mesh;
    opt.emitters = emitters;
    const random12::Scene12 generated = random12::random_scene_12(seed, opt);
    const TempScene files(generated);
    Scene s = parse_scene_text(generated.text, files.path);
    const Scene brute = s;  // no BVH: every primitive for every ray
    build_scene_bvh(s);

    Film cpu;
    const CpuRenderResult rc = render_cpu(make_view(s), s.camera, s.settings, cpu);

    // One frame on device 0.
    gpurt::cuda::DeviceScene d(make_view(s));
    gpurt::cuda::FrameRenderer renderer;
    Film frame;
    RayCounts gc{};
    renderer.render(d.view(), s.camera, s.settings, frame, gc);
    int worst = 0;
    const double f_frame = within1(cpu, frame, worst);
    std::printf("IMAGE random12-%-4llu%s frame  within1/255 %.4f %%  max %d  rays cpu %llu gpu %llu\n",
                static_cast<unsigned long long>(seed), mesh ? " mesh" : "     ", 100.0 * f_frame, worst,
                static_cast<unsigned long long>(rc.counts.total()), static_cast<unsigned long long>(gc.total()));
    EXPECT_GE(f_frame, 0.999) << "seed " << seed << ": GPU frame against the CPU, largest difference " << worst;
    EXPECT_EQ(gc.primary, rc.counts.primary);
    EXPECT_NEAR(double(gc.total()), double(rc.counts.total()), 1e-3 * double(rc.counts.total()) + 8);

    // Tiles on two workers of device 0 (the several-GPU path), through the library renderer.
    RenderRequest req;
    req.backend = "gpu";
    req.devices = {0, 0};
    const RenderOutput tiles = render(s, s.camera, s.settings, req);
    const double f_tiles = within1(cpu, tiles.film, worst);
    EXPECT_GE(f_tiles, 0.999) << "seed " << seed << ": GPU tiles against the CPU, largest difference " << worst;
    EXPECT_EQ(tiles.counts.primary, rc.counts.primary);

    // Brute force on the GPU against the CPU's BVH.
    gpurt::cuda::DeviceScene db(make_view(brute));
    Film bf;
    RayCounts bc{};
    renderer.render(db.view(), brute.camera, brute.settings, bf, bc);
    const double f_brute = within1(cpu, bf, worst);
    EXPECT_GE(f_brute, 0.999) << "seed " << seed << ": GPU brute force against the CPU BVH, largest " << worst;
}

}  // namespace

TEST(GpuFeatures12, RandomScenesMatchTheCpu) {
    GPURT_REQUIRE_GPU();
    for (std::uint64_t seed = 0; seed < 8; ++seed) check_seed(seed, false);
}

TEST(GpuFeatures12, RandomMeshScenesMatchTheCpu) {
    GPURT_REQUIRE_GPU();
    for (std::uint64_t seed = 1000; seed < 1008; ++seed) check_seed(seed, true);
}

// OBJ/MTL materials and emissive faces (triangle lights, emission) on the GPU (docs/rendering.md).
TEST(GpuFeatures12, RandomEmitterScenesMatchTheCpu) {
    GPURT_REQUIRE_GPU();
    for (std::uint64_t seed = 2000; seed < 2008; ++seed) check_seed(seed, true, true);
}

}  // namespace gpurt_test
