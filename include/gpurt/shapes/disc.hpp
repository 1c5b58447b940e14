#pragma once
/// \file shapes/disc.hpp
/// Disc (annulus when `inner radius` > 0) in the plane y = 0 of its frame, normal +y
/// (format 1.3 `<Disc>`). Not closed: no CSG operand.
#include "gpurt/shape.hpp"

namespace gpurt {

struct DiscShape {
    static constexpr const char* tag = "<Disc>";
    static constexpr const char* noun = "disc";
    static constexpr int key_count = 2;
    static constexpr ShapeKeyDef keys[key_count] = {
        {"radius", ShapeKeyKind::number, 0, false, 0.0f, ShapeKeyCheck::positive},
        {"inner radius", ShapeKeyKind::number, 1, true, 0.0f, ShapeKeyCheck::nonnegative},
    };
    /// param[0] = (r², r_inner², r, r_inner).
    static const char* make(const ShapeDesc& d, Shape& s) {
        if (!(d.n[1] < d.n[0])) return "disc inner radius must be below radius";
        s.param[0] = Vec4(d.n[0] * d.n[0], d.n[1] * d.n[1], d.n[0], d.n[1]);
        return nullptr;
    }
    static bool closed(const Shape&) { return false; }
    static Aabb bounds(const Shape& s, const ShapeFrame& f) { return f.ring(Vec3(0.0f), s.param[0].z, 0.0); }
    /// The rim itself (ρ = r or ρ = r_inner) belongs to the disc.
    GPURT_HD static bool hit(const Shape& s, const ObjectRay& r, float t_lo, float t_hi, float& t) {
        if (r.d.y == 0.0f) return false;
        const float x = -r.o.y / r.d.y;
        if (!(x > t_lo && x < t_hi)) return false;
        const float px = r.o.x + x * r.d.x, pz = r.o.z + x * r.d.z;
        const float rho2 = px * px + pz * pz;
        if (!(rho2 <= s.param[0].x && rho2 >= s.param[0].y)) return false;
        t = x;
        return true;
    }
    GPURT_HD static Vec3 normal(const Shape&, const Vec3&) { return Vec3(0.0f, 1.0f, 0.0f); }
    GPURT_HD static bool inside(const Shape&, const Vec3&) { return false; }
};

}  // namespace gpurt
