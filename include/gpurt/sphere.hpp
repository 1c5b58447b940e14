#pragma once
/// \file sphere.hpp
/// Sphere primitive and the geometric ray-sphere test of thesis §2.2.2.
#include "gpurt/math.hpp"
#include "gpurt/ray.hpp"

namespace gpurt {

/// A sphere; `material` is a 0-based index into the scene's materials.
struct alignas(16) Sphere {
    Vec3 center;
    float radius;
    Vec3 color;
    std::uint32_t material;
};
static_assert(sizeof(Sphere) == 32, "Sphere crosses to the device as 32 bytes");

/// Geometric sphere test of thesis §2.2.2: V = S − O, t_c = V·D, t_h² = r² − V·V + t_c².
/// t_h² is evaluated as r² − |V − t_c·D|², the same quantity for unit D (V − t_c·D is the
/// offset of the centre from the ray), without the cancellation of V·V against t_c² that
/// loses most digits for a sphere far away or seen near its silhouette (the Embree oracle
/// disagreed on 10 of 120,000 rays with the literal form, 4 with this one).
/// Returns true and writes to t_out the nearer root (t_c ∓ t_h) with t_min < t < t_max;
/// returns false on a miss and leaves t_out alone. For an origin outside
/// the sphere that root is t_c − t_h, inside it t_c + t_h, as the thesis states; a sphere
/// wholly behind the ray, or one the ray misses (t_h² < 0), is a miss. A tangent ray
/// (t_h² = 0) hits once. NaN in any input gives a miss (all comparisons fail).
/// `dir` must be unit length.
GPURT_HD GPURT_INLINE bool intersect_sphere(const Ray& ray, const Vec3& center, float radius, float& t_out) {
    const Vec3 v = center - ray.origin;
    const float t_c = glm::dot(v, ray.dir);
    const Vec3 off = v - t_c * ray.dir;
    const float t_h2 = radius * radius - glm::dot(off, off);
    if (!(t_h2 >= 0.0f)) return false;
    const float t_h = sqrt_f(t_h2);
    const float t_near = t_c - t_h;
    const float t_far = t_c + t_h;
    const float t = t_near > ray.t_min ? t_near : t_far;
    if (!(t > ray.t_min && t < ray.t_max)) return false;
    t_out = t;
    return true;
}

/// Outward unit normal of the sphere at a point p on its surface: (p − S)/r (§2.2.2),
/// computed as normalize(p − S). A float hit point lies off the surface by up to ~1e-4 of
/// its distance (the cancellation in t_h²), so (p − S)/r can be 1e-4 short of unit length;
/// the mirror and refracted rays built from it are then not unit either, the next sphere
/// test (which assumes |D| = 1) misses the surface by more than ε and the ray hits its own
/// sphere again (found by the golden tests' independent tracer in scenes/many.txt).
GPURT_HD GPURT_INLINE Vec3 sphere_normal(const Sphere& s, const Vec3& p) { return glm::normalize(p - s.center); }

}  // namespace gpurt
