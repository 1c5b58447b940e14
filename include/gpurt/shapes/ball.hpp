#pragma once
/// \file shapes/ball.hpp
/// A sphere as a CSG operand (a named `<Sphere>` of format 1.3): the <Sphere> block stays the
/// sphere of SPEC §1, in its own array; this record only carries spheres into CSG trees.
#include "gpurt/shape.hpp"

namespace gpurt {

struct BallShape {
    static constexpr const char* tag = nullptr;  // read from <Sphere> with a name
    static constexpr const char* noun = "sphere";
    static constexpr int key_count = 0;
    static constexpr ShapeKeyDef keys[1] = {{"", ShapeKeyKind::number, 0, true, 0.0f, ShapeKeyCheck::none}};
    /// param[0] = (centre, radius), from v[0] and n[0].
    static const char* make(const ShapeDesc& d, Shape& s) {
        s.param[0] = Vec4(d.v[0], d.n[0]);
        return nullptr;
    }
    static bool closed(const Shape&) { return true; }
    static Aabb bounds(const Shape& s, const ShapeFrame& f) { return f.ring(Vec3(s.param[0]), 0.0, s.param[0].w); }
    /// The sphere test of sphere.hpp's form (offset of the centre from the ray), for a
    /// direction of any length.
    GPURT_HD static bool hit(const Shape& s, const ObjectRay& r, float t_lo, float t_hi, float& t) {
        const float dd = glm::dot(r.d, r.d);
        const Vec3 v = Vec3(s.param[0]) - r.o;
        const float t_c = glm::dot(v, r.d) / dd;
        const Vec3 off = v - t_c * r.d;
        const float t_h2 = (s.param[0].w * s.param[0].w - glm::dot(off, off)) / dd;
        if (!(t_h2 >= 0.0f)) return false;
        const float t_h = sqrt_f(t_h2);
        float best = t_hi;
        keep_nearer(t_c - t_h, t_lo, best);
        keep_nearer(t_c + t_h, t_lo, best);
        if (!(best < t_hi)) return false;
        t = best;
        return true;
    }
    GPURT_HD static Vec3 normal(const Shape& s, const Vec3& p) { return p - Vec3(s.param[0]); }
    GPURT_HD static bool inside(const Shape& s, const Vec3& p) {
        const Vec3 v = p - Vec3(s.param[0]);
        return glm::dot(v, v) < s.param[0].w * s.param[0].w;
    }
};

}  // namespace gpurt
