#pragma once
/// \file shape.hpp
/// The record of every primitive beyond the sphere and the triangle (format 1.3: planes,
/// boxes, cylinders, cones, discs, tori, and CSG objects), its placement (a world-to-object
/// affine map) and the interface each kind implements in shapes/. Spheres and triangles keep
/// their own arrays and their own leaf test; these records sit in one more array, with a kind
/// tag, so the hot loop over triangles and spheres does not grow (docs/design.md).
#include "gpurt/aabb.hpp"
#include "gpurt/math.hpp"
#include "gpurt/ray.hpp"

#include <cmath>
#include <type_traits>

namespace gpurt {

// On the GPU the shape tests are real calls (__noinline__): their code is there once, however
// many places test a shape, and the sphere/triangle leaf loop does not inline it.
#if defined(__CUDACC__)
#define GPURT_SHAPE_CALL inline __noinline__  // inline: one definition across translation units
#else
#define GPURT_SHAPE_CALL inline
#endif

/// Kind bits of Shape::flags.
constexpr std::uint32_t k_shape_capped = 1u;    ///< cylinder, cone: the end discs are part of it
constexpr std::uint32_t k_shape_csg_leaf = 2u;  ///< an operand of a CSG object: not traced alone
constexpr std::uint32_t k_shape_flip = 4u;      ///< CSG: the leaf's normal points into the result

/// A primitive in its own frame, placed by a world-to-object affine map. The map keeps the
/// ray parameter: the object-space ray is (M o + w) + t (M d) with the same t, so hits need no
/// conversion back; normals go back through Mᵀ (the inverse transpose of object-to-world).
/// `param` holds the kind's numbers (shapes/*.hpp say which); `kind` indexes the table of
/// shapes/shape_table.hpp. For a CSG object (kind k_shape_kind_csg) `first` and `count` are
/// its postfix node range in SceneView::csg_nodes.
struct alignas(16) Shape {
    Vec4 to_object[3];  ///< rows of [M | w]: p_object = M p + w
    Vec4 param[2];
    Vec3 color;
    std::uint32_t material;
    std::uint32_t kind;
    std::uint32_t flags;
    std::uint32_t first;
    std::uint32_t count;
};
static_assert(sizeof(Shape) == 112, "Shape crosses to the device as seven 16-byte words");
static_assert(std::is_trivially_copyable<Shape>::value, "Shape crosses to the device");

/// Object-space point of world point p.
GPURT_HD GPURT_INLINE Vec3 shape_to_object_point(const Shape& s, const Vec3& p) {
    return Vec3(s.to_object[0].x * p.x + s.to_object[0].y * p.y + s.to_object[0].z * p.z + s.to_object[0].w,
                s.to_object[1].x * p.x + s.to_object[1].y * p.y + s.to_object[1].z * p.z + s.to_object[1].w,
                s.to_object[2].x * p.x + s.to_object[2].y * p.y + s.to_object[2].z * p.z + s.to_object[2].w);
}

/// Object-space direction M d (not normalized: t keeps its meaning).
GPURT_HD GPURT_INLINE Vec3 shape_to_object_dir(const Shape& s, const Vec3& d) {
    return Vec3(s.to_object[0].x * d.x + s.to_object[0].y * d.y + s.to_object[0].z * d.z,
                s.to_object[1].x * d.x + s.to_object[1].y * d.y + s.to_object[1].z * d.z,
                s.to_object[2].x * d.x + s.to_object[2].y * d.y + s.to_object[2].z * d.z);
}

/// World unit normal of object-space normal n: normalize(Mᵀ n).
GPURT_HD GPURT_INLINE Vec3 shape_normal_to_world(const Shape& s, const Vec3& n) {
    const Vec4* m = s.to_object;
    return glm::normalize(Vec3(m[0].x * n.x + m[1].x * n.y + m[2].x * n.z, m[0].y * n.x + m[1].y * n.y + m[2].y * n.z,
                               m[0].z * n.x + m[1].z * n.y + m[2].z * n.z));
}

/// The ray in a shape's frame: origin, direction (not unit), and the interval.
struct ObjectRay {
    Vec3 o;
    Vec3 d;
};

GPURT_HD GPURT_INLINE ObjectRay shape_object_ray(const Shape& s, const Ray& ray) {
    return ObjectRay{shape_to_object_point(s, ray.origin), shape_to_object_dir(s, ray.dir)};
}

/// Roots of a t² + b t + c = 0 in ascending order, without the cancellation of the textbook
/// formula (q = −(b + sign(b)√Δ)/2, roots q/a and c/q). Returns how many (0, 1 or 2; a
/// double root counts twice, t0 == t1); a == 0 is the linear case.
GPURT_HD GPURT_INLINE int solve_quadratic(float a, float b, float c, float& t0, float& t1) {
    if (a == 0.0f) {
        if (b == 0.0f) return 0;
        t0 = t1 = -c / b;
        return 1;
    }
    const float disc = b * b - 4.0f * a * c;
    if (!(disc >= 0.0f)) return 0;
    const float root = sqrt_f(disc);
    const float q = b < 0.0f ? -0.5f * (b - root) : -0.5f * (b + root);
    if (q == 0.0f) {  // b == 0 and c == 0: both roots 0
        t0 = t1 = 0.0f;
        return 2;
    }
    float r0 = q / a, r1 = c / q;
    if (r0 > r1) {
        const float x = r0;
        r0 = r1;
        r1 = x;
    }
    t0 = r0;
    t1 = r1;
    return 2;
}

/// A shape's object-to-world map (the inverse of its world-to-object map) in double, and the
/// world boxes of the pieces the kinds' bounds are made of: the box of an object-space box's
/// corners, and that of a ring (the points within `ball` of a circle about the object y axis),
/// which is exact for a circle, an ellipse of a scaled one, a torus and a ball. Host-only
/// (the BVH builder's boxes).
struct ShapeFrame {
    double a[3][3];  ///< linear part: world = a q + c
    double c[3];     ///< world point of the object origin

