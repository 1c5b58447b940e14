// The GPU BVH builder (cuda/bvh_build.cuh, issue 16): the tree it makes on the device is the
// host reference's (cpu/ploc_builder.hpp) node for node, and traced on the device it finds
// the hits of the host's binned-SAH tree. The compressed wide BVH (cwbvh.hpp) traced on the
// device finds the hits of its host traversal.
#include "gpu_harness.cuh"

#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cpu/cwbvh_builder.hpp"
#include "gpurt/cpu/ploc_builder.hpp"
#include "gpurt/cuda/bvh_build.cuh"
#include "gpurt/cuda/device_scene.hpp"
#include "gpurt/cuda/trace_rays.cuh"
#include "gpurt/io/obj.hpp"
#include "random_prims.hpp"

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace {

using gpurt::Sphere;
using gpurt::Triangle;
using gpurt::Vec3;

using gpurt::testing::Prims;
using gpurt::testing::random_prims;
using gpurt::testing::random_rays;

/// The device tree against the host reference, array for array and byte for byte.
void expect_same_tree_with(const Prims& p, const gpurt::PlocOptions& opt,
                           std::uint32_t tail = gpurt::cuda::DeviceBvhBuilder::k_default_tail_clusters,
                           bool cooperative = true, int cooperative_blocks = 0) {
    const gpurt::Bvh want = gpurt::build_bvh_ploc(p.view(), opt);
    gpurt::cuda::DeviceScene ds(p.view());
    gpurt::cuda::DeviceBvhBuilder builder(opt);
    builder.set_tail_clusters(tail);
    builder.set_cooperative(cooperative);
    builder.set_cooperative_blocks(cooperative_blocks);
    gpurt::cuda::GpuBvhBuildTimes times;
    const gpurt::Bvh got = builder.build(ds.view(), &times).download();
    SCOPED_TRACE(std::string(cooperative ? "one cooperative launch" : "a launch a round") + ", tail " +
                 std::to_string(tail) + ", " + std::to_string(times.rounds) + " rounds, " +
                 std::to_string(times.tail_rounds) + " in the tail");
    ASSERT_EQ(got.nodes.size(), want.nodes.size());
    ASSERT_EQ(got.prim_order.size(), want.prim_order.size());
    EXPECT_EQ(got.depth, want.depth);
    for (std::size_t k = 0; k < want.nodes.size(); ++k)
        ASSERT_EQ(std::memcmp(&got.nodes[k], &want.nodes[k], sizeof(gpurt::BvhNode)), 0) << "node " << k;
    for (std::size_t s = 0; s < want.prim_order.size(); ++s) {
        ASSERT_EQ(got.prim_order[s], want.prim_order[s]) << "leaf slot " << s;
        ASSERT_EQ(std::memcmp(&got.leaf_prims[s], &want.leaf_prims[s], sizeof(gpurt::LeafPrim)), 0) << "slot " << s;
    }
}

void expect_same_tree(const Prims& p, int radius, int max_leaf = 8,
                      std::uint32_t tail = gpurt::cuda::DeviceBvhBuilder::k_default_tail_clusters,
                      bool cooperative = true, int cooperative_blocks = 0) {
    gpurt::PlocOptions opt;
    opt.radius = radius;
    opt.max_leaf_size = max_leaf;
    expect_same_tree_with(p, opt, tail, cooperative, cooperative_blocks);
}

gpurt::PlocOptions with_treelets(int passes, int leaves = 7, int min_prims = 8, int max_leaf = 8) {
    gpurt::PlocOptions opt;
    opt.treelet_passes = passes;
    opt.treelet_leaves = leaves;
    opt.treelet_min_prims = min_prims;
    opt.max_leaf_size = max_leaf;
    return opt;
}

}  // namespace

