// Issue 6 on one GPU: a frame assembled from tiles (cuda/tile_render.cuh) handed out by the
// scheduler (cpu/tile_scheduler.hpp) over the listed devices — {0}, {0, 0}, {0, 0, 0}, odd
// tile sizes, with and without a BVH — is byte-identical to the whole-frame kernel's image,
// with the same ray counts. Listing device 0 several times runs the multi-device path (one
// host thread per worker, one scene per distinct device) on a single card. Skips without a GPU.
#include "gpu_harness.cuh"

#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cuda/render.cuh"
#include "gpurt/cuda/tile_render.cuh"
#include "gpurt/io/scene_file.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

// In a namespace of its own, its CUDA names spelled gpurt::cuda: with `using namespace gpurt`
// visible at global scope, CUB's `cuda::std` (cuda/bvh_build.cuh, through tile_render.cuh)
// would be ambiguous in nvcc's generated stubs.
namespace gpurt_test {

namespace {

using namespace gpurt;

Scene small_scene(const std::string& name, int w, int h, bool bvh) {
    Scene s = read_scene_file(gputest::source_dir() + "/scenes/" + name);
    s.camera.zoom *= static_cast<float>(w) / static_cast<float>(s.camera.width);
    s.camera.width = w;
    s.camera.height = h;
    if (bvh) build_scene_bvh(s);
    return s;
}

void expect_same_counts(const RayCounts& a, const RayCounts& b, const std::string& what) {
    EXPECT_EQ(a.primary, b.primary) << what;
    EXPECT_EQ(a.shadow, b.shadow) << what;
    EXPECT_EQ(a.reflection, b.reflection) << what;
    EXPECT_EQ(a.refraction, b.refraction) << what;
}

/// Values (floats of the film) that differ, -1 for films of different sizes.
int differing_values(const Film& a, const Film& b) {
    if (a.rgb.size() != b.rgb.size()) return -1;
    int n = 0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) n += a.rgb[i] != b.rgb[i];
    return n;
}

}  // namespace

TEST(GpuMultiDevice, TiledFrameOnListedDevicesEqualsTheWholeFrame) {
    GPURT_REQUIRE_GPU();
    struct Case {
        const char* scene;
        bool bvh;
        std::vector<int> devices;
        int tile_w, tile_h;
    };
    const Case cases[] = {
        {"whitted.txt", false, {0}, gpurt::cuda::k_device_tile_w, gpurt::cuda::k_device_tile_h},
        {"whitted.txt", false, {0, 0}, 37, 23},  // tiles not a multiple of the 8 x 4 warp tile
        {"whitted.txt", true, {0, 0, 0}, 64, 64},
        {"many.txt", true, {0, 0}, 100, 30},
        {"many.txt", false, {0}, 1000, 1000},  // one tile larger than the frame
    };
    for (const Case& c : cases) {
        const Scene s = small_scene(c.scene, 403, 219, c.bvh);
        Film whole;
        RayCounts whole_counts{};
        {
            gpurt::cuda::DeviceScene d_scene(make_view(s));
            gpurt::cuda::FrameRenderer renderer;
            renderer.render(d_scene.view(), s.camera, s.settings, whole, whole_counts);
        }
        std::string what = std::string(c.scene) + (c.bvh ? " bvh" : " brute force") + ", devices";
        for (int d : c.devices) what += " " + std::to_string(d);
        what += ", tile " + std::to_string(c.tile_w) + "x" + std::to_string(c.tile_h);
        Film tiled;
        const gpurt::cuda::MultiDeviceResult r =
            gpurt::cuda::render_frame_devices(make_view(s), s.camera, s.settings, c.devices, tiled, c.tile_w, c.tile_h);
        ASSERT_EQ(tiled.width, 403) << what;
        ASSERT_EQ(tiled.height, 219) << what;
        EXPECT_EQ(differing_values(tiled, whole), 0) << what;
        expect_same_counts(r.counts, whole_counts, what);
        EXPECT_EQ(whole_counts.primary, 403u * 219u) << what;
        const TileGrid grid(403, 219, c.tile_w, c.tile_h);
        int sum = 0;
        for (int n : r.tiles_per_worker) sum += n;
        EXPECT_EQ(sum, grid.count()) << what;
        EXPECT_EQ(r.tiles_per_worker.size(), 2 * c.devices.size()) << what;
        EXPECT_FALSE(r.cancelled) << what;
        std::printf("MULTI %-40s %d tiles over %zu workers: identical %s\n", what.c_str(), grid.count(),
                    r.tiles_per_worker.size(), differing_values(tiled, whole) == 0 ? "yes" : "NO");
    }
}

