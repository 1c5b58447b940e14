// The "mpi" backend of render/renderer.hpp over SoloRanks (render/ranks.hpp), the job of one
// process: the same film as the CPU backend, one entry of tiles per rank, and its errors as
// the CPU's. The backend over real MPI ranks is tests/mpi/.
#include "gpurt/render/ranks.hpp"

#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/render/renderer.hpp"

#include "random_scene.hpp"

#include <gtest/gtest.h>

using namespace gpurt;

TEST(Ranks, MpiBackendOverOneRankIsTheCpuFilm) {
    Scene s = test::random_scene(22, test::RandomSceneOptions{8, 8, 70, 40, 1, 4});
    build_scene_bvh(s);
    SoloRanks solo;
    RenderRequest req;
    req.backend = "mpi";
    req.ranks = &solo;
    req.threads = 2;
    int calls = 0;
    req.progress = [&calls](int, int) { return ++calls > 0; };
    const RenderOutput out = render(s, s.camera, s.settings, req);
    const RenderOutput ref = render(s, s.camera, s.settings, RenderRequest{});
    EXPECT_EQ(out.film.rgb, ref.film.rgb);
    EXPECT_FALSE(out.cancelled);
    EXPECT_EQ(out.counts.total(), ref.counts.total());
    ASSERT_EQ(out.tiles_per_worker.size(), 1u);
    EXPECT_EQ(out.tiles_per_worker[0], TileGrid(70, 40, k_cpu_tile, k_cpu_tile).count());
    EXPECT_EQ(calls, out.tiles_per_worker[0]);
    EXPECT_EQ(out.description, "mpi, 1 rank, tiles 32x32 per rank 6; rank 0: cpu, 2 threads");

    req.cancel = [] { return true; };
    EXPECT_TRUE(render(s, s.camera, s.settings, req).cancelled);
}

TEST(Ranks, MpiBackendErrors) {
    Scene s = test::random_scene(23, test::RandomSceneOptions{8, 8, 16, 16, 1, 4});
    RenderRequest req;
    req.backend = "mpi";
    EXPECT_THROW(render(s, s.camera, s.settings, req), UsageError);  // no ranks
    SoloRanks solo;
    req.ranks = &solo;
    req.rank_backend = "tpu";
    EXPECT_THROW(render(s, s.camera, s.settings, req), UsageError);
    req.rank_backend = "cpu";
    RenderSettings odd = s.settings;
    odd.samples = 3;
    EXPECT_THROW(render(s, s.camera, odd, req), UsageError);
    if (!gpu_backend()) {
        req.rank_backend = "gpu";
        EXPECT_THROW(render(s, s.camera, s.settings, req), CudaError);
    }
    EXPECT_EQ(solo.agree(nullptr, 7), 7);
}
