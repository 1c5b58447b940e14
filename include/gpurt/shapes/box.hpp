#pragma once
/// \file shapes/box.hpp
/// Box [min, max] in its own frame (format 1.3 `<Box>`): axis-aligned unless rotated.
#include "gpurt/shape.hpp"

namespace gpurt {

struct BoxShape {
    static constexpr const char* tag = "<Box>";
    static constexpr const char* noun = "box";
    static constexpr int key_count = 2;
    static constexpr ShapeKeyDef keys[key_count] = {
        {"min", ShapeKeyKind::vec3, 0, false, 0.0f, ShapeKeyCheck::none},
        {"max", ShapeKeyKind::vec3, 1, false, 0.0f, ShapeKeyCheck::none},
    };
    /// param[0].xyz = min, param[1].xyz = max.
    static const char* make(const ShapeDesc& d, Shape& s) {
        if (!(d.v[0].x < d.v[1].x && d.v[0].y < d.v[1].y && d.v[0].z < d.v[1].z))
            return "box min must be below max in every component";
        s.param[0] = Vec4(d.v[0], 0.0f);
        s.param[1] = Vec4(d.v[1], 0.0f);
        return nullptr;
    }
    static bool closed(const Shape&) { return true; }
    static Aabb bounds(const Shape& s, const ShapeFrame& f) {
        return f.corners(Aabb{Vec3(s.param[0]), Vec3(s.param[1])});
    }
    /// Slab test; an axis the ray runs parallel to is a miss unless the origin lies inside
    /// that slab (no 0/0). A ray along an edge or through a corner meets the box once there.
    GPURT_HD static bool hit(const Shape& s, const ObjectRay& r, float t_lo, float t_hi, float& t) {
        float near = -infinity_f(), far = infinity_f();
        for (int a = 0; a < 3; ++a) {
            const float o = component(r.o, a), d = component(r.d, a);
            const float lo = a == 0 ? s.param[0].x : a == 1 ? s.param[0].y : s.param[0].z;
            const float hi = a == 0 ? s.param[1].x : a == 1 ? s.param[1].y : s.param[1].z;
            if (d == 0.0f) {
                if (o < lo || o > hi) return false;
                continue;
            }
            const float inv = 1.0f / d;
            float t0 = (lo - o) * inv, t1 = (hi - o) * inv;
            if (t0 > t1) {
                const float x = t0;
                t0 = t1;
                t1 = x;
            }
            near = max_f(near, t0);
            far = min_f(far, t1);
        }
        if (!(near <= far)) return false;
        float best = t_hi;
        keep_nearer(near, t_lo, best);
        keep_nearer(far, t_lo, best);
        if (!(best < t_hi)) return false;
        t = best;
        return true;
    }
    /// The normal of the face nearest to p (relative to the box's size).
    GPURT_HD static Vec3 normal(const Shape& s, const Vec3& p) {
        const Vec3 lo(s.param[0]), hi(s.param[1]);
        const Vec3 c = 0.5f * (lo + hi), h = 0.5f * (hi - lo);
        const Vec3 q = (p - c) / h;  // in [-1, 1]^3 on the box
        const float ax = q.x < 0.0f ? -q.x : q.x, ay = q.y < 0.0f ? -q.y : q.y, az = q.z < 0.0f ? -q.z : q.z;
        if (ax >= ay && ax >= az) return Vec3(q.x < 0.0f ? -1.0f : 1.0f, 0.0f, 0.0f);
        if (ay >= az) return Vec3(0.0f, q.y < 0.0f ? -1.0f : 1.0f, 0.0f);
        return Vec3(0.0f, 0.0f, q.z < 0.0f ? -1.0f : 1.0f);
    }
    GPURT_HD static bool inside(const Shape& s, const Vec3& p) {
        return p.x > s.param[0].x && p.x < s.param[1].x && p.y > s.param[0].y && p.y < s.param[1].y &&
               p.z > s.param[0].z && p.z < s.param[1].z;
    }
};

}  // namespace gpurt
