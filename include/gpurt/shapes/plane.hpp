#pragma once
/// \file shapes/plane.hpp
/// Infinite plane n·p = k (format 1.3 `<Plane>`): the half-space n·p < k is its inside, so it
/// may be a CSG operand. Unbounded: kept outside the BVH and tested before it.
#include "gpurt/shape.hpp"

namespace gpurt {

struct PlaneShape {
    static constexpr const char* tag = "<Plane>";
    static constexpr const char* noun = "plane";
    static constexpr int key_count = 2;
    static constexpr ShapeKeyDef keys[key_count] = {
        {"normal", ShapeKeyKind::vec3, 0, false, 0.0f, ShapeKeyCheck::nonzero},
        {"point", ShapeKeyKind::vec3, 1, true, 0.0f, ShapeKeyCheck::none},
    };
    /// param[0] = (unit n, k = n·point).
    static const char* make(const ShapeDesc& d, Shape& s) {
        const Vec3 n = glm::normalize(d.v[0]);
        s.param[0] = Vec4(n, glm::dot(n, d.v[1]));
        return nullptr;
    }
    static bool closed(const Shape&) { return true; }
    static Aabb bounds(const Shape&, const ShapeFrame&) { return Aabb{Vec3(-infinity_f()), Vec3(infinity_f())}; }
    /// A ray in the plane (n·d = 0) misses it.
    GPURT_HD static bool hit(const Shape& s, const ObjectRay& r, float t_lo, float t_hi, float& t) {
        const Vec3 n(s.param[0]);
        const float nd = glm::dot(n, r.d);
        if (nd == 0.0f) return false;
        const float x = (s.param[0].w - glm::dot(n, r.o)) / nd;
        if (!(x > t_lo && x < t_hi)) return false;
        t = x;
        return true;
    }
    GPURT_HD static Vec3 normal(const Shape& s, const Vec3&) { return Vec3(s.param[0]); }
    GPURT_HD static bool inside(const Shape& s, const Vec3& p) { return glm::dot(Vec3(s.param[0]), p) < s.param[0].w; }
};

}  // namespace gpurt