TEST(GpuBvhBuild, SameTreeAsTheHostReference) {
    GPURT_REQUIRE_GPU();
    expect_same_tree(random_prims(400, 3600, 21), gpurt::k_ploc_radius);
    expect_same_tree(random_prims(0, 20000, 22), 4, 1);
    expect_same_tree(random_prims(3000, 0, 23), 32, 4);
    expect_same_tree(random_prims(100, 900, 24), 16, 64);
}

// The rounds across the GPU (in one cooperative launch, or a launch each with the host reading
// their counts behind them) and those of the one-block tail kernel make the same tree wherever
// the tail starts: never, at once, or in between.
TEST(GpuBvhBuild, SameTreeWhereverTheTailStarts) {
    GPURT_REQUIRE_GPU();
    const Prims p = random_prims(400, 20000, 25);
    for (const bool cooperative : {true, false}) {
        for (std::uint32_t tail : {0u, 1u, 2u, 64u, 1000u, 4096u, 1u << 30})
            expect_same_tree(p, gpurt::k_ploc_radius, 8, tail, cooperative);
        expect_same_tree(random_prims(0, 2, 26), gpurt::k_ploc_radius, 8, 0u, cooperative);
        expect_same_tree(random_prims(300, 200000, 27), 7, 8, 0u, cooperative);  // 783 tiles
    }
    // Few blocks for many tiles: each block walks many tiles of a round, waiting on the others'.
    const Prims big = random_prims(300, 200000, 27);
    for (const int blocks : {1, 3, 8}) expect_same_tree(big, gpurt::k_ploc_radius, 8, 4096u, true, blocks);
}

// The treelet passes (ploc_treelet.hpp): bottom-up on the device, a warp a treelet, the tree of
// the host's loop node for node, on small and large scenes, every treelet size, the per-launch
// rounds, and copies of one triangle (splits of equal cost: the tie-breaks).
TEST(GpuBvhBuild, SameTreeWithTreelets) {
    GPURT_REQUIRE_GPU();
    const Prims small = random_prims(400, 3600, 21);
    expect_same_tree_with(small, with_treelets(1));
    expect_same_tree_with(small, with_treelets(3, 7, 2));
    expect_same_tree_with(small, with_treelets(1, 3, 2, 1));
    expect_same_tree_with(small, with_treelets(2, 5, 16, 4));
    expect_same_tree_with(small, with_treelets(1), 0u, false);
    expect_same_tree_with(random_prims(300, 200000, 27), with_treelets(2));
    expect_same_tree_with(random_prims(0, 6, 28), with_treelets(2, 7, 2));
    Prims same = random_prims(0, 1, 3);
    same.triangles.resize(3000, same.triangles[0]);
    expect_same_tree_with(same, with_treelets(1, 7, 2));
    same.triangles.resize(777);
    expect_same_tree_with(same, with_treelets(2, 7, 2, 3));  // copies whose treelets are rewritten
    for (std::uint32_t k = 2; k <= 8; ++k) expect_same_tree_with(random_prims(0, k, 40 + k), with_treelets(1, 7, 2));
    // The pass's order of arrival varies from build to build; the tree must not.
    const Prims big = random_prims(300, 200000, 27);
    for (int run = 0; run < 3; ++run) expect_same_tree_with(big, with_treelets(1));
}

TEST(GpuBvhBuild, SameTreeOfTheBunny) {
    GPURT_REQUIRE_GPU();
    Prims p;
    p.triangles = gpurt::load_obj(gpurt::gputest::source_dir() + "/scenes/meshes/stanford-bunny.obj");
    ASSERT_GT(p.triangles.size(), 60000u);
    expect_same_tree(p, gpurt::k_ploc_radius);
    expect_same_tree(p, gpurt::k_ploc_radius, 1);
    expect_same_tree_with(p, with_treelets(1));
    expect_same_tree_with(p, with_treelets(3, 7, 8, 1));
}

