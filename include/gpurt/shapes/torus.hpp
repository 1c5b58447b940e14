#pragma once
/// \file shapes/torus.hpp
/// Torus about the y axis of its frame (format 1.3 `<Torus>`): the points at distance r
/// (`minor radius`) from the circle of radius R (`major radius`, R > r) in the plane y = 0,
/// that is (x² + y² + z² + R² − r²)² = 4R²(x² + z²). Closed.
#include "gpurt/shape.hpp"
#include "gpurt/shapes/quartic.hpp"

/// The number type of the torus's quartic: double unless a program defines GPURT_TORUS_REAL as
/// float before including gpurt (in every translation unit alike: torus_hit is inline). Float
/// traces a scene of tori 1.4 times as fast on the H100, but its roots move with the rounding of
/// each step: the GPU's fused multiply-adds against the CPU's separate ones change about 10⁻⁴ of
/// the hits (a thin or grazed tube), and in random scenes up to 0.8 % of the pixels, which the
/// GPU = CPU tests refuse; in double the two agree (docs/performance.md, "Primitives, round
/// three").
#ifndef GPURT_TORUS_REAL
#define GPURT_TORUS_REAL double
#endif

namespace gpurt {

using TorusReal = GPURT_TORUS_REAL;

/// Nearest crossing t in (t_lo, t_hi) of the ray o + t d with the torus of radii R > r about
/// the y axis; +infinity when there is none.
/// The quartic is set up in TorusReal, in a frame whose origin is moved along the unit ray
/// to where it enters the bounding sphere (radius R + r): its coefficients are then of the
/// torus's own size whatever the distance of the eye, and the roots are isolated by
/// shapes/quartic.hpp. A grazing ray (double root) hits when the quartic reaches 0 there.
/// The interval searched is the ray's part inside both the bounding sphere and the slab
/// |y| ≤ r that holds the tube (a ray passing above or below is rejected before the
/// quartic), each widened by a hair for the rounding; the roots come in order and the first
/// whose t lies in (t_lo, t_hi) is the hit (one that rounds onto t_lo lets the next one in).
GPURT_HD GPURT_SHAPE_CALL float torus_hit(const float major, const float minor, const Vec3 o, const Vec3 d,
                                          const float t_lo, const float t_hi) {
    using T = TorusReal;
    const T R = major, rm = minor;
    const T dx = d.x, dy = d.y, dz = d.z;
    const T len = sqrt_any(dx * dx + dy * dy + dz * dz);
    if (!(len > T(0))) return infinity_f();
    const T inv_len = T(1) / len;
    const T ux = dx * inv_len, uy = dy * inv_len, uz = dz * inv_len;
    T ox = o.x, oy = o.y, oz = o.z;
    // bounding sphere: |o + s u|² = (R + r)²
    const T rb = R + rm;
    const T e0 = ox * ux + oy * uy + oz * uz;
    const T offx = ox - e0 * ux, offy = oy - e0 * uy, offz = oz - e0 * uz;
    const T h2 = rb * rb - (offx * offx + offy * offy + offz * offz);
    if (!(h2 >= T(0))) return infinity_f();
    const T h = sqrt_any(h2);
    const T s_in = -e0 - h, s_out = -e0 + h;
    ox += s_in * ux;
    oy += s_in * uy;
    oz += s_in * uz;
    // the part of the ray inside the sphere, widened by a hair (TorusReal's rounding of the
    // shift and of the quartic near the sphere, where the outer equator touches it)
    const T hair = T(sizeof(T) == sizeof(float) ? 1e-5 : 1e-9);
    T lo = static_cast<T>(t_lo) * len - s_in, hi = static_cast<T>(t_hi) * len - s_in;
    if (lo < -hair * rb) lo = -hair * rb;
    if (hi > s_out - s_in + hair * rb) hi = s_out - s_in + hair * rb;
    // the slab |y| <= r, widened by a hair so that a ray grazing the top keeps its root
    const T slab = rm * (T(1) + hair);
    if (uy != T(0)) {
        const T inv_uy = T(1) / uy;
        T y0 = (-slab - oy) * inv_uy, y1 = (slab - oy) * inv_uy;
        if (y0 > y1) {
            const T x = y0;
            y0 = y1;
            y1 = x;
        }
        if (lo < y0) lo = y0;
        if (hi > y1) hi = y1;
    } else if (!(oy >= -slab && oy <= slab)) {
        return infinity_f();
    }
    if (!(lo <= hi)) return infinity_f();
    const T k = ox * ox + oy * oy + oz * oz + R * R - rm * rm;
    const T e = ox * ux + oy * uy + oz * uz;
    const T a2 = ux * ux + uz * uz, b2 = ox * ux + oz * uz, c2 = ox * ox + oz * oz;
    const T four_r2 = T(4) * R * R;
    const Quartic<T> q{k * k - four_r2 * c2, T(4) * e * k - T(2) * four_r2 * b2, T(4) * e * e + T(2) * k - four_r2 * a2,
                       T(4) * e};
    float hit = infinity_f();
    quartic_roots_in(q, lo, hi, [&](T root) {
        const float x = static_cast<float>((root + s_in) * inv_len);
        if (!(x > t_lo)) return false;  // a first root that rounds onto t_lo: the next
        if (x < t_hi) hit = x;          // else past the ray's end, and so is every later root
        return true;
    });
    return hit;
}

struct TorusShape {
    static constexpr const char* tag = "<Torus>";
    static constexpr const char* noun = "torus";
    /// Its test is a call (torus_hit): closest-hit queries test it after the tree walk
    /// (shape_kind_deferred, intersect.hpp).
    static constexpr bool deferred = true;
    static constexpr int key_count = 2;
    static constexpr ShapeKeyDef keys[key_count] = {
        {"major radius", ShapeKeyKind::number, 0, false, 0.0f, ShapeKeyCheck::positive},
        {"minor radius", ShapeKeyKind::number, 1, false, 0.0f, ShapeKeyCheck::positive},
    };
    /// param[0] = (R, r).
    static const char* make(const ShapeDesc& d, Shape& s) {
        if (!(d.n[1] < d.n[0])) return "torus minor radius must be below major radius";
        s.param[0] = Vec4(d.n[0], d.n[1], 0.0f, 0.0f);
        return nullptr;
    }
    static bool closed(const Shape&) { return true; }
    /// The circle of radius R grown by the tube's radius r: exact, however the torus is turned.
    static Aabb bounds(const Shape& s, const ShapeFrame& f) { return f.ring(Vec3(0.0f), s.param[0].x, s.param[0].y); }
    /// torus_hit above (a real call on the GPU, its arguments by value: the quartic's doubles
    /// stay out of every shape test that does not meet a torus).
    GPURT_HD static bool hit(const Shape& s, const ObjectRay& r, float t_lo, float t_hi, float& t) {
        const float x = torus_hit(s.param[0].x, s.param[0].y, r.o, r.d, t_lo, t_hi);
        if (!(x < infinity_f())) return false;
        t = x;
        return true;
    }
    /// Gradient of (ρ − R)² + y² − r², ρ = √(x² + z²), halved.
    GPURT_HD static Vec3 normal(const Shape& s, const Vec3& p) {
        const float rho = sqrt_f(p.x * p.x + p.z * p.z);
        if (!(rho > 0.0f)) return Vec3(0.0f, p.y, 0.0f);
        const float f = (rho - s.param[0].x) / rho;
        return Vec3(f * p.x, p.y, f * p.z);
    }
    GPURT_HD static bool inside(const Shape& s, const Vec3& p) {
        const float q = sqrt_f(p.x * p.x + p.z * p.z) - s.param[0].x;
        return q * q + p.y * p.y < s.param[0].y * s.param[0].y;
    }
};

}  // namespace gpurt
