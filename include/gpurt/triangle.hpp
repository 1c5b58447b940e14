#pragma once
/// \file triangle.hpp
/// Triangle primitive and the watertight ray-triangle test of Woop, Benthin and Wald,
/// "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013. It finds the hits of the
/// thesis's plane-and-edges test (§2.2.3) and, unlike it, never lets a ray slip between
/// two triangles that share an edge or a vertex.
#include "gpurt/math.hpp"
#include "gpurt/ray.hpp"

namespace gpurt {

/// A triangle A, B, C; `material` is a 0-based index into the scene's materials; `shading`
/// is 0 for a flat, untextured triangle, else 1 + the index of its TriangleShading
/// (triangle_shading.hpp: vertex normals, texture coordinates).
struct alignas(16) Triangle {
    Vec3 a;
    std::uint32_t material;
    Vec3 b;
    std::uint32_t shading;
    Vec3 c;
    float pad1;
    Vec3 color;
    float pad2;
};
static_assert(sizeof(Triangle) == 64, "Triangle crosses to the device as 64 bytes");

/// Per-ray constants of the watertight test: the axis permutation and shear that map the
/// ray direction onto +z. Computed once per ray, reused for every triangle it meets.
struct WatertightRay {
    int kx, ky, kz;
    float sx, sy, sz;
};

/// Shear constants for `dir` (any non-zero direction; not necessarily unit).
GPURT_HD GPURT_INLINE WatertightRay make_watertight_ray(const Vec3& dir) {
    WatertightRay w;
    w.kz = max_abs_axis(dir);
    w.kx = w.kz == 2 ? 0 : w.kz + 1;
    w.ky = w.kx == 2 ? 0 : w.kx + 1;
    const float dz = component(dir, w.kz);
    if (dz < 0.0f) {  // keep the winding: swap so the sheared frame stays right-handed
        const int t = w.kx;
        w.kx = w.ky;
        w.ky = t;
    }
    w.sx = component(dir, w.kx) / dz;
    w.sy = component(dir, w.ky) / dz;
    w.sz = 1.0f / dz;
    return w;
}

/// a·b − c·d with both products rounded before the subtraction, on the host and the device
/// alike. The edge functions of two triangles that share an edge must be exact negatives
/// of each other for the test to stay watertight; a fused multiply-add (nvcc contracts
/// a·b − c·d into one by default) rounds the two orders differently, and rays through the
/// shared edge then slipped between the triangles on the GPU (tests/gpu, SharedEdge test).
GPURT_HD GPURT_INLINE float diff_of_products(float a, float b, float c, float d) {
#if GPURT_DEVICE_CODE
    return __fsub_rn(__fmul_rn(a, b), __fmul_rn(c, d));  // intrinsics are never contracted
#else
    return a * b - c * d;  // g++ in ISO mode (-std=c++17) does not contract
#endif
}

/// Edge functions and depth of the watertight test for one triangle: u, v, e weigh A, B, C;
/// det = u + v + e; t_scaled / det is the ray parameter. Returns false when the ray misses the
/// triangle's edges (or the triangle is degenerate / the ray lies in its plane).
struct WatertightHit {
    float u, v, e, det, t_scaled;
};
GPURT_HD GPURT_INLINE bool watertight_edges(const Ray& ray, const WatertightRay& w, const Vec3& a, const Vec3& b,
                                            const Vec3& c, WatertightHit& h) {
    const Vec3 pa = a - ray.origin;
    const Vec3 pb = b - ray.origin;
    const Vec3 pc = c - ray.origin;
    const float az = component(pa, w.kz), bz = component(pb, w.kz), cz = component(pc, w.kz);
    const float ax = component(pa, w.kx) - w.sx * az;
    const float ay = component(pa, w.ky) - w.sy * az;
    const float bx = component(pb, w.kx) - w.sx * bz;
    const float by = component(pb, w.ky) - w.sy * bz;
    const float cx = component(pc, w.kx) - w.sx * cz;
    const float cy = component(pc, w.ky) - w.sy * cz;
    float u = diff_of_products(cx, by, cy, bx);
    float v = diff_of_products(ax, cy, ay, cx);
    float e = diff_of_products(bx, ay, by, ax);
    if (u == 0.0f || v == 0.0f || e == 0.0f) {
        // The edge functions are exactly zero only on an edge: redo them in double so the
        // sign is exact and the shared-edge rule of the paper holds. Rare, so the double
        // arithmetic costs nothing measurable on the GPU.
        u = static_cast<float>(static_cast<double>(cx) * by - static_cast<double>(cy) * bx);
        v = static_cast<float>(static_cast<double>(ax) * cy - static_cast<double>(ay) * cx);
        e = static_cast<float>(static_cast<double>(bx) * ay - static_cast<double>(by) * ax);
    }
    if ((u < 0.0f || v < 0.0f || e < 0.0f) && (u > 0.0f || v > 0.0f || e > 0.0f)) return false;
    const float det = u + v + e;
    if (det == 0.0f) return false;
    h = WatertightHit{u, v, e, det, (u * az + v * bz + e * cz) * w.sz};
    return true;
}

/// Watertight ray-triangle test. Returns true and writes t (ray parameter, in units of
/// |dir|) when the ray meets triangle (a, b, c) with t_min < t < t_max, from either side
/// (surfaces are two-sided); false otherwise, t_out untouched. A ray exactly through a
/// shared edge or vertex hits at least one of the triangles there. A degenerate triangle
/// (zero area) and a ray in its plane are misses. NaN input is a miss.
GPURT_HD GPURT_INLINE bool intersect_triangle(const Ray& ray, const WatertightRay& w, const Vec3& a, const Vec3& b,
                                              const Vec3& c, float& t_out) {
    WatertightHit h;
    if (!watertight_edges(ray, w, a, b, c, h)) return false;
    const float t = h.t_scaled / h.det;
    if (!(t > ray.t_min && t < ray.t_max)) return false;
    t_out = t;
    return true;
}

/// Barycentrics (β, γ) of the point where `ray` meets the plane of triangle (a, b, c), from the
/// same edge functions as intersect_triangle (P = (1−β−γ)A + βB + γC). For a ray that
/// intersect_triangle reports as a hit; (0, 0) when the edge test fails (a ray nudged off an
/// edge by rounding: A's attributes).
GPURT_HD GPURT_INLINE void triangle_barycentrics(const Ray& ray, const Vec3& a, const Vec3& b, const Vec3& c,
                                                 float& beta, float& gamma) {
    WatertightHit h;
    if (!watertight_edges(ray, make_watertight_ray(ray.dir), a, b, c, h)) {
        beta = gamma = 0.0f;
        return;
    }
    const float inv = 1.0f / h.det;
    beta = h.v * inv;
    gamma = h.e * inv;
}

/// Geometric unit normal N = normalize((B − A) × (C − A)) (§2.2.3). Zero-area triangles
/// give NaN; the scene reader refuses them.
GPURT_HD GPURT_INLINE Vec3 triangle_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
    return glm::normalize(glm::cross(b - a, c - a));
}

}  // namespace gpurt
