// bvh_build: BVH build time of a mesh against the thread count (issue 4's build target),
// median of 5 builds each, with the tree's size and SAH cost.
//   bvh_build MESH.obj [THREADS...]   (default: 1 2 4 8 16 and all cores)
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/io/obj.hpp"

#include "bench_util.hpp"

#include <cstdio>
#include <cstdlib>

using namespace gpurt;
using namespace gpurt::bench;

int main(int argc, char** argv) try {
    if (argc < 2) {
        std::fprintf(stderr, "usage: bvh_build MESH.obj [THREADS...]\n");
        return 2;
    }
    const std::vector<Triangle> tris = load_obj(argv[1]);
    SceneView view{};
    view.triangles = tris.data();
    view.triangle_count = static_cast<std::uint32_t>(tris.size());
    std::vector<int> counts;
    for (int i = 2; i < argc; ++i) counts.push_back(std::atoi(argv[i]));
    if (counts.empty()) counts = {1, 2, 4, 8, 16, hardware_threads()};
    std::printf("bvh_build %s: %zu triangles, %d hardware threads\n", argv[1], tris.size(), hardware_threads());
    std::printf("%8s %10s %10s %8s %12s   %s\n", "threads", "median_ms", "min_ms", "nodes", "sah_cost",
                "last build: refs / root split / rest of tree / leaf order ms");
    for (int t : counts) {
        std::vector<double> ms;
        Bvh bvh;
        BvhBuildTimes times;
        for (int k = 0; k < 5; ++k) {
            BvhBuildOptions opt;
            opt.threads = t;
            opt.times = &times;
            const double t0 = now_ms();
            bvh = build_bvh(view, opt);
            ms.push_back(now_ms() - t0);
        }
        // SAH cost of the tree: Σ inner area / root area + Σ leaf area · count / root area.
        const BvhNode& root = bvh.nodes[0];
        Aabb rb{min_v(root.lo0, root.lo1), max_v(root.hi0, root.hi1)};
        double cost = 1.0;
        for (const BvhNode& n : bvh.nodes) {
            const Aabb a{n.lo0, n.hi0}, b{n.lo1, n.hi1};
            cost += (n.count0 ? n.count0 : 1.0) * a.half_area() / rb.half_area();
            cost += (n.count1 ? n.count1 : 1.0) * b.half_area() / rb.half_area();
        }
        std::printf("%8d %10.1f %10.1f %8zu %12.2f   %.1f / %.1f / %.1f / %.1f\n", t, median(ms),
                    *std::min_element(ms.begin(), ms.end()), bvh.nodes.size(), cost, times.refs_ms, times.root_ms,
                    times.tree_ms, times.finish_ms);
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bvh_build: %s\n", e.what());
    return 1;
}
