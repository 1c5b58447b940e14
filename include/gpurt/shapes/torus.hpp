#pragma once
/// \file shapes/torus.hpp
/// Torus about the y axis of its frame (format 1.3 `<Torus>`): the points at distance r
/// (`minor radius`) from the circle of radius R (`major radius`, R > r) in the plane y = 0,
/// that is (x² + y² + z² + R² − r²)² = 4R²(x² + z²). Closed.
#include "gpurt/shape.hpp"
#include "gpurt/shapes/quartic.hpp"

namespace gpurt {

/// Nearest crossing t in (t_lo, t_hi) of the ray o + t d with the torus of radii R > r about
/// the y axis; +infinity when there is none.
/// The quartic is set up in double, in a frame whose origin is moved along the unit ray
/// to where it enters the bounding sphere (radius R + r): its coefficients are then of the
/// torus's own size whatever the distance of the eye, and the roots are isolated by
/// shapes/quartic.hpp. A grazing ray (double root) hits when the quartic reaches 0 there.
/// The interval searched is the ray's part inside both the bounding sphere and the slab
/// |y| ≤ r that holds the tube (a ray passing above or below is rejected before the
/// quartic), and only the first two roots in it are isolated (a nearest hit needs the
/// first; the second is there for a first root that rounds onto t_lo).
GPURT_HD GPURT_SHAPE_CALL float torus_hit(const float major, const float minor, const Vec3 o, const Vec3 d,
                                          const float t_lo, const float t_hi) {
    const double R = major, rm = minor;
    const double dx = d.x, dy = d.y, dz = d.z;
    const double len = sqrt_d(dx * dx + dy * dy + dz * dz);
    if (!(len > 0.0)) return infinity_f();
    const double ux = dx / len, uy = dy / len, uz = dz / len;
    double ox = o.x, oy = o.y, oz = o.z;
    // bounding sphere: |o + s u|² = (R + r)²
    const double rb = R + rm;
    const double e0 = ox * ux + oy * uy + oz * uz;
    const double offx = ox - e0 * ux, offy = oy - e0 * uy, offz = oz - e0 * uz;
    const double h2 = rb * rb - (offx * offx + offy * offy + offz * offz);
    if (!(h2 >= 0.0)) return infinity_f();
    const double h = sqrt_d(h2);
    const double s_in = -e0 - h, s_out = -e0 + h;
    ox += s_in * ux;
    oy += s_in * uy;
    oz += s_in * uz;
    const double k = ox * ox + oy * oy + oz * oz + R * R - rm * rm;
    const double e = ox * ux + oy * uy + oz * uz;
    const double a2 = ux * ux + uz * uz, b2 = ox * ux + oz * uz, c2 = ox * ox + oz * oz;
    const double c[5] = {k * k - 4.0 * R * R * c2, 4.0 * e * k - 8.0 * R * R * b2,
                         4.0 * e * e + 2.0 * k - 4.0 * R * R * a2, 4.0 * e, 1.0};
    double lo = static_cast<double>(t_lo) * len - s_in, hi = static_cast<double>(t_hi) * len - s_in;
    if (lo < 0.0) lo = 0.0;
    if (hi > s_out - s_in) hi = s_out - s_in;
    // the slab |y| <= r, widened by a hair so that a ray grazing the top keeps its root
    const double slab = rm * (1.0 + 1e-9);
    if (uy != 0.0) {
        double y0 = (-slab - oy) / uy, y1 = (slab - oy) / uy;
        if (y0 > y1) {
            const double x = y0;
            y0 = y1;
            y1 = x;
        }
        if (lo < y0) lo = y0;
        if (hi > y1) hi = y1;
    } else if (!(oy >= -slab && oy <= slab)) {
        return infinity_f();
    }
    if (!(lo <= hi)) return infinity_f();
    double roots[4];
    for (int want = 2;; want = 4) {
        const int n = poly_roots_in(c, 4, lo, hi, roots, want);
        for (int i = 0; i < n; ++i) {
            const float x = static_cast<float>((roots[i] + s_in) / len);
            if (x > t_lo && x < t_hi) return x;
        }
        if (n < want || want == 4) return infinity_f();
    }
}

struct TorusShape {
    static constexpr const char* tag = "<Torus>";
    static constexpr const char* noun = "torus";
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
