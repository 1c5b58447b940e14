#pragma once
/// \file csg.hpp
/// Constructive solid geometry (format 1.3 `<CSG>`): union, intersection and difference of
/// closed primitives, nested, evaluated along each ray by classifying the ray's intervals
/// against the tree. A CSG object is a Shape of kind k_shape_kind_csg whose operands (its
/// leaves, in postfix order) are consecutive shapes flagged k_shape_csg_leaf and whose tree is
/// a postfix run of CsgOp codes. The walk keeps one "inside" bit and one next crossing per
/// leaf and a bit stack for the tree: fixed-size arrays, no recursion (host and device alike).
#include "gpurt/load.hpp"
#include "gpurt/shapes/shape_table.hpp"

namespace gpurt {

/// Postfix codes of a CSG tree.
enum CsgOp : std::uint32_t { k_csg_leaf = 0, k_csg_union = 1, k_csg_intersection = 2, k_csg_difference = 3 };

/// Most leaves of one CSG object (one bit each in the walk's mask).
constexpr int k_csg_max_leaves = 32;
/// Deepest nesting of operations (a leaf alone has depth 0); the evaluation stack holds one
/// bit per level plus one.
constexpr int k_csg_max_depth = 16;

/// A CSG root's leaf range, kept in param[0] (exact small integers in floats).
GPURT_HD GPURT_INLINE std::uint32_t csg_leaf_base(const Shape& root) {
    return static_cast<std::uint32_t>(root.param[0].x);
}
GPURT_HD GPURT_INLINE std::uint32_t csg_leaf_count(const Shape& root) {
    return static_cast<std::uint32_t>(root.param[0].y);
}

/// Value of the tree ops[0 .. count) for leaf bits `mask` (bit i: inside leaf i).
GPURT_HD GPURT_INLINE bool csg_eval(const std::uint32_t* ops, std::uint32_t count, std::uint32_t mask) {
    std::uint32_t stack = 0;
    int sp = 0, leaf = 0;
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::uint32_t op = ops[i];
        std::uint32_t bit;
        if (op == k_csg_leaf) {
            bit = (mask >> leaf++) & 1u;
        } else {
            const std::uint32_t b = (stack >> (sp - 1)) & 1u, a = (stack >> (sp - 2)) & 1u;
            sp -= 2;
            bit = op == k_csg_union ? (a | b) : op == k_csg_intersection ? (a & b) : (a & ~b & 1u);
        }
        stack = (stack & ~(1u << sp)) | (bit << sp);
        ++sp;
    }
    return (stack & 1u) != 0;
}

/// Walks `ray` through CSG object `root` from t_min to t_max and calls on_change(t, leaf) at
/// every point where the ray enters or leaves the solid (leaf: the shape index whose surface
/// it is); the callback returns false to stop. Crossings of several leaves at the same t are
/// taken together, so A − A never shows a surface. Returns false only for a malformed tree.
template <class OnChange>
GPURT_HD GPURT_INLINE bool csg_walk(const Shape* shapes, const std::uint32_t* ops, const Shape& root, const Ray& ray,
                                    OnChange&& on_change) {
    const std::uint32_t base = csg_leaf_base(root), n = csg_leaf_count(root);
    if (n > static_cast<std::uint32_t>(k_csg_max_leaves)) return false;
    float next[k_csg_max_leaves];
    std::uint32_t mask = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
        const Shape s = load_readonly(shapes + base + i);
        const ObjectRay r = shape_object_ray(s, ray);
        if (shape_leaf_inside(s, r.o + ray.t_min * r.d)) mask |= 1u << i;
        next[i] = shape_leaf_hit(s, r, ray.t_min, ray.t_max);
    }
    const std::uint32_t* tree = ops + root.first;
    bool state = csg_eval(tree, root.count, mask);
    for (int guard = 0; guard < 8 * k_csg_max_leaves; ++guard) {
        float t = infinity_f();
        std::uint32_t first = n;
        for (std::uint32_t i = 0; i < n; ++i)
            if (next[i] < t) {
                t = next[i];
                first = i;
            }
        if (first == n) return true;
        for (std::uint32_t i = first; i < n; ++i) {
            if (next[i] != t) continue;
            mask ^= 1u << i;
            const Shape s = load_readonly(shapes + base + i);
            next[i] = shape_leaf_hit(s, shape_object_ray(s, ray), t, ray.t_max);
        }
        const bool now = csg_eval(tree, root.count, mask);
        if (now != state) {
            state = now;
            if (!on_change(t, base + first)) return true;
        }
    }
    return true;
}

/// How many times `ray` crosses a primitive's surface in (t_min, t_max) (at most 8 counted).
GPURT_HD GPURT_INLINE int shape_leaf_crossings(const Shape& s, const Ray& ray) {
    const ObjectRay r = shape_object_ray(s, ray);
    int n = 0;
    float lo = ray.t_min;
    for (; n < 8; ++n) {
        const float t = shape_leaf_hit(s, r, lo, ray.t_max);
        if (!(t < infinity_f())) break;
        lo = t;
    }
    return n;
}

/// World box of shape `index` of `shapes` (a CSG object: union of its operands' boxes for a
/// union, their overlap for an intersection, the left operand's for a difference). Host-only.
inline Aabb shape_world_box(const Shape* shapes, const std::uint32_t* ops, std::uint32_t index) {
    const Shape& s = shapes[index];
    if (s.kind != k_shape_kind_csg) return shape_world_bounds(s);
    Aabb stack[k_csg_max_depth + 2];
    int sp = 0;
    std::uint32_t leaf = csg_leaf_base(s);
    for (std::uint32_t i = 0; i < s.count; ++i) {
        const std::uint32_t op = ops[s.first + i];
        if (op == k_csg_leaf) {
            stack[sp++] = shape_world_bounds(shapes[leaf++]);
            continue;
        }
        const Aabb b = stack[--sp];
        Aabb& a = stack[sp - 1];
        if (op == k_csg_union) {
            a.extend(b);
        } else if (op == k_csg_intersection) {
            a.lo = max_v(a.lo, b.lo);
            a.hi = min_v(a.hi, b.hi);
        }
    }
    Aabb r = stack[0];
    if (!(r.lo.x <= r.hi.x && r.lo.y <= r.hi.y && r.lo.z <= r.hi.z)) {  // empty: a point no ray box test misses wrongly
        const Vec3 c = shape_world_bounds(shapes[csg_leaf_base(s)]).center();
        r = Aabb{c, c};
    }
    return r;
}

}  // namespace gpurt
