#pragma once
/// \file shapes/shape_table.hpp
/// The table of primitive kinds beyond the sphere and the triangle: one line of
/// GPURT_SHAPE_TABLE per kind, and everything that switches on the kind made from it — the
/// object-space hit, normal and inside tests (GPURT_HD), the world bounds, the key
/// list the reader and writer use (io/scene_keys.hpp, io/scene_writer.hpp) and the placement
/// of a ShapeDesc into a Shape. A new kind is a header in shapes/ with the members of
/// shapes/box.hpp and one line here (docs/design.md, "Adding a primitive").
#include "gpurt/shapes/ball.hpp"
#include "gpurt/shapes/box.hpp"
#include "gpurt/shapes/cone.hpp"
#include "gpurt/shapes/cylinder.hpp"
#include "gpurt/shapes/disc.hpp"
#include "gpurt/shapes/plane.hpp"
#include "gpurt/shapes/torus.hpp"

#include <cmath>
#include <type_traits>

namespace gpurt {

/// X(name, Type): Type is a struct with tag, noun, key_count, keys, make, closed, bounds,
/// hit, normal and inside (shapes/box.hpp is the model). The order is the kind number.
#define GPURT_SHAPE_TABLE(X)   \
    X(plane, PlaneShape)       \
    X(box, BoxShape)           \
    X(cylinder, CylinderShape) \
    X(cone, ConeShape)         \
    X(disc, DiscShape)         \
    X(torus, TorusShape)       \
    X(ball, BallShape)

/// Kinds with a block of their own come first (the reader's tags are made from them); a kind
/// with tag nullptr (the CSG sphere, read from <Sphere>) comes after them.
enum ShapeKindId : std::uint32_t {
#define GPURT_SHAPE_ENUM(name, Type) k_shape_kind_##name,
    GPURT_SHAPE_TABLE(GPURT_SHAPE_ENUM)
#undef GPURT_SHAPE_ENUM
        k_shape_kind_count,
    k_shape_kind_csg = k_shape_kind_count,  ///< a CSG object (csg.hpp), not a row of the table
};

/// Number of kinds that have a block of their own (a tag).
constexpr int k_shape_block_count = 0
#define GPURT_SHAPE_HAS_TAG(name, Type) +(Type::tag != nullptr ? 1 : 0)
    GPURT_SHAPE_TABLE(GPURT_SHAPE_HAS_TAG)
#undef GPURT_SHAPE_HAS_TAG
    ;

namespace detail {
/// Type::deferred where a kind declares it (the torus: its test is a call), else false.
template <class Type, class = void>
struct ShapeDeferred {
    static constexpr bool value = false;
};
template <class Type>
struct ShapeDeferred<Type, std::void_t<decltype(Type::deferred)>> {
    static constexpr bool value = Type::deferred;
};
/// Whether a kind has `refine` (the torus: its hit is polished before it is shaded).
template <class Type, class = void>
struct ShapeRefines : std::false_type {};
template <class Type>
struct ShapeRefines<Type, std::void_t<decltype(&Type::refine)>> : std::true_type {};
template <class Type>
GPURT_HD GPURT_INLINE float shape_refine(const Shape& s, const ObjectRay& r, float t) {
    if constexpr (ShapeRefines<Type>::value) {
        return Type::refine(s, r, t);
    } else {
        return t;
    }
}
}  // namespace detail

/// Nearest crossing t of a primitive (not a CSG object) with t_lo < t < t_hi, in its frame;
/// +infinity when there is none. Inline: the kinds' tests are short, and they run inside the
/// GPU's shape calls (intersect.hpp); the torus's quartic is a call of its own.
/// shape_leaf_hit<false> leaves the deferred kinds' tests (and their calls) out of the code, for
/// a caller that never passes one (shape_kind_deferred false: the closest-hit walk's loop).
template <bool WithDeferred = true>
GPURT_HD GPURT_INLINE float shape_leaf_hit(const Shape& s, const ObjectRay& r, float t_lo, float t_hi) {
    float t = infinity_f();
    bool found = false;
    switch (s.kind) {
#define GPURT_SHAPE_HIT(name, Type)                                                                                \
    case k_shape_kind_##name:                                                                                      \
        if constexpr (WithDeferred || !detail::ShapeDeferred<Type>::value) found = Type::hit(s, r, t_lo, t_hi, t); \
        break;
        GPURT_SHAPE_TABLE(GPURT_SHAPE_HIT)
#undef GPURT_SHAPE_HIT
        default: break;
    }
    return found ? t : infinity_f();
}

/// True for the kinds whose test the closest-hit traversal defers to after the tree walk
/// (intersect.hpp): those whose `hit` is a call (Type::deferred) and CSG objects. Their calls
/// then stay out of the walk's loop, whose state the GPU would otherwise save around each.
GPURT_HD GPURT_INLINE bool shape_kind_deferred(std::uint32_t kind) {
    switch (kind) {
#define GPURT_SHAPE_DEFERRED(name, Type) \
    case k_shape_kind_##name: return detail::ShapeDeferred<Type>::value;
        GPURT_SHAPE_TABLE(GPURT_SHAPE_DEFERRED)
#undef GPURT_SHAPE_DEFERRED
        default: return true;  // k_shape_kind_csg
    }
}

/// The crossing t that shape_leaf_hit found, made as exact as the kind can (Type::refine where a
/// kind has it: the torus polishes its float root in double); t itself for the others.
/// surface_at calls it for the hit it shades, outside every traversal loop.
GPURT_HD GPURT_INLINE float shape_leaf_refine(const Shape& s, const ObjectRay& r, float t) {
    switch (s.kind) {
#define GPURT_SHAPE_REFINE(name, Type) \
    case k_shape_kind_##name: return detail::shape_refine<Type>(s, r, t);
        GPURT_SHAPE_TABLE(GPURT_SHAPE_REFINE)
#undef GPURT_SHAPE_REFINE
        default: return t;
    }
}

/// Outward normal (object space, any length) at object-space point p on the primitive.
GPURT_HD GPURT_INLINE Vec3 shape_leaf_normal(const Shape& s, const Vec3& p) {
    switch (s.kind) {
#define GPURT_SHAPE_NORMAL(name, Type) \
    case k_shape_kind_##name: return Type::normal(s, p);
        GPURT_SHAPE_TABLE(GPURT_SHAPE_NORMAL)
#undef GPURT_SHAPE_NORMAL
        default: return Vec3(0.0f, 1.0f, 0.0f);
    }
}

/// True when object-space point p is inside a closed primitive (false for open ones).
GPURT_HD GPURT_INLINE bool shape_leaf_inside(const Shape& s, const Vec3& p) {
    switch (s.kind) {
#define GPURT_SHAPE_INSIDE(name, Type) \
    case k_shape_kind_##name: return Type::inside(s, p);
        GPURT_SHAPE_TABLE(GPURT_SHAPE_INSIDE)
#undef GPURT_SHAPE_INSIDE
        default: return false;
    }
}

/// What the reader and writer need of a kind.
struct ShapeKindInfo {
    const char* tag;  ///< "<Box>"; nullptr for a kind with no block of its own
    const char* noun;
    int key_count;
    const ShapeKeyDef* keys;
};

inline const ShapeKindInfo& shape_kind_info(std::uint32_t kind) {
    static const ShapeKindInfo infos[k_shape_kind_count] = {
#define GPURT_SHAPE_INFO(name, Type) {Type::tag, Type::noun, Type::key_count, Type::keys},
        GPURT_SHAPE_TABLE(GPURT_SHAPE_INFO)
#undef GPURT_SHAPE_INFO
    };
    return infos[kind];
}

/// True when the primitive bounds a solid (a CSG operand): capped cylinders and cones,
/// boxes, tori, spheres, planes (a half-space); not discs and open cylinders or cones.
inline bool shape_closed(const Shape& s) {
    switch (s.kind) {
#define GPURT_SHAPE_CLOSED(name, Type) \
    case k_shape_kind_##name: return Type::closed(s);
        GPURT_SHAPE_TABLE(GPURT_SHAPE_CLOSED)
#undef GPURT_SHAPE_CLOSED
        default: return false;
    }
}

namespace detail {
/// R_z R_y R_x of the <Mesh> rotation (degrees), in double, as rows.
inline void shape_rotation(const Vec3& deg, double r[3][3]) {
    const double k = 3.14159265358979323846 / 180.0;
    const double cx = std::cos(deg.x * k), sx = std::sin(deg.x * k);
    const double cy = std::cos(deg.y * k), sy = std::sin(deg.y * k);
    const double cz = std::cos(deg.z * k), sz = std::sin(deg.z * k);
    const double rx[3][3] = {{1, 0, 0}, {0, cx, -sx}, {0, sx, cx}};
    const double ry[3][3] = {{cy, 0, sy}, {0, 1, 0}, {-sy, 0, cy}};
    const double rz[3][3] = {{cz, -sz, 0}, {sz, cz, 0}, {0, 0, 1}};
    double yx[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            yx[i][j] = 0;
            for (int k2 = 0; k2 < 3; ++k2) yx[i][j] += ry[i][k2] * rx[k2][j];
        }
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            r[i][j] = 0;
            for (int k2 = 0; k2 < 3; ++k2) r[i][j] += rz[i][k2] * yx[k2][j];
        }
}
}  // namespace detail

