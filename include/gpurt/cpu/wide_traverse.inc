// cpu/wide_traverse.inc: the wide BVH's traversal, included by cpu/wide_bvh.hpp once per
// instruction set with GPURT_WIDE_ISA (0 scalar, 1 SSE, 2 AVX2) and GPURT_WIDE_NS (the
// namespace of that copy) defined; the AVX2 copy is compiled under `#pragma GCC target`.
// Not a header of its own (no include guard, on purpose: it is meant to be included thrice).

namespace gpurt {
namespace GPURT_WIDE_NS {

/// Per-ray constants: the slab test's reciprocals, the watertight test's shear, and which
/// box row (low or high plane) each axis enters through.
struct WideRay {
    Ray ray;
    RayInv inv;
    WatertightRay w;
    int near_row[3], far_row[3];
    float o_perm[3];  ///< the origin's components kx, ky, kz of the watertight frame
};

inline WideRay make_wide_ray(const Ray& ray) {
    WideRay r;
    r.ray = ray;
    r.inv = make_ray_inv(ray);
    r.w = make_watertight_ray(ray.dir);
    for (int a = 0; a < 3; ++a) {
        // inv_dir is never 0 or NaN (make_ray_inv), so for inv ≥ 0 the low plane's distance is
        // the smaller and min/max of the binary slab test pick exactly these two.
        const bool neg = r.inv.inv_dir[a] < 0.0f;
        r.near_row[a] = a * 2 + (neg ? 1 : 0);
        r.far_row[a] = a * 2 + (neg ? 0 : 1);
    }
    r.o_perm[0] = component(ray.origin, r.w.kx);
    r.o_perm[1] = component(ray.origin, r.w.ky);
    r.o_perm[2] = component(ray.origin, r.w.kz);
    return r;
}

/// Slab test of intersect_aabb on all eight children at once, in its operations and order
/// (the same boxes enter): bit i is set when child i is entered within [t_min, t_max] at a
/// distance ≤ t_max (the binary traversal's condition to go on), dist[i] its entry distance.
inline std::uint32_t box_test(const WideNode& n, const WideRay& r, float t_max, float* dist) {
#if GPURT_WIDE_ISA == 0
    std::uint32_t m = 0;
    for (int i = 0; i < k_wide; ++i) {
        const float tnx = (n.box[r.near_row[0]][i] - r.inv.origin.x) * r.inv.inv_dir.x;
        const float tfx = (n.box[r.far_row[0]][i] - r.inv.origin.x) * r.inv.inv_dir.x;
        const float tny = (n.box[r.near_row[1]][i] - r.inv.origin.y) * r.inv.inv_dir.y;
        const float tfy = (n.box[r.far_row[1]][i] - r.inv.origin.y) * r.inv.inv_dir.y;
        const float tnz = (n.box[r.near_row[2]][i] - r.inv.origin.z) * r.inv.inv_dir.z;
        const float tfz = (n.box[r.far_row[2]][i] - r.inv.origin.z) * r.inv.inv_dir.z;
        const float t0 = max_f(max_f(tnx, tny), max_f(tnz, r.ray.t_min));
        const float t1 = min_f(min_f(tfx, tfy), min_f(tfz, t_max));
        dist[i] = t0;
        if (t0 <= t1 * 1.00000048f && t0 <= t_max) m |= 1u << i;
    }
    return m;
#elif GPURT_WIDE_ISA == 1
    const __m128 ox = _mm_set1_ps(r.inv.origin.x), oy = _mm_set1_ps(r.inv.origin.y), oz = _mm_set1_ps(r.inv.origin.z);
    const __m128 ix = _mm_set1_ps(r.inv.inv_dir.x), iy = _mm_set1_ps(r.inv.inv_dir.y),
                 iz = _mm_set1_ps(r.inv.inv_dir.z);
    const __m128 tmin = _mm_set1_ps(r.ray.t_min), tmax = _mm_set1_ps(t_max), grow = _mm_set1_ps(1.00000048f);
    std::uint32_t m = 0;
    for (int h = 0; h < k_wide; h += 4) {
        const __m128 tnx = _mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(&n.box[r.near_row[0]][h]), ox), ix);
        const __m128 tfx = _mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(&n.box[r.far_row[0]][h]), ox), ix);
        const __m128 tny = _mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(&n.box[r.near_row[1]][h]), oy), iy);
        const __m128 tfy = _mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(&n.box[r.far_row[1]][h]), oy), iy);
        const __m128 tnz = _mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(&n.box[r.near_row[2]][h]), oz), iz);
        const __m128 tfz = _mm_mul_ps(_mm_sub_ps(_mm_loadu_ps(&n.box[r.far_row[2]][h]), oz), iz);
        // _mm_max_ps(a, b) is a > b ? a : b and _mm_min_ps(a, b) is a < b ? a : b: max_f and min_f.
        const __m128 t0 = _mm_max_ps(_mm_max_ps(tnx, tny), _mm_max_ps(tnz, tmin));
        const __m128 t1 = _mm_min_ps(_mm_min_ps(tfx, tfy), _mm_min_ps(tfz, tmax));
        _mm_storeu_ps(dist + h, t0);
        const __m128 in = _mm_and_ps(_mm_cmple_ps(t0, _mm_mul_ps(t1, grow)), _mm_cmple_ps(t0, tmax));
        m |= static_cast<std::uint32_t>(_mm_movemask_ps(in)) << h;
    }
    return m;
