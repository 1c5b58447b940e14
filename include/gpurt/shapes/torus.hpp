#pragma once
/// \file shapes/torus.hpp
/// Torus about the y axis of its frame (format 1.3 `<Torus>`): the points at distance r
/// (`minor radius`) from the circle of radius R (`major radius`, R > r) in the plane y = 0,
/// that is (x² + y² + z² + R² − r²)² = 4R²(x² + z²). Closed.
#include "gpurt/shape.hpp"
#include "gpurt/shapes/quartic.hpp"

/// The number type in which the torus's quartic is set up and its roots isolated: float unless
/// a program defines GPURT_TORUS_ISOLATION as double before including gpurt (in every
/// translation unit alike: torus_hit is inline). Float traces tori faster on the GPU, and the
/// kernel that may call torus_hit keeps the registers of a float test (docs/performance.md,
/// "Primitives, round four"); the hit that is shaded is polished in double (torus_refine), so
/// that the GPU and the CPU shade the same point either way.
#ifndef GPURT_TORUS_ISOLATION
#define GPURT_TORUS_ISOLATION float
#endif

namespace gpurt {

using TorusIsolation = GPURT_TORUS_ISOLATION;

/// The torus's quartic along a ray, in number type T: q(s) = 0 where the ray, moved to start
/// where it enters the bounding sphere (radius R + r) and measured in units of its length (s),
/// meets the surface; t = (s + s_in) · inv_len. [lo, hi] is the ray's part inside both the
/// sphere and the slab |y| ≤ r that holds the tube, each widened by a hair of T's rounding.
template <class T>
struct TorusQuartic {
    Quartic<T> q;
    T s_in, inv_len, len, lo, hi;
};

/// Sets up `out` for the ray o + t d and the torus of radii R > r; false when the ray passes
/// outside the sphere or the slab (no crossing). Setting it up at the sphere's entry keeps the
/// coefficients of the torus's own size whatever the distance of the eye.
template <class T>
GPURT_HD GPURT_INLINE bool torus_quartic(const float major, const float minor, const Vec3 o, const Vec3 d,
                                         TorusQuartic<T>& out) {
    const T R = major, rm = minor;
    const T dx = d.x, dy = d.y, dz = d.z;
    const T len = sqrt_any(dx * dx + dy * dy + dz * dz);
    if (!(len > T(0))) return false;
    const T inv_len = T(1) / len;
    const T ux = dx * inv_len, uy = dy * inv_len, uz = dz * inv_len;
    T ox = o.x, oy = o.y, oz = o.z;
    // bounding sphere: |o + s u|² = (R + r)²
    const T rb = R + rm;
    const T e0 = ox * ux + oy * uy + oz * uz;
    const T offx = ox - e0 * ux, offy = oy - e0 * uy, offz = oz - e0 * uz;
    const T h2 = rb * rb - (offx * offx + offy * offy + offz * offz);
    if (!(h2 >= T(0))) return false;
    const T h = sqrt_any(h2);
    const T s_in = -e0 - h, s_out = -e0 + h;
    ox += s_in * ux;
    oy += s_in * uy;
    oz += s_in * uz;
    // the part of the ray inside the sphere, widened by a hair: the torus touches the sphere
    // along its outer equator (and the slab along its top and bottom circles), so a ray that
    // leaves there has its root at the interval's end; the hair moves the end out to where
    // the quartic is clearly positive. In float 10⁻⁵ was too little: rays from just inside
    // the tube lost their exit (39 of 3 × 10⁵, tests/unit ShapeTorus.SteppingSeesEachCrossingOnce).
    const T hair = T(sizeof(T) == sizeof(float) ? 1e-3 : 1e-9);
    T lo = -hair * rb, hi = s_out - s_in + hair * rb;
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
        return false;
    }
    if (!(lo <= hi)) return false;
    const T k = ox * ox + oy * oy + oz * oz + R * R - rm * rm;
    const T e = ox * ux + oy * uy + oz * uz;
    const T a2 = ux * ux + uz * uz, b2 = ox * ux + oz * uz, c2 = ox * ox + oz * oz;
    const T four_r2 = T(4) * R * R;
    out.q = Quartic<T>{k * k - four_r2 * c2, T(4) * e * k - T(2) * four_r2 * b2, T(4) * e * e + T(2) * k - four_r2 * a2,
                       T(4) * e};
    out.s_in = s_in;
    out.inv_len = inv_len;
    out.len = len;
    out.lo = lo;
    out.hi = hi;
    return true;
}