/// The Shape of `d`: its kind's parameters and the world-to-object map of the inverse of
/// p' = R (scale ⊙ p) + position. Returns the kind's complaint about its keys (nullptr when
/// they are fine); `out` is then unusable.
inline const char* make_shape(const ShapeDesc& d, Shape& out) {
    out = Shape{};
    out.kind = d.kind;
    out.color = d.color;
    out.material = d.material;
    const char* error = nullptr;
    switch (d.kind) {
#define GPURT_SHAPE_MAKE(name, Type) \
    case k_shape_kind_##name: error = Type::make(d, out); break;
        GPURT_SHAPE_TABLE(GPURT_SHAPE_MAKE)
#undef GPURT_SHAPE_MAKE
        default: return "unknown primitive kind";
    }
    if (error) return error;
    double r[3][3];
    detail::shape_rotation(d.rotation_deg, r);
    // M = diag(1/scale) Rᵀ, w = −M position
    for (int i = 0; i < 3; ++i) {
        const double inv_s = 1.0 / component(d.scale, i);
        double m[3];
        for (int j = 0; j < 3; ++j) m[j] = r[j][i] * inv_s;
        const double w = -(m[0] * d.position.x + m[1] * d.position.y + m[2] * d.position.z);
        out.to_object[i] =
            Vec4(static_cast<float>(m[0]), static_cast<float>(m[1]), static_cast<float>(m[2]), static_cast<float>(w));
    }
    return nullptr;
}

