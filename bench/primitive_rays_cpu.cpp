// primitive_rays_cpu: issue 15's performance comparison on the CPU (bench/primitives_workload.hpp):
// N mixed primitives against the same scene tessellated to triangles, both through their BVH;
// prints the cost per ray of each and their ratio, and how often the two find a hit on the
// same ray (the tessellation's silhouettes differ slightly).
//
//   primitive_rays_cpu [--count 100000] [--segments 16] [--rays 1000000] [--threads N] [--kinds box,torus,...]
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/intersect.hpp"

#include "bench_util.hpp"
#include "primitives_workload.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

using namespace gpurt;
using namespace gpurt::bench;

int main(int argc, char** argv) {
    std::size_t count = 100000, nrays = 1000000;
    int segments = 16, threads = hardware_threads();
    std::vector<std::uint32_t> kinds;
    bool kinds_given = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const char* v = i + 1 < argc ? argv[i + 1] : "0";
        if (a == "--count") count = std::strtoull(v, nullptr, 10), ++i;
        else if (a == "--segments") segments = std::atoi(v), ++i;
        else if (a == "--rays") nrays = std::strtoull(v, nullptr, 10), ++i;
        else if (a == "--threads") threads = std::atoi(v), ++i;
        else if (a == "--kinds") kinds = parse_primitive_kinds(v), kinds_given = true, ++i;
        else {
            std::fprintf(stderr,
                         "usage: primitive_rays_cpu [--count N] [--segments N] [--rays N] [--threads N] [--kinds "
                         "box,torus,...]\n");
            return 2;
        }
    }
    if (kinds_given && kinds.empty()) {
        std::fprintf(stderr, "--kinds: a comma-separated list of box, cylinder, cone, disc, torus\n");
        return 2;
    }
    Scene analytic = primitives_scene(count, 15, kinds);
    Scene tess = tessellated_scene(analytic, segments);
    BvhBuildOptions opt;
    opt.threads = threads;
    build_scene_bvh(analytic, opt);
    build_scene_bvh(tess, opt);
    const std::vector<Ray> rays = primitives_rays(analytic, nrays);
    const SceneView va = make_view(analytic), vt = make_view(tess);
    std::vector<Hit> ha(rays.size()), ht(rays.size());
    const auto run = [&](const SceneView& v, std::vector<Hit>& out) {
        const double t0 = now_ms();
        parallel_chunks(rays.size(), threads, 4096, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) out[i] = closest_hit(v, rays[i]);
        });
        return now_ms() - t0;
    };
    run(va, ha);  // warm-up
    const double ms_a = run(va, ha), ms_t = run(vt, ht);
    std::size_t both = 0, either = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        both += ha[i].found() && ht[i].found();
        either += ha[i].found() || ht[i].found();
    }
    std::printf("primitives %zu (%zu BVH nodes)  tessellated %zu triangles at %d segments (%zu BVH nodes)\n", count,
                analytic.bvh.nodes.size(), tess.triangles.size(), segments, tess.bvh.nodes.size());
    std::printf(
        "CPU %d threads, %zu rays: primitives %.1f ns/ray, triangles %.1f ns/ray, ratio %.3f; hits agree on "
        "%.2f %% of the rays either hits\n",
        threads, rays.size(), 1e6 * ms_a / rays.size(), 1e6 * ms_t / rays.size(), ms_a / ms_t,
        either ? 100.0 * both / either : 100.0);
    return 0;
}
