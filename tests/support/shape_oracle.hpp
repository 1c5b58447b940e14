#pragma once
// An independent reference for the format 1.3 primitives: each solid as a signed distance
// bound in double (negative inside), written apart from include/gpurt/shapes/, and the first
// crossing of a ray found by marching it (steps never longer than the distance bound, so no
// surface is stepped over) and bisecting. Open surfaces (disc, open cylinder/cone) and the
// plane are solved in closed form in double.
#include "gpurt/scene.hpp"

#include <cmath>

namespace gpurt_test {

struct D3 {
    double x, y, z;
};
inline D3 d3(const gpurt::Vec3& v) { return {v.x, v.y, v.z}; }
inline double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double len(D3 a) { return std::sqrt(dot(a, a)); }

// The object-space ray of a desc, rebuilt from the desc's keys in double (not from Shape).
struct ORay {
    D3 o, d;
};
inline ORay object_ray(const gpurt::ShapeDesc& s, D3 o, D3 d) {
    const double k = M_PI / 180.0;
    auto inv_rotate = [&](D3 q) {  // (R_z R_y R_x)^T q = R_x^T R_y^T R_z^T q
        const double cz = std::cos(s.rotation_deg.z * k), sz = std::sin(s.rotation_deg.z * k);
        q = {cz * q.x + sz * q.y, -sz * q.x + cz * q.y, q.z};
        const double cy = std::cos(s.rotation_deg.y * k), sy = std::sin(s.rotation_deg.y * k);
        q = {cy * q.x - sy * q.z, q.y, sy * q.x + cy * q.z};
        const double cx = std::cos(s.rotation_deg.x * k), sx = std::sin(s.rotation_deg.x * k);
        q = {q.x, cx * q.y + sx * q.z, -sx * q.y + cx * q.z};
        return q;
    };
    D3 po = inv_rotate({o.x - s.position.x, o.y - s.position.y, o.z - s.position.z});
    D3 pd = inv_rotate(d);
    po = {po.x / s.scale.x, po.y / s.scale.y, po.z / s.scale.z};
    pd = {pd.x / s.scale.x, pd.y / s.scale.y, pd.z / s.scale.z};
    return {po, pd};
}

// Signed distance bound (Lipschitz 1 in object space) of the closed kinds.
inline double sdf(const gpurt::ShapeDesc& s, D3 p) {
    using namespace gpurt;
    switch (s.kind) {
        case k_shape_kind_box: {
            const D3 c{(s.v[0].x + s.v[1].x) / 2.0, (s.v[0].y + s.v[1].y) / 2.0, (s.v[0].z + s.v[1].z) / 2.0};
            const D3 h{(s.v[1].x - s.v[0].x) / 2.0, (s.v[1].y - s.v[0].y) / 2.0, (s.v[1].z - s.v[0].z) / 2.0};
            const D3 q{std::fabs(p.x - c.x) - h.x, std::fabs(p.y - c.y) - h.y, std::fabs(p.z - c.z) - h.z};
            const D3 qp{std::max(q.x, 0.0), std::max(q.y, 0.0), std::max(q.z, 0.0)};
            return len(qp) + std::min(std::max(q.x, std::max(q.y, q.z)), 0.0);
        }
        case k_shape_kind_ball: {
            const D3 v{p.x - s.v[0].x, p.y - s.v[0].y, p.z - s.v[0].z};
            return len(v) - s.n[0];
        }
        case k_shape_kind_torus: {
            const double q = std::sqrt(p.x * p.x + p.z * p.z) - s.n[0];
            return std::sqrt(q * q + p.y * p.y) - s.n[1];
        }
        case k_shape_kind_cylinder:
        case k_shape_kind_cone: {
            const double r0 = s.n[0], r1 = s.kind == k_shape_kind_cone ? s.n[1] : s.n[0], h = s.n[2];
            const double rho = std::sqrt(p.x * p.x + p.z * p.z);
            const double k = (r1 - r0) / h;
            const double side = (rho - (r0 + k * p.y)) / std::sqrt(1.0 + k * k);  // a bound near the side
            return std::max(side, std::max(-p.y, p.y - h));
        }
        default: return 1e30;
    }
}

// First crossing in (t_lo, t_hi) of the world ray o + t d (d unit) with the desc's surface;
// returns -1 on a miss. The march starts on the inside or outside, as the origin lies.
inline double first_crossing(const gpurt::ShapeDesc& s, D3 o, D3 d, double t_lo, double t_hi) {
    using namespace gpurt;
    const ORay r = object_ray(s, o, d);
    if (s.kind == k_shape_kind_plane) {
        const double nd = s.v[0].x * r.d.x + s.v[0].y * r.d.y + s.v[0].z * r.d.z;
        const double t = ((s.v[0].x * s.v[1].x + s.v[0].y * s.v[1].y + s.v[0].z * s.v[1].z) -
                          (s.v[0].x * r.o.x + s.v[0].y * r.o.y + s.v[0].z * r.o.z)) /
                         nd;
        return nd != 0.0 && t > t_lo && t < t_hi ? t : -1.0;
    }
    if (s.kind == k_shape_kind_disc) {
        const double t = -r.o.y / r.d.y;
        const double x = r.o.x + t * r.d.x, z = r.o.z + t * r.d.z, rho2 = x * x + z * z;
        return t > t_lo && t < t_hi && rho2 <= double(s.n[0]) * s.n[0] && rho2 >= double(s.n[1]) * s.n[1] ? t : -1.0;
    }
    // the object-space length of the step: distances are in object units
    const double scale = len(r.d);
    auto f = [&](double t) { return sdf(s, {r.o.x + t * r.d.x, r.o.y + t * r.d.y, r.o.z + t * r.d.z}); };
    double t = t_lo;
    double v = f(t);
    const bool inside = v < 0.0;
    const double far = std::min(t_hi, 1e4);
    for (int i = 0; i < 200000 && t < far; ++i) {
        const double step = std::max(std::fabs(v) / scale, 1e-7);
        const double tn = t + step;
        const double vn = f(tn);
        if ((vn < 0.0) != inside) {  // bracketed: bisect
            double a = t, b = tn;
            for (int k = 0; k < 100; ++k) {
                const double m = 0.5 * (a + b);
                ((f(m) < 0.0) == inside ? a : b) = m;
            }
            return 0.5 * (a + b) < t_hi ? 0.5 * (a + b) : -1.0;
        }
        t = tn;
        v = vn;
    }
    return -1.0;
}

}  // namespace gpurt_test
