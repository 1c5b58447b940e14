// Scene format 1.3 on the GPU (issue 15): random scenes with every primitive kind and nested
// CSG objects (tests/support/random_scene_13.hpp) rendered on the CPU and on the GPU — one
// frame through the BVH, and brute force — with at least 99.9 % of the pixels within 1/255 and
// the same primary ray count; and the dice scene (scenes/dice.txt) likewise. The CPU twin is
// tests/unit/test_random_13.cpp (BVH against brute force on the same scenes).
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cpu/render.hpp"
#include "gpurt/cuda/device_scene.hpp"
#include "gpurt/cuda/render.cuh"
#include "gpurt/io/scene_file.hpp"

#include "gpu_harness.cuh"
#include "random_scene_13.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace gpurt;

namespace {

double within1(const Film& a, const Film& b, int& max_diff) {
    max_diff = 0;
    if (a.rgb.size() != b.rgb.size() || a.rgb.empty()) return 0.0;
    const std::size_t n = a.rgb.size() / 3;
    std::size_t ok = 0;
    for (std::size_t i = 0; i < n; ++i) {
        int m = 0;
        for (int c = 0; c < 3; ++c)
            m = std::max(m, std::abs(int(to_byte(a.rgb[3 * i + c])) - int(to_byte(b.rgb[3 * i + c]))));
        ok += m <= 1;
        max_diff = std::max(max_diff, m);
    }
    return double(ok) / double(n);
}

void check_scene(Scene s, const std::string& what) {
    const Scene brute = s;
    build_scene_bvh(s);
    Film cpu;
    const CpuRenderResult rc = render_cpu(make_view(s), s.camera, s.settings, cpu);
    cuda::DeviceScene d(make_view(s));
    cuda::FrameRenderer renderer;
    Film frame;
    RayCounts gc{};
    renderer.render(d.view(), s.camera, s.settings, frame, gc);
    int worst = 0;
    const double f = within1(cpu, frame, worst);
    std::printf("IMAGE %-16s frame  within1/255 %.4f %%  max %d  rays cpu %llu gpu %llu\n", what.c_str(), 100.0 * f,
                worst, static_cast<unsigned long long>(rc.counts.total()), static_cast<unsigned long long>(gc.total()));
    EXPECT_GE(f, 0.999) << what << ": GPU frame against the CPU, largest difference " << worst;
    EXPECT_EQ(gc.primary, rc.counts.primary);
    EXPECT_NEAR(double(gc.total()), double(rc.counts.total()), 1e-3 * double(rc.counts.total()) + 8);

    cuda::DeviceScene db(make_view(brute));
    Film bf;
    RayCounts bc{};
    renderer.render(db.view(), brute.camera, brute.settings, bf, bc);
    EXPECT_GE(within1(cpu, bf, worst), 0.999) << what << ": GPU brute force against the CPU BVH, largest " << worst;
}

}  // namespace

TEST(GpuPrimitives, RandomScenesMatchTheCpu) {
    GPURT_REQUIRE_GPU();
    for (std::uint64_t seed = 0; seed < 12; ++seed) {
        random13::Options opt;
        opt.width = 160;
        opt.height = 120;
        check_scene(parse_scene_text(random13::random_scene_13(seed, opt), "random13.txt"),
                    "random13-" + std::to_string(seed));
    }
}

TEST(GpuPrimitives, SceneFilesMatchTheCpu) {
    GPURT_REQUIRE_GPU();
    for (const char* name : {"dice", "primitives", "csg"})
        check_scene(read_scene_file(std::string(GPURT_SOURCE_DIR) + "/scenes/" + name + ".txt"), name);
}
