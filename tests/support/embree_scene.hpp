#pragma once
/// \file embree_scene.hpp
/// gpurt's primitives in Embree 3 (test and bench code only: Embree never enters the
/// library): gpurt's triangles as one Embree triangle geometry, gpurt's rays as RTCRay, and
/// a scene owner whose queries answer in gpurt's numbering. Used by the Embree oracle tests
/// (tests/oracle) and bench/embree_peer.cpp; each caller picks its own device (thread
/// count), scene flags and build quality, and may attach geometries of its own (the
/// oracle's spheres) with EmbreeScene::attach.
#include "gpurt/ray.hpp"
#include "gpurt/triangle.hpp"

#include <embree3/rtcore.h>

#include <cstdint>
#include <cstdio>
#include <optional>
#include <utility>
#include <vector>

namespace gpurt::test {

/// rtcNewDevice(config), reporting Embree's error on stderr when it fails (then null).
inline RTCDevice new_embree_device(const char* config) {
    RTCDevice d = rtcNewDevice(config);
    if (!d) std::fprintf(stderr, "rtcNewDevice failed: %d\n", int(rtcGetDeviceError(nullptr)));
    return d;
}

/// The ray as Embree takes it: same origin, direction and [t_min, t_max], every mask bit,
/// time and flags 0.
inline RTCRay to_rtc_ray(const Ray& r) {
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

/// A new, uncommitted Embree triangle geometry holding `tris`: three vertices of its own per
/// triangle (no sharing), primitive i = tris[i].
inline RTCGeometry new_triangle_geometry(RTCDevice dev, const std::vector<Triangle>& tris) {
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    const std::size_t n = tris.size();
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 p[3] = {tris[i].a, tris[i].b, tris[i].c};
        for (int k = 0; k < 3; ++k) {
            v[9 * i + 3 * k + 0] = p[k].x;
            v[9 * i + 3 * k + 1] = p[k].y;
            v[9 * i + 3 * k + 2] = p[k].z;
            idx[3 * i + k] = static_cast<unsigned>(3 * i + k);
        }
    }
    return g;
}

/// Owns one RTCScene (released with it; movable, not copyable). Geometries are attached in
/// order and numbered like gpurt's primitives: the first geometry's primitives are 0 .. n0-1,
/// the next one's follow, and so on (gpurt: spheres, then triangles). Attach, commit(), then
/// query; the queries may run on several threads at once.
class EmbreeScene {
public:
    EmbreeScene(RTCDevice dev, RTCSceneFlags flags, RTCBuildQuality quality) : device_(dev), scene_(rtcNewScene(dev)) {
        rtcSetSceneFlags(scene_, flags);
        rtcSetSceneBuildQuality(scene_, quality);
    }
    ~EmbreeScene() {
        if (scene_) rtcReleaseScene(scene_);
    }
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;
    EmbreeScene(EmbreeScene&& o) noexcept
        : device_(o.device_),
          scene_(std::exchange(o.scene_, nullptr)),
          first_prim_(std::move(o.first_prim_)),
          prim_count_(o.prim_count_) {}
    EmbreeScene& operator=(EmbreeScene&& o) noexcept {
        if (this != &o) {
            if (scene_) rtcReleaseScene(scene_);
            device_ = o.device_;
            scene_ = std::exchange(o.scene_, nullptr);
            first_prim_ = std::move(o.first_prim_);
            prim_count_ = o.prim_count_;
        }
        return *this;
    }

    RTCDevice device() const { return device_; }
    RTCScene get() const { return scene_; }

    /// Commits `g` (a geometry of `primitives` primitives, buffers filled), attaches it and
    /// releases this reference to it; returns its geometry ID. Its primitives follow those
    /// attached before.
    unsigned attach(RTCGeometry g, std::uint32_t primitives) {
        rtcCommitGeometry(g);
        const unsigned id = rtcAttachGeometry(scene_, g);
        rtcReleaseGeometry(g);
        if (first_prim_.size() <= id) first_prim_.resize(id + 1, 0);
        first_prim_[id] = prim_count_;
        prim_count_ += primitives;
        return id;
    }

    /// Attaches `tris` as one triangle geometry (new_triangle_geometry), with its own build
    /// quality when given (else Embree's default).
    unsigned attach_triangles(const std::vector<Triangle>& tris,
                              std::optional<RTCBuildQuality> geometry_quality = std::nullopt) {
        RTCGeometry g = new_triangle_geometry(device_, tris);
        if (geometry_quality) rtcSetGeometryBuildQuality(g, *geometry_quality);
        return attach(g, static_cast<std::uint32_t>(tris.size()));
    }

    /// Builds the acceleration structure: after the last attach, before the first query.
    void commit() { rtcCommitScene(scene_); }

    /// Nearest hit, in the numbering above; no_hit(r.t_max) for a miss. `ctx` is an
    /// initialised context (one per thread may serve many rays).
    Hit closest(const Ray& r, RTCIntersectContext& ctx) const {
        RTCRayHit rh{};
        rh.ray = to_rtc_ray(r);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene_, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return no_hit(r.t_max);
        return Hit{rh.ray.tfar, first_prim_[rh.hit.geomID] + rh.hit.primID};
    }
    Hit closest(const Ray& r) const {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        return closest(r, ctx);
    }

    /// Whether anything lies on the ray within [t_min, t_max] (rtcOccluded1).
    bool occluded(const Ray& r, RTCIntersectContext& ctx) const {
        RTCRay e = to_rtc_ray(r);
        rtcOccluded1(scene_, &ctx, &e);
        return e.tfar < 0.0f;  // Embree sets tfar to -inf on a hit
    }
    bool occluded(const Ray& r) const {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        return occluded(r, ctx);
    }

private:
    RTCDevice device_;
    RTCScene scene_;
    std::vector<std::uint32_t> first_prim_;  ///< by geometry ID: its first primitive's number
    std::uint32_t prim_count_ = 0;
};

}  // namespace gpurt::test