/// World point of object-space point q: the inverse of the world-to-object map, by the
/// adjugate in double (ShapeFrame). Host-only.
inline Vec3 shape_to_world_point(const Shape& s, const Vec3& q) { return ShapeFrame(s).point(q); }

/// World-space box of a primitive (not a CSG object): its kind's `bounds` through the
/// shape's frame (the tight box of the turned and scaled surface, not the box of its object
/// box's corners); infinite when the primitive is unbounded.
inline Aabb shape_world_bounds(const Shape& s) {
    const ShapeFrame f(s);
    Aabb b = Aabb::empty();
    switch (s.kind) {
#define GPURT_SHAPE_BOUNDS(name, Type) \
    case k_shape_kind_##name: b = Type::bounds(s, f); break;
        GPURT_SHAPE_TABLE(GPURT_SHAPE_BOUNDS)
#undef GPURT_SHAPE_BOUNDS
        default: break;
    }
    const Vec3 e = b.extent();
    if (!(std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.z)))
        return Aabb{Vec3(-infinity_f()), Vec3(infinity_f())};
    // slack for the rounding of the map and of the box (the surface is not rounded so)
    const Vec3 pad = 1e-5f * (b.hi - b.lo) + Vec3(1e-30f);
    return Aabb{b.lo - pad, b.hi + pad};
}

}  // namespace gpurt