TEST(GpuMultiDevice, SeveralSamplesOnTilesEqualTheWholeFrame) {
    GPURT_REQUIRE_GPU();
    // Tiles that share a device's frame buffer, one launch for all samples over each
    // rectangle, the mean resolved per rectangle: the whole-frame film, value for value.
    for (int samples : {4, 9}) {
        Scene s = small_scene("many.txt", 301, 173, true);
        s.settings.samples = samples;
        s.settings.jitter = samples == 9;
        s.settings.seed = 7u;
        Film whole, tiled;
        RayCounts whole_counts{};
        {
            gpurt::cuda::DeviceScene d_scene(make_view(s));
            gpurt::cuda::FrameRenderer renderer;
            renderer.render(d_scene.view(), s.camera, s.settings, whole, whole_counts);
        }
        const gpurt::cuda::MultiDeviceResult r =
            gpurt::cuda::render_frame_devices(make_view(s), s.camera, s.settings, {0, 0}, tiled, 64, 48);
        EXPECT_EQ(differing_values(tiled, whole), 0) << samples << " samples";
        expect_same_counts(r.counts, whole_counts, std::to_string(samples) + " samples");
        EXPECT_EQ(whole_counts.primary, 301u * 173u * static_cast<unsigned>(samples));
    }
}

TEST(GpuMultiDevice, EveryVisibleDeviceAtOnce) {
    GPURT_REQUIRE_GPU();
    int n = 0;
    ASSERT_EQ(cudaGetDeviceCount(&n), cudaSuccess);
    std::vector<int> all;
    for (int d = 0; d < n; ++d) all.push_back(d);
    const Scene s = small_scene("many.txt", 640, 360, true);
    Film whole, tiled;
    RayCounts whole_counts{};
    {
        gpurt::cuda::DeviceScene d_scene(make_view(s));
        gpurt::cuda::FrameRenderer renderer;
        renderer.render(d_scene.view(), s.camera, s.settings, whole, whole_counts);
    }
    const gpurt::cuda::MultiDeviceResult r =
        gpurt::cuda::render_frame_devices(make_view(s), s.camera, s.settings, all, tiled, 128, 64);
    EXPECT_EQ(differing_values(tiled, whole), 0) << n << " devices";
    expect_same_counts(r.counts, whole_counts, "all devices");
    std::printf("MULTI all %d visible device(s): tiles per worker", n);
    for (int t : r.tiles_per_worker) std::printf(" %d", t);
    std::printf("\n");
}

TEST(GpuMultiDevice, NoSuchDeviceIsACudaError) {
    GPURT_REQUIRE_GPU();
    int n = 0;
    ASSERT_EQ(cudaGetDeviceCount(&n), cudaSuccess);
    const Scene s = small_scene("whitted.txt", 64, 48, false);
    Film out;
    EXPECT_THROW(gpurt::cuda::render_frame_devices(make_view(s), s.camera, s.settings, {0, n}, out), CudaError);
    cudaSetDevice(0);
    cudaGetLastError();
}

TEST(GpuMultiDevice, RectOutsideTheFrameIsRefused) {
    GPURT_REQUIRE_GPU();
    const Scene s = small_scene("whitted.txt", 64, 48, false);
    gpurt::cuda::DeviceScene d_scene(make_view(s));
    gpurt::cuda::DeviceBuffer<float> frame(64 * 48 * 3);
    gpurt::cuda::DeviceBuffer<unsigned long long> counts(gpurt::cuda::k_device_counter_count);
    gpurt::cuda::FrameOut out;
    out.rgbf = frame.data();
    out.pitch = 64;
    EXPECT_THROW(gpurt::cuda::launch_render_rect(d_scene.view(), s.camera, s.settings, TileRect{0, 0, 65, 48}, out,
                                                 counts.data()),
                 UsageError);
    EXPECT_THROW(
        gpurt::cuda::launch_render_rect(d_scene.view(), s.camera, s.settings, TileRect{5, 5, 5, 9}, out, counts.data()),
        UsageError);
}

}  // namespace gpurt_test