TEST(GpuBvhBuild, OneTwoIdenticalAndNoPrimitives) {
    GPURT_REQUIRE_GPU();
    expect_same_tree(random_prims(1, 0, 1), 16);
    expect_same_tree(random_prims(0, 2, 2), 16);
    Prims same = random_prims(0, 1, 3);
    same.triangles.resize(5000, same.triangles[0]);
    expect_same_tree(same, 16);
    expect_same_tree(same, 16, 1);
    Prims none;
    gpurt::cuda::DeviceScene ds(none.view());
    EXPECT_EQ(gpurt::cuda::DeviceBvhBuilder().build(ds.view()).view().node_count, 0u);
}

TEST(GpuBvhBuild, RefusesShapes) {
    GPURT_REQUIRE_GPU();
    const Prims p = random_prims(0, 10, 4);
    gpurt::cuda::DeviceScene ds(p.view());
    gpurt::SceneView v = ds.view();
    v.top_shape_count = 1;
    EXPECT_THROW(gpurt::cuda::DeviceBvhBuilder().build(v), gpurt::UsageError);
}

TEST(GpuBvhBuild, TracedOnTheDeviceItFindsTheHitsOfTheHostTree) {
    GPURT_REQUIRE_GPU();
    Prims p = random_prims(500, 30000, 31);
    gpurt::Scene host;  // the host's binned-SAH tree over the same primitives
    host.spheres = p.spheres;
    host.triangles = p.triangles;
    host.materials = p.materials;
    gpurt::build_scene_bvh(host);
    const gpurt::SceneView hv = gpurt::make_view(host);
    gpurt::cuda::DeviceScene ds(p.view());  // no BVH uploaded: the device builds it
    ds.adopt_bvh(gpurt::cuda::DeviceBvhBuilder().build(ds.view()));
    ASSERT_GT(ds.view().bvh.node_count, 1000u);  // collapsed: fewer nodes than primitives - 1
    ASSERT_LT(ds.view().bvh.node_count, p.spheres.size() + p.triangles.size() - 1);
    const std::vector<gpurt::Ray> rays = random_rays(50000, 7);
    gpurt::cuda::DeviceBuffer<gpurt::Ray> d_rays;
    d_rays.upload(rays.data(), rays.size());
    gpurt::cuda::DeviceBuffer<gpurt::Hit> d_hits(rays.size());
    gpurt::cuda::DeviceBuffer<std::uint8_t> d_occ(rays.size());
    const auto n = static_cast<std::uint32_t>(rays.size());
    gpurt::cuda::launch_closest_hit(ds.view(), d_rays.data(), d_hits.data(), n);
    gpurt::cuda::launch_occluded(ds.view(), d_rays.data(), d_occ.data(), n);
    GPURT_CUDA_CHECK(cudaDeviceSynchronize());
    std::vector<gpurt::Hit> hits(rays.size());
    std::vector<std::uint8_t> occ(rays.size());
    d_hits.download(hits.data(), hits.size());
    d_occ.download(occ.data(), occ.size());
    // Copies of a triangle tie in distance, and which copy wins depends on the visiting order
    // of each tree: hits are compared by whether and where (t), not by primitive.
    std::size_t found = 0, hit_diff = 0, t_diff = 0, occ_diff = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const gpurt::Hit h = gpurt::closest_hit(hv, rays[i]);
        found += h.found();
        hit_diff += h.found() != hits[i].found();
        t_diff += h.found() && hits[i].found() && std::fabs(h.t - hits[i].t) > 1e-5f * h.t;
        occ_diff += gpurt::occluded(hv, rays[i]) != (occ[i] != 0);
    }
    std::printf(
        "TRIANGLE gpu-built tree: %zu rays, %zu hits; against the host tree %zu differ in hit, %zu in t, %zu in "
        "occlusion\n",
        rays.size(), found, hit_diff, t_diff, occ_diff);
    EXPECT_GT(found, 10000u);
    EXPECT_EQ(hit_diff, 0u);
    // The sphere test's t on the device (fused multiply-adds) against the host's: a ray that
    // grazes a sphere amplifies the rounding (seen: 1 of 50,000 beyond 1e-5); the trees
    // themselves change no t (the wide-tree test below compares traversals exactly).
    EXPECT_LE(t_diff, rays.size() / 10000);
    EXPECT_EQ(occ_diff, 0u);
}

