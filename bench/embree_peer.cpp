// embree_peer: Embree 3 tracing the same "mesh-rays" rays as mesh_rays (PEERS.md): the
// peer a CPU user would pick. Bench-only; Embree never enters the gpurt library.
// Also reports how often Embree and gpurt's BVH agree (hit/miss, primitive, t).
//
//   embree_peer MESH.obj [--threads N] [--frames 5] [--quality high|medium] [--csv FILE]
#include "gpurt/io/obj.hpp"
#include "gpurt/io/scene.hpp"

#include "bench_util.hpp"
#include "mesh_rays_workload.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace gpurt;
using namespace gpurt::bench;

namespace {

RTCScene build_embree(RTCDevice dev, const std::vector<Triangle>& tris, RTCBuildQuality q) {
    RTCScene sc = rtcNewScene(dev);
    rtcSetSceneBuildQuality(sc, q);
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(g, q);
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * tris.size()));
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), tris.size()));
    for (std::size_t i = 0; i < tris.size(); ++i) {
        const Vec3 p[3] = {tris[i].a, tris[i].b, tris[i].c};
        for (int k = 0; k < 3; ++k) {
            v[9 * i + 3 * k + 0] = p[k].x;
            v[9 * i + 3 * k + 1] = p[k].y;
            v[9 * i + 3 * k + 2] = p[k].z;
            idx[3 * i + k] = static_cast<unsigned>(3 * i + k);
        }
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(sc, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(sc);
    return sc;
}

RTCRay to_embree(const Ray& r) {
    RTCRay e{};
    e.org_x = r.origin.x;
    e.org_y = r.origin.y;
    e.org_z = r.origin.z;
    e.dir_x = r.dir.x;
    e.dir_y = r.dir.y;
    e.dir_z = r.dir.z;
    e.tnear = r.t_min;
    e.tfar = r.t_max;
    e.mask = 0xFFFFFFFFu;
    return e;
}

}  // namespace

int main(int argc, char** argv) try {
    if (argc < 2) {
        std::fprintf(stderr,
                     "usage: embree_peer MESH.obj [--threads N] [--frames N] [--quality high|medium] [--csv FILE]\n");
        return 2;
    }
    const std::string mesh_path = argv[1];
    int threads = hardware_threads(), frames = 5;
    std::string quality = "high", csv;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
        if (a == "--threads") threads = std::atoi(next().c_str());
        else if (a == "--frames") frames = std::atoi(next().c_str());
        else if (a == "--quality") quality = next();
        else if (a == "--csv") csv = next();
        else {
            std::fprintf(stderr, "embree_peer: unknown option %s\n", a.c_str());
            return 2;
        }
    }
    Scene scene;
    scene.triangles = load_obj(mesh_path);
    scene.materials.push_back(Material{1.0f, 0.0f, 0.0f, 1.0f, 0.0f});
    BvhBuildOptions bopt;
    bopt.threads = threads;
    build_scene_bvh(scene, bopt);
    const SceneView view = make_view(scene);

    const MeshRaysSetup setup = mesh_rays_setup(scene.triangles);
    const std::vector<Ray> primary = primary_rays(setup);
    std::vector<Hit> ours(primary.size());
    parallel_chunks(primary.size(), threads, 1024, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) ours[i] = closest_hit(view, primary[i]);
    });
    std::vector<Ray> shadow, reflection;
    secondary_rays(setup, scene.triangles, primary, ours, shadow, reflection);

    const std::string config = "threads=" + std::to_string(threads);
    RTCDevice dev = rtcNewDevice(config.c_str());
    const RTCBuildQuality q = quality == "medium" ? RTC_BUILD_QUALITY_MEDIUM : RTC_BUILD_QUALITY_HIGH;
    std::vector<double> builds;
    RTCScene sc = nullptr;
    for (int i = 0; i < 3; ++i) {
        if (sc) rtcReleaseScene(sc);
        const double t0 = now_ms();
        sc = build_embree(dev, scene.triangles, q);
        builds.push_back(now_ms() - t0);
    }
    const double build_ms = median(builds);

    std::printf("embree %s on %s: %zu triangles, build %.1f ms (median of 3), %d threads, median of %d frames\n",
                quality.c_str(), mesh_path.c_str(), scene.triangles.size(), build_ms, threads, frames);
    std::printf("%-11s %10s %10s %10s %12s %12s %12s\n", "kind", "rays", "hits", "ms", "Mrays/s", "hit_differs",
                "t_differs");
    FILE* out = csv.empty() ? nullptr : std::fopen(csv.c_str(), "a");
    const std::vector<Ray>* sets[3] = {&primary, &shadow, &reflection};
    const char* names[3] = {"primary", "shadow", "reflection"};
    for (int k = 0; k < 3; ++k) {
        const std::vector<Ray>& rays = *sets[k];
        std::vector<unsigned> prim(rays.size());
        std::vector<float> tfar(rays.size());
        std::vector<double> times;
        for (int f = 0; f < frames; ++f) {
            const double t0 = now_ms();
            parallel_chunks(rays.size(), threads, 1024, [&](std::size_t b, std::size_t e) {
                RTCIntersectContext ctx;
                rtcInitIntersectContext(&ctx);
                for (std::size_t i = b; i < e; ++i) {
                    if (k == 1) {
                        RTCRay r = to_embree(rays[i]);
                        rtcOccluded1(sc, &ctx, &r);
                        prim[i] = r.tfar < 0.0f ? 1u : 0u;
                    } else {
                        RTCRayHit rh{};
                        rh.ray = to_embree(rays[i]);
                        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                        rtcIntersect1(sc, &ctx, &rh);
                        prim[i] = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? k_no_hit : rh.hit.primID;
                        tfar[i] = rh.ray.tfar;
                    }
                }
            });
            times.push_back(now_ms() - t0);
        }
        const double ms = median(times);
        // Agreement with gpurt's BVH on the CPU.
        std::size_t hits = 0, hit_differs = 0, t_differs = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
            if (k == 1) {
                const unsigned occ = occluded(view, rays[i]) ? 1u : 0u;
                hits += prim[i];
                hit_differs += occ != prim[i];
            } else {
                const Hit h = closest_hit(view, rays[i]);
                hits += prim[i] != k_no_hit;
                if (h.found() != (prim[i] != k_no_hit)) {
                    ++hit_differs;
                } else if (h.found() && h.prim != prim[i] && std::fabs(h.t - tfar[i]) > 1e-4f * std::fabs(tfar[i])) {
                    ++t_differs;  // a different triangle at a different distance
                }
            }
        }
        std::printf("%-11s %10zu %10zu %10.2f %12.1f %12zu %12zu\n", names[k], rays.size(), hits, ms,
                    rays.size() / (ms * 1e3), hit_differs, t_differs);
        if (out)
            std::fprintf(out, "embree-%s,%s,%zu,%s,%zu,%zu,%.3f,%.1f,%zu,%zu,%.1f,%d\n", quality.c_str(),
                         mesh_path.c_str(), scene.triangles.size(), names[k], rays.size(), hits, ms,
                         rays.size() / (ms * 1e3), hit_differs, t_differs, build_ms, threads);
    }
    if (out) std::fclose(out);
    rtcReleaseScene(sc);
    rtcReleaseDevice(dev);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "embree_peer: %s\n", e.what());
    return 1;
}