#else
    const __m256 ox = _mm256_set1_ps(r.inv.origin.x), oy = _mm256_set1_ps(r.inv.origin.y),
                 oz = _mm256_set1_ps(r.inv.origin.z);
    const __m256 ix = _mm256_set1_ps(r.inv.inv_dir.x), iy = _mm256_set1_ps(r.inv.inv_dir.y),
                 iz = _mm256_set1_ps(r.inv.inv_dir.z);
    const __m256 tmin = _mm256_set1_ps(r.ray.t_min), tmax = _mm256_set1_ps(t_max), grow = _mm256_set1_ps(1.00000048f);
    const __m256 tnx = _mm256_mul_ps(_mm256_sub_ps(_mm256_loadu_ps(n.box[r.near_row[0]]), ox), ix);
    const __m256 tfx = _mm256_mul_ps(_mm256_sub_ps(_mm256_loadu_ps(n.box[r.far_row[0]]), ox), ix);
    const __m256 tny = _mm256_mul_ps(_mm256_sub_ps(_mm256_loadu_ps(n.box[r.near_row[1]]), oy), iy);
    const __m256 tfy = _mm256_mul_ps(_mm256_sub_ps(_mm256_loadu_ps(n.box[r.far_row[1]]), oy), iy);
    const __m256 tnz = _mm256_mul_ps(_mm256_sub_ps(_mm256_loadu_ps(n.box[r.near_row[2]]), oz), iz);
    const __m256 tfz = _mm256_mul_ps(_mm256_sub_ps(_mm256_loadu_ps(n.box[r.far_row[2]]), oz), iz);
    const __m256 t0 = _mm256_max_ps(_mm256_max_ps(tnx, tny), _mm256_max_ps(tnz, tmin));
    const __m256 t1 = _mm256_min_ps(_mm256_min_ps(tfx, tfy), _mm256_min_ps(tfz, tmax));
    _mm256_storeu_ps(dist, t0);
    const __m256 in =
        _mm256_and_ps(_mm256_cmp_ps(t0, _mm256_mul_ps(t1, grow), _CMP_LE_OQ), _mm256_cmp_ps(t0, tmax, _CMP_LE_OQ));
    return static_cast<std::uint32_t>(_mm256_movemask_ps(in));
#endif
}