    explicit ShapeFrame(const Shape& s) {
        double m[3][3], w[3];
        for (int i = 0; i < 3; ++i) {
            m[i][0] = s.to_object[i].x;
            m[i][1] = s.to_object[i].y;
            m[i][2] = s.to_object[i].z;
            w[i] = s.to_object[i].w;
        }
        double inv[3][3];  // the adjugate
        inv[0][0] = m[1][1] * m[2][2] - m[1][2] * m[2][1];
        inv[0][1] = m[0][2] * m[2][1] - m[0][1] * m[2][2];
        inv[0][2] = m[0][1] * m[1][2] - m[0][2] * m[1][1];
        inv[1][0] = m[1][2] * m[2][0] - m[1][0] * m[2][2];
        inv[1][1] = m[0][0] * m[2][2] - m[0][2] * m[2][0];
        inv[1][2] = m[0][2] * m[1][0] - m[0][0] * m[1][2];
        inv[2][0] = m[1][0] * m[2][1] - m[1][1] * m[2][0];
        inv[2][1] = m[0][1] * m[2][0] - m[0][0] * m[2][1];
        inv[2][2] = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        const double det = m[0][0] * inv[0][0] + m[0][1] * inv[1][0] + m[0][2] * inv[2][0];
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) a[i][j] = inv[i][j] / det;
            c[i] = -(a[i][0] * w[0] + a[i][1] * w[1] + a[i][2] * w[2]);
        }
    }
    /// World point of object-space point q.
    Vec3 point(const Vec3& q) const {
        Vec3 p;
        for (int i = 0; i < 3; ++i) p[i] = static_cast<float>(a[i][0] * q.x + a[i][1] * q.y + a[i][2] * q.z + c[i]);
        return p;
    }
    /// World box of the eight corners of object box `ob` (exact for a box).
    Aabb corners(const Aabb& ob) const {
        Aabb b = Aabb::empty();
        for (int k = 0; k < 8; ++k)
            b.extend(
                point(Vec3((k & 1) ? ob.hi.x : ob.lo.x, (k & 2) ? ob.hi.y : ob.lo.y, (k & 4) ? ob.hi.z : ob.lo.z)));
        return b;
    }
    /// World box of the points within `ball` of the circle of radius `rho` about the object y
    /// axis centred at object point `centre` (rho = 0: a ball; ball = 0: the circle): per world
    /// axis i, the circle reaches rho √(a_i0² + a_i2²) and the ball ball · |row i of a|.
    Aabb ring(const Vec3& centre, double rho, double ball) const {
        const Vec3 o = point(centre);
        Aabb b;
        for (int i = 0; i < 3; ++i) {
            const double reach = rho * std::sqrt(a[i][0] * a[i][0] + a[i][2] * a[i][2]) +
                                 ball * std::sqrt(a[i][0] * a[i][0] + a[i][1] * a[i][1] + a[i][2] * a[i][2]);
            b.lo[i] = static_cast<float>(o[i] - reach);
            b.hi[i] = static_cast<float>(o[i] + reach);
        }
        return b;
    }
};

/// Kind of value a primitive's own key holds (the reader's table, io/scene_keys.hpp, is made
/// from these).
enum class ShapeKeyKind : std::uint8_t { vec3, number, on_off };
/// Range check of a key on its own line.
enum class ShapeKeyCheck : std::uint8_t { none, positive, nonnegative, nonzero };

/// One key of a primitive's block: its name, kind, where ShapeDesc keeps it (v[slot],
/// n[slot] or bit `slot` of on_off), and its default when optional.
struct ShapeKeyDef {
    const char* name;
    ShapeKeyKind kind;
    int slot;
    bool optional;
    float fallback;  ///< number or on_off (1 = on) default; vec3 defaults to (f, f, f)
    ShapeKeyCheck check;
};

/// A primitive as the scene file gives it (host side; the writer writes it back): its own
/// keys, the <Mesh> transform keys (p' = R_z R_y R_x (scale ⊙ p) + position), color and
/// material. make_shape (shapes/shape_table.hpp) turns it into the Shape the tracer reads.
struct ShapeDesc {
    std::uint32_t kind = 0;
    Vec3 v[2] = {Vec3(0.0f), Vec3(0.0f)};
    float n[3] = {0.0f, 0.0f, 0.0f};
    std::uint32_t on_off = 0;
    Vec3 position{0.0f};
    Vec3 scale{1.0f};
    Vec3 rotation_deg{0.0f};
    Vec3 color{1.0f};
    std::uint32_t material = 0;
};

/// Keeps the nearest of candidates in (t_lo, t_best): the pattern of every kind's hit().
GPURT_HD GPURT_INLINE void keep_nearer(float t, float t_lo, float& t_best) {
    if (t > t_lo && t < t_best) t_best = t;
}

}  // namespace gpurt