TEST(GpuBvhBuild, OneBuilderKeepsItsScratchAcrossScenes) {
    GPURT_REQUIRE_GPU();
    gpurt::cuda::DeviceBvhBuilder builder;  // scratch sized by the first, larger scene, then reused
    for (std::size_t tris : {9000u, 700u, 12000u, 3u}) {
        const Prims p = random_prims(tris / 10, tris, static_cast<unsigned>(tris));
        gpurt::cuda::DeviceScene ds(p.view());
        const gpurt::Bvh got = builder.build(ds.view()).download();
        const gpurt::Bvh want = gpurt::build_bvh_ploc(p.view());
        SCOPED_TRACE(tris);
        ASSERT_EQ(got.nodes.size(), want.nodes.size());
        EXPECT_EQ(std::memcmp(got.nodes.data(), want.nodes.data(), want.nodes.size() * sizeof(gpurt::BvhNode)), 0);
        EXPECT_EQ(got.prim_order, want.prim_order);
    }
}

TEST(GpuCwbvh, TracedOnTheDeviceItFindsTheHitsOfTheHostTraversal) {
    GPURT_REQUIRE_GPU();
    const Prims p = random_prims(500, 30000, 51);
    gpurt::BvhBuildOptions opt;
    opt.host_wide = false;
    const gpurt::Bvh binary = gpurt::build_bvh(p.view(), opt);
    {
        const gpurt::Bvh* tree = &binary;
        const gpurt::Cwbvh wide = gpurt::build_cwbvh(*tree);
        const gpurt::cuda::DeviceCwbvh d_wide(wide);
        const std::vector<gpurt::Ray> rays = random_rays(50000, 8);
        gpurt::cuda::DeviceBuffer<gpurt::Ray> d_rays;
        d_rays.upload(rays.data(), rays.size());
        gpurt::cuda::DeviceBuffer<gpurt::Hit> d_hits(rays.size());
        gpurt::cuda::DeviceBuffer<std::uint8_t> d_occ(rays.size());
        const auto n = static_cast<std::uint32_t>(rays.size());
        gpurt::cuda::launch_closest_hit_cwbvh(d_wide.view(), d_rays.data(), d_hits.data(), n);
        gpurt::cuda::launch_occluded_cwbvh(d_wide.view(), d_rays.data(), d_occ.data(), n);
        GPURT_CUDA_CHECK(cudaDeviceSynchronize());
        std::vector<gpurt::Hit> hits(rays.size());
        std::vector<std::uint8_t> occ(rays.size());
        d_hits.download(hits.data(), hits.size());
        d_occ.download(occ.data(), occ.size());
        std::size_t found = 0, hit_diff = 0, t_diff = 0, occ_diff = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const gpurt::Hit h = gpurt::closest_hit_cwbvh(wide.view(), rays[i]);
            found += h.found();
            hit_diff += h.found() != hits[i].found();
            t_diff += h.found() && hits[i].found() && std::fabs(h.t - hits[i].t) > 1e-5f * h.t;
            occ_diff += gpurt::occluded_cwbvh(wide.view(), rays[i]) != (occ[i] != 0);
        }
        std::printf(
            "TRIANGLE wide tree on the GPU: %zu rays, %zu hits; against the host traversal %zu differ in hit, %zu "
            "in t, %zu in occlusion\n",
            rays.size(), found, hit_diff, t_diff, occ_diff);
        EXPECT_GT(found, 10000u);
        EXPECT_EQ(hit_diff, 0u);
        EXPECT_EQ(t_diff, 0u);
        EXPECT_EQ(occ_diff, 0u);
    }
}