/// The watertight test (triangle.hpp) of a block's triangle lanes against t_min < t < t_max.
/// Returns the lanes that hit, their t in t_out (written only where some lane may hit);
/// `scalar` gets the triangle lanes this test leaves to the scalar one (an edge function
/// exactly zero: it redoes them in double).
inline std::uint32_t block_test(const LeafBlock& b, const WideRay& r, float t_max, float* t_out,
                                std::uint32_t& scalar) {
#if GPURT_WIDE_ISA == 0
    (void)r;
    (void)t_max;
    (void)t_out;
    scalar = b.triangle_mask;  // the scalar copy is the scalar test, lane by lane
    return 0;
#else
    const WatertightRay& w = r.w;
    const __m128 ox = _mm_set1_ps(r.o_perm[0]), oy = _mm_set1_ps(r.o_perm[1]), oz = _mm_set1_ps(r.o_perm[2]);
    const __m128 sx = _mm_set1_ps(w.sx), sy = _mm_set1_ps(w.sy), sz = _mm_set1_ps(w.sz);
    // The vertex relative to the origin in the sheared frame, as watertight_edges computes it.
    auto shear = [&](int vertex, __m128& x, __m128& y, __m128& z) {
        const __m128 pz = _mm_sub_ps(_mm_loadu_ps(b.v[vertex * 3 + w.kz]), oz);
        const __m128 px = _mm_sub_ps(_mm_loadu_ps(b.v[vertex * 3 + w.kx]), ox);
        const __m128 py = _mm_sub_ps(_mm_loadu_ps(b.v[vertex * 3 + w.ky]), oy);
        x = _mm_sub_ps(px, _mm_mul_ps(sx, pz));
        y = _mm_sub_ps(py, _mm_mul_ps(sy, pz));
        z = pz;
    };
    __m128 ax, ay, az, bx, by, bz, cx, cy, cz;
    shear(0, ax, ay, az);
    shear(1, bx, by, bz);
    shear(2, cx, cy, cz);
    const __m128 u = _mm_sub_ps(_mm_mul_ps(cx, by), _mm_mul_ps(cy, bx));
    const __m128 v = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
    const __m128 e = _mm_sub_ps(_mm_mul_ps(bx, ay), _mm_mul_ps(by, ax));
    const __m128 zero = _mm_setzero_ps();
    const __m128 on_edge = _mm_or_ps(_mm_or_ps(_mm_cmpeq_ps(u, zero), _mm_cmpeq_ps(v, zero)), _mm_cmpeq_ps(e, zero));
    const __m128 neg = _mm_or_ps(_mm_or_ps(_mm_cmplt_ps(u, zero), _mm_cmplt_ps(v, zero)), _mm_cmplt_ps(e, zero));
    const __m128 pos = _mm_or_ps(_mm_or_ps(_mm_cmpgt_ps(u, zero), _mm_cmpgt_ps(v, zero)), _mm_cmpgt_ps(e, zero));
    // Most blocks a ray reaches miss with every lane: leave before the division.
    const std::uint32_t edge = static_cast<std::uint32_t>(_mm_movemask_ps(on_edge)) & b.triangle_mask;
    scalar = edge;
    const std::uint32_t inside = ~static_cast<std::uint32_t>(_mm_movemask_ps(_mm_and_ps(neg, pos)));
    if ((inside & b.triangle_mask & ~edge) == 0) return 0;
    const __m128 det = _mm_add_ps(_mm_add_ps(u, v), e);
    const __m128 t_scaled =
        _mm_mul_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(u, az), _mm_mul_ps(v, bz)), _mm_mul_ps(e, cz)), sz);
    const __m128 t = _mm_div_ps(t_scaled, det);  // lanes with det == 0 are refused below
    __m128 ok = _mm_andnot_ps(_mm_and_ps(neg, pos), _mm_cmpneq_ps(det, zero));
    ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmpgt_ps(t, _mm_set1_ps(r.ray.t_min)), _mm_cmplt_ps(t, _mm_set1_ps(t_max))));
    _mm_storeu_ps(t_out, t);
    return static_cast<std::uint32_t>(_mm_movemask_ps(ok)) & b.triangle_mask & ~edge;
#endif
}

/// Visits the leaves `ray` reaches, nearest child first: `leaf(first_block, block_count)`
/// may lower t_max (it holds the bound by reference) and returns false to stop at once.
/// `Ordered` false (any-hit queries, where the bound never shrinks) skips the sorting:
/// children go on the stack in their node order.
template <bool Ordered, class LeafFn>
inline void walk(const WideBvh& wb, const WideRay& r, float& t_max, LeafFn&& leaf) {
    struct Entry {
        std::int32_t child;
        std::uint32_t count;
        float dist;
    };
    // Each wide level pushes at most seven entries; build_wide_bvh bounds the depth.
    Entry stack[k_bvh_max_depth * (k_wide - 1) + 1];
    int top = 0;
    Entry cur{0, 0, 0.0f};
    const WideNode* nodes = wb.nodes.data();
    for (;;) {
        if (cur.count == 0) {
            alignas(32) float dist[k_wide];
            const WideNode& n = nodes[cur.child];
            std::uint32_t m = box_test(n, r, t_max, dist);
            if (m != 0) {
                int i = lowest_bit(m);
                m &= m - 1;
                if (m == 0) {  // one child: no sorting, no stack
                    cur = Entry{n.child[i], n.count[i], dist[i]};
                    continue;
                }
                if (!Ordered) {
                    stack[top++] = Entry{n.child[i], n.count[i], dist[i]};
                    while (m != 0) {
                        const int j = lowest_bit(m);
                        m &= m - 1;
                        stack[top++] = Entry{n.child[j], n.count[j], dist[j]};
                    }
                    cur = stack[--top];
                    continue;
                }
                Entry e[k_wide];
                int k = 0;
                e[k++] = Entry{n.child[i], n.count[i], dist[i]};
                while (m != 0) {
                    i = lowest_bit(m);
                    m &= m - 1;
                    // Insertion by distance: at most eight entries.
                    const Entry x{n.child[i], n.count[i], dist[i]};
                    int j = k++;
                    while (j > 0 && e[j - 1].dist > x.dist) {
                        e[j] = e[j - 1];
                        --j;
                    }
                    e[j] = x;
                }
                for (int j = k - 1; j >= 1; --j) stack[top++] = e[j];  // the farthest deepest
                cur = e[0];
                continue;
            }
        } else if (!leaf(cur.child, cur.count)) {
            return;
        }
        // Entries pushed before t_max shrank may now lie beyond it.
        for (;;) {
            if (top == 0) return;
            cur = stack[--top];
            if (cur.dist <= t_max) break;
        }
    }
}

