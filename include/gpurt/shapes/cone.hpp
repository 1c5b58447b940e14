#pragma once
/// \file shapes/cone.hpp
/// Finite cone (a frustum when `top radius` > 0) about the y axis of its frame, from y = 0
/// (radius r0) to y = height (radius r1), capped by default (format 1.3 `<Cone>`); the
/// cylinder (shapes/cylinder.hpp) is the frustum with r0 = r1. Capped, it is closed.
#include "gpurt/shape.hpp"

namespace gpurt {

/// The surface x² + z² = (r0 + k y)², 0 ≤ y ≤ h (k = (r1 − r0)/h), and the end discs when
/// `capped`, as one test: param[0] = (r0, r1, h, k).
struct FrustumShape {
    /// Nearest crossing in (t_lo, t_hi). The side is a quadratic whose a vanishes for a ray
    /// parallel to the slant (then linear); the rim belongs to both side and cap. The
    /// quadratic is set up from the ray's point nearest to the frame's origin (t = t_c), not
    /// from its origin: from an eye far away (|o| ≫ the radius) b² and 4ac agree in almost
    /// every digit and their float difference would be mostly rounding (roots off by a good
    /// part of the radius, and differing between a build with fused multiply-adds and one
    /// without); from there the coefficients are of the shape's own size.
    GPURT_HD static bool hit(const Shape& s, const ObjectRay& r, float t_lo, float t_hi, float& t) {
        const float r0 = s.param[0].x, r1 = s.param[0].y, h = s.param[0].z, k = s.param[0].w;
        const float dd = r.d.x * r.d.x + r.d.y * r.d.y + r.d.z * r.d.z;
        if (!(dd > 0.0f)) return false;
        const float tc = -(r.o.x * r.d.x + r.o.y * r.d.y + r.o.z * r.d.z) / dd;
        const Vec3 o(r.o.x + tc * r.d.x, r.o.y + tc * r.d.y, r.o.z + tc * r.d.z);
        const float rr = r0 + k * o.y;  // radius at that point's height
        const float a = r.d.x * r.d.x + r.d.z * r.d.z - k * k * r.d.y * r.d.y;
        const float b = 2.0f * (o.x * r.d.x + o.z * r.d.z - k * rr * r.d.y);
        const float c = o.x * o.x + o.z * o.z - rr * rr;
        float best = t_hi;
        float q0, q1;
        const int n = solve_quadratic(a, b, c, q0, q1);
        for (int i = 0; i < n; ++i) {
            const float x = i == 0 ? q0 : q1;
            const float y = o.y + x * r.d.y;
            // y in [0, h], and on the nappe whose radius is >= 0 (not the mirrored cone)
            if (y >= 0.0f && y <= h && r0 + k * y >= 0.0f) keep_nearer(tc + x, t_lo, best);
        }
        if ((s.flags & k_shape_capped) && r.d.y != 0.0f) {
            for (int e = 0; e < 2; ++e) {
                const float y = e == 0 ? 0.0f : h, rad = e == 0 ? r0 : r1;
                const float x = (y - o.y) / r.d.y;
                const float px = o.x + x * r.d.x, pz = o.z + x * r.d.z;
                if (px * px + pz * pz <= rad * rad) keep_nearer(tc + x, t_lo, best);
            }
        }
        if (!(best < t_hi)) return false;
        t = best;
        return true;
    }
    /// Outward normal of the part (side, bottom, top) p lies nearest to.
    GPURT_HD static Vec3 normal(const Shape& s, const Vec3& p) {
        const float r0 = s.param[0].x, h = s.param[0].z, k = s.param[0].w;
        const float rho = sqrt_f(p.x * p.x + p.z * p.z);
        const float ry = r0 + k * p.y;
        const float d_side = (rho > ry ? rho - ry : ry - rho) / sqrt_f(1.0f + k * k);
        if (s.flags & k_shape_capped) {
            const float d_bottom = p.y < 0.0f ? -p.y : p.y;
            const float d_top = p.y > h ? p.y - h : h - p.y;
            if (d_bottom < d_side && d_bottom <= d_top) return Vec3(0.0f, -1.0f, 0.0f);
            if (d_top < d_side) return Vec3(0.0f, 1.0f, 0.0f);
        }
        const Vec3 n(p.x, -k * ry, p.z);  // gradient of x² + z² − (r0 + k y)², halved
        if (glm::dot(n, n) > 0.0f) return n;
        return Vec3(0.0f, k > 0.0f ? -1.0f : 1.0f, 0.0f);  // the apex itself
    }
    GPURT_HD static bool inside(const Shape& s, const Vec3& p) {
        if (!(s.flags & k_shape_capped)) return false;
        const float ry = s.param[0].x + s.param[0].w * p.y;
        return p.y > 0.0f && p.y < s.param[0].z && p.x * p.x + p.z * p.z < ry * ry;
    }
    static bool closed(const Shape& s) { return (s.flags & k_shape_capped) != 0; }
    /// The hull of the two end circles.
    static Aabb bounds(const Shape& s, const ShapeFrame& f) {
        Aabb b = f.ring(Vec3(0.0f), s.param[0].x, 0.0);
        b.extend(f.ring(Vec3(0.0f, s.param[0].z, 0.0f), s.param[0].y, 0.0));
        return b;
    }
};

struct ConeShape : FrustumShape {
    static constexpr const char* tag = "<Cone>";
    static constexpr const char* noun = "cone";
    static constexpr int key_count = 4;
    static constexpr ShapeKeyDef keys[key_count] = {
        {"radius", ShapeKeyKind::number, 0, false, 0.0f, ShapeKeyCheck::positive},
        {"top radius", ShapeKeyKind::number, 1, true, 0.0f, ShapeKeyCheck::nonnegative},
        {"height", ShapeKeyKind::number, 2, false, 0.0f, ShapeKeyCheck::positive},
        {"capped", ShapeKeyKind::on_off, 0, true, 1.0f, ShapeKeyCheck::none},
    };
    static const char* make(const ShapeDesc& d, Shape& s) {
        s.param[0] = Vec4(d.n[0], d.n[1], d.n[2], (d.n[1] - d.n[0]) / d.n[2]);
        if (d.on_off & 1u) s.flags |= k_shape_capped;
        return nullptr;
    }
};

}  // namespace gpurt