/// Nearest crossing t in (t_lo, t_hi) of the ray o + t d with the torus of radii R > r about
/// the y axis; +infinity when there is none.
/// The roots of the torus's quartic (torus_quartic) are isolated in TorusIsolation by
/// shapes/quartic.hpp, in order, and the first whose t lies in (t_lo, t_hi) is the hit (one
/// that rounds onto t_lo lets the next one in). A grazing ray (double root) hits when the
/// quartic reaches 0 there. The interval searched depends on the ray alone, so each root is
/// found the same way whatever (t_lo, t_hi) asks (quartic_roots_in's window only saves work):
/// a query that starts at one of the torus's own crossings, as CSG objects and shadow rays
/// step through surfaces (csg.hpp), gets that crossing back bit for bit, skips it and finds
/// the next. The t found is as exact as the isolation's numbers; surface_at (intersect.hpp)
/// polishes the hit it shades with torus_refine.
GPURT_HD GPURT_SHAPE_CALL float torus_hit(const float major, const float minor, const Vec3 o, const Vec3 d,
                                          const float t_lo, const float t_hi) {
    using I = TorusIsolation;
    TorusQuartic<I> f;
    if (!torus_quartic(major, minor, o, d, f)) return infinity_f();
    // the window, widened by more than its own rounding (of the torus's size and of t · len), so
    // that a root at t_lo is reported and then told from the next by the test below
    const I rel = I(sizeof(I) == sizeof(float) ? 1e-5 : 1e-9);
    const I lo_t = static_cast<I>(t_lo) * f.len, hi_t = static_cast<I>(t_hi) * f.len;
    const I margin = rel * (I(major) + I(minor));
    const I wlo = lo_t - f.s_in - margin - rel * (lo_t < I(0) ? -lo_t : lo_t);
    const I whi = hi_t - f.s_in + margin + rel * hi_t;
    float hit = infinity_f();
    quartic_roots_in(f.q, f.lo, f.hi, wlo, whi, [&](I root) {
        const float x = static_cast<float>((root + f.s_in) * f.inv_len);
        if (!(x > t_lo)) return false;  // a root that rounds onto t_lo: the next
        if (x < t_hi) hit = x;          // else past the ray's end, and so is every later root
        return true;
    });
    return hit;
}

/// The crossing near t of the ray o + t d with the torus, polished by two Newton steps on the
/// torus's implicit function (x² + y² + z² + R² − r²)² − 4R²(x² + z²) in double at the point
/// itself (kept while they stay within 10⁻⁴ (R + r) of it). torus_hit's t carries the rounding
/// of its float isolation (10⁻⁷ to 10⁻⁵ of the torus's size, more at a graze), which the GPU's fused
/// multiply-adds and the CPU's separate operations make differently; after these steps the
/// point shaded, and the rays that leave it, are the crossing rounded to float on both.
GPURT_HD GPURT_INLINE float torus_refine(const float major, const float minor, const Vec3 o, const Vec3 d,
                                         const float t) {
    const double R = major, r = minor, dx = d.x, dy = d.y, dz = d.z;
    const double lift = R * R - r * r, four_r2 = 4.0 * R * R;
    const double len = sqrt_any(dx * dx + dy * dy + dz * dz);
    const double bound = 1e-4 * (R + r) / len;
    double x = t;
    for (int it = 0; it < 2; ++it) {
        const double px = o.x + x * dx, py = o.y + x * dy, pz = o.z + x * dz;
        const double k = px * px + py * py + pz * pz + lift;
        const double v = k * k - four_r2 * (px * px + pz * pz);
        // d/dx: 4k (p·d) − 8R² (px dx + pz dz)
        const double dv = 4.0 * k * (px * dx + py * dy + pz * dz) - 2.0 * four_r2 * (px * dx + pz * dz);
        if (!(dv != 0.0)) break;
        const double nx = x - v / dv;
        if (!((nx > t ? nx - t : t - nx) <= bound)) break;
        x = nx;
    }
    return static_cast<float>(x);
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
    /// torus_hit above (a real call on the GPU, its arguments by value: the quartic's registers
    /// stay out of every shape test that does not meet a torus).
    GPURT_HD static bool hit(const Shape& s, const ObjectRay& r, float t_lo, float t_hi, float& t) {
        const float x = torus_hit(s.param[0].x, s.param[0].y, r.o, r.d, t_lo, t_hi);
        if (!(x < infinity_f())) return false;
        t = x;
        return true;
    }
    /// torus_refine above: the hit surface_at shades, polished in double.
    GPURT_HD static float refine(const Shape& s, const ObjectRay& r, float t) {
        return torus_refine(s.param[0].x, s.param[0].y, r.o, r.d, t);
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