inline Hit closest(const HostTraversal& self, const SceneView& scene, const Ray& ray) {
    const WideBvh& wb = static_cast<const WideBvh&>(self);
    const WideRay r = make_wide_ray(ray);
    Hit best = no_hit(ray.t_max);
    float t_max = ray.t_max;
    walk<true>(wb, r, t_max, [&](std::int32_t first, std::uint32_t count) {
        for (std::uint32_t k = 0; k < count; ++k) {
            const LeafBlock& b = wb.blocks[static_cast<std::size_t>(first) + k];
            alignas(16) float t[k_block_lanes];
            std::uint32_t scalar = 0;
            const std::uint32_t simd = block_test(b, r, t_max, t, scalar);
            // Lanes in leaf order, each kept if nearer than the best so far: the binary
            // traversal's loop over the leaf, so ties within a leaf go the same way.
            std::uint32_t lanes = simd | scalar | b.sphere_mask;
            while (lanes != 0) {
                const int l = lowest_bit(lanes);
                lanes &= lanes - 1;
                if (simd >> l & 1u) {
                    if (t[l] < t_max) {
                        best = Hit{t[l], b.prim[l]};
                        t_max = t[l];
                    }
                    continue;
                }
                Ray rr = ray;
                rr.t_max = t_max;
                float tl;
                if (intersect_leaf_prim(scene.bvh.leaf_prims[b.slot + l], rr, r.w, tl)) {
                    best = Hit{tl, b.prim[l]};
                    t_max = tl;
                }
            }
        }
        return true;
    });
    return best;
}

inline bool occluded(const HostTraversal& self, const SceneView& scene, const Ray& ray) {
    const WideBvh& wb = static_cast<const WideBvh&>(self);
    const WideRay r = make_wide_ray(ray);
    float t_max = ray.t_max;
    bool hit = false;
    walk<false>(wb, r, t_max, [&](std::int32_t first, std::uint32_t count) {
        for (std::uint32_t k = 0; k < count; ++k) {
            const LeafBlock& b = wb.blocks[static_cast<std::size_t>(first) + k];
            alignas(16) float t[k_block_lanes];
            std::uint32_t scalar = 0;
            if (block_test(b, r, ray.t_max, t, scalar) != 0) {
                hit = true;
                return false;
            }
            std::uint32_t lanes = scalar | b.sphere_mask;
            while (lanes != 0) {
                const int l = lowest_bit(lanes);
                lanes &= lanes - 1;
                float tl;
                if (intersect_leaf_prim(scene.bvh.leaf_prims[b.slot + l], ray, r.w, tl)) {
                    hit = true;
                    return false;
                }
            }
        }
        return true;
    });
    return hit;
}

inline float transmittance(const HostTraversal& self, const SceneView& scene, const Ray& ray) {
    const WideBvh& wb = static_cast<const WideBvh&>(self);
    const WideRay r = make_wide_ray(ray);
    float t_max = ray.t_max;
    float through = 1.0f;
    walk<false>(wb, r, t_max, [&](std::int32_t first, std::uint32_t count) {
        for (std::uint32_t k = 0; k < count; ++k) {
            const LeafBlock& b = wb.blocks[static_cast<std::size_t>(first) + k];
            alignas(16) float t[k_block_lanes];
            std::uint32_t scalar = 0;
            const std::uint32_t simd = block_test(b, r, ray.t_max, t, scalar);
            std::uint32_t lanes = simd | scalar | b.sphere_mask;
            while (lanes != 0) {
                const int l = lowest_bit(lanes);
                lanes &= lanes - 1;
                int n = 1;
                if (!(simd >> l & 1u)) {
                    const LeafPrim& p = scene.bvh.leaf_prims[b.slot + l];
                    float tl;
                    n = p.radius > 0.0f ? sphere_crossings(ray, p.a, p.radius)
                                        : (intersect_triangle(ray, r.w, p.a, p.b, p.c, tl) ? 1 : 0);
                }
                if (n == 0) continue;
                const float tau = prim_transparency(scene, b.prim[l]);
                through *= n == 2 ? tau * tau : tau;
                if (!(through > 0.0f)) return false;
            }
        }
        return true;
    });
    return through > 0.0f ? through : 0.0f;
}

}  // namespace GPURT_WIDE_NS
}  // namespace gpurt
