#pragma once
/// \file shapes/quartic.hpp
/// Real roots of a monic quartic x⁴ + c₃x³ + c₂x² + c₁x + c₀ inside an interval, in ascending
/// order and one at a time, by isolation rather than by the closed-form (Ferrari) formulas,
/// which lose all digits near a double root (a grazing ray). The roots of the derivative (a
/// cubic) split the interval into pieces where the quartic is monotone, and each piece with a
/// sign change holds one root; the cubic's roots come the same way from the roots of its own
/// derivative, a quadratic solved in closed form. Each root is found by safeguarded Newton
/// (steps kept inside the shrinking bracket, else bisection). The walk is lazy: it goes from
/// the left end and finds a root of the cubic only when it needs the next piece, so the first
/// root of the quartic (a nearest hit) costs the cubic's roots left of it and one root solve,
/// not all of them. One template for float and double, on the host and the device alike; no
/// recursion.
#include "gpurt/config.hpp"
#include "gpurt/math.hpp"

namespace gpurt {

GPURT_HD GPURT_INLINE double sqrt_any(double x) {
#if GPURT_DEVICE_CODE
    return ::sqrt(x);
#else
    return __builtin_sqrt(x);
#endif
}

GPURT_HD GPURT_INLINE float sqrt_any(float x) { return sqrt_f(x); }

/// Bracket width, relative to the interval searched, at which a root counts as found.
template <class T>
struct QuarticTolerance;
template <>
struct QuarticTolerance<double> {
    static constexpr double relative = 1e-12;
};
template <>
struct QuarticTolerance<float> {
    static constexpr float relative = 2e-6f;
};

/// The root in [a, b] of a function that is monotone there, whose values at a (fa) and b
/// differ in sign or one is 0: eval(x, f, df) gives the value and slope at x. Safeguarded
/// Newton: stops at a bracket of at most QuarticTolerance (b − a), a Newton step below that,
/// when no number is left between the bracket's ends, or after 64 steps.
template <class T, class Eval>
GPURT_HD GPURT_INLINE T bracketed_root(const Eval& eval, T a, T b, T fa) {
    if (fa == T(0)) return a;
    const T tol = QuarticTolerance<T>::relative * (b - a);
    T x = T(0.5) * (a + b);
#if defined(__CUDA_ARCH__)
#pragma unroll 1
#endif
    for (int it = 0; it < 64; ++it) {
        T f, df;
        eval(x, f, df);
        if (f == T(0)) return x;
        if ((f < T(0)) == (fa < T(0))) {
            a = x;
            fa = f;
        } else {
            b = x;
        }
        if (b - a <= tol) break;
        T next = df != T(0) ? x - f / df : a;
        if (!(next > a && next < b)) {
            next = T(0.5) * (a + b);             // Newton left the bracket: bisect
            if (!(next > a && next < b)) break;  // no number left between a and b
        } else if ((next > x ? next - x : x - next) <= tol) {
            return next;  // converged
        }
        x = next;
    }
    return x;
}

/// A monic quartic x⁴ + c3 x³ + c2 x² + c1 x + c0 and its derivatives.
template <class T>
struct Quartic {
    T c0, c1, c2, c3;
    GPURT_HD T value(T x) const { return (((x + c3) * x + c2) * x + c1) * x + c0; }
    /// The quartic (f) and its slope (df) at x.
    GPURT_HD void eval(T x, T& f, T& df) const {
        f = value(x);
        df = slope(x);
    }
    GPURT_HD T slope(T x) const { return ((T(4) * x + T(3) * c3) * x + T(2) * c2) * x + c1; }
    GPURT_HD T curvature(T x) const { return (T(12) * x + T(6) * c3) * x + T(2) * c2; }
};

/// Whether a and b lie on different sides of 0 (or one is 0).
template <class T>
GPURT_HD GPURT_INLINE bool sign_change(T a, T b) {
    return (a <= T(0) && b >= T(0)) || (a >= T(0) && b <= T(0));
}

/// Calls on_root(x) for the real roots x of q in [lo, hi] that lie in the window [wlo, whi], in
/// ascending order, until it returns true (found: the walk stops) or the roots run out. Returns
/// whether on_root took one. A double root (the quartic touching 0 at a local extremum) is one
/// root when the extremum is exactly 0 and none when it stays on one side; a root on a split
/// point is reported once.
/// Every root is solved from a bracket that depends on q, lo and hi only, never on the window:
/// a root the window reports is bit for bit the one the whole interval gives, and the window
/// only decides which are reported and saves the pieces that end before wlo or start after
/// whi. So a caller that steps through a surface's crossings one at a time (csg.hpp), asking
/// from a little before the last one, gets that one back exactly and can tell it from the
/// next, however the rounding goes.
template <class T, class OnRoot>
GPURT_HD GPURT_INLINE bool quartic_roots_in(const Quartic<T>& q, T lo, T hi, T wlo, T whi, OnRoot&& on_root) {
    if (!(lo <= hi)) return false;
    if (wlo < lo) wlo = lo;
    if (whi > hi) whi = hi;
    if (!(wlo <= whi)) return false;
    // the cubic q' is monotone between the roots z0 <= z1 of q'' = 12x² + 6c3 x + 2c2
    T z[2] = {hi, hi};
    {
        const T qa = T(12), qb = T(6) * q.c3, qc = T(2) * q.c2;
        const T disc = qb * qb - T(4) * qa * qc;
        if (disc >= T(0)) {
            const T root = sqrt_any(disc);
            const T s = qb < T(0) ? T(-0.5) * (qb - root) : T(-0.5) * (qb + root);
            T r0 = s / qa, r1 = s != T(0) ? qc / s : T(0);
            if (r0 > r1) {
                const T x = r0;
                r0 = r1;
                r1 = x;
            }
            int n = 0;
            if (r0 > lo && r0 < hi) z[n++] = r0;
            if (r1 > r0 && r1 > lo && r1 < hi) z[n++] = r1;
        }
    }
    const auto cubic = [&](T x, T& f, T& df) {
        f = q.slope(x);
        df = q.curvature(x);
    };
    const auto quartic = [&](T x, T& f, T& df) { q.eval(x, f, df); };
    // the cubic's root in its monotone piece [u, v] (slopes gu, gv of the quartic at the ends)
    const auto cubic_root = [&](T u, T v, T gu, T gv) {
        return gv == T(0) && gu != T(0) ? v : bracketed_root<T>(cubic, u, v, gu);
    };
    // the right end of the cubic's monotone piece that starts at u: the next of z, or hi
    const auto next_split = [&](T u) { return z[0] > u ? z[0] : (z[1] > u ? z[1] : hi); };
    T a = lo;                    // left end of the quartic's current monotone piece
    T u = lo, gu = q.slope(lo);  // left end of the cubic's current monotone piece
    if (wlo > lo) {
        // skip the pieces left of the window: a becomes the last root of the cubic below wlo,
        // solved from its own piece (found without solving the ones before it)
        T su = lo, sv = lo, sgu = gu, sgv = gu;
        bool skipped = false;
#if defined(__CUDA_ARCH__)
#pragma unroll 1
#endif
        while (u < wlo) {
            const T v = next_split(u);
            const T gv = q.slope(v);
            if (sign_change(gu, gv)) {
                if (v > wlo && !sign_change(gu, q.slope(wlo))) break;  // its root is in the window
                skipped = true;
                su = u;
                sv = v;
                sgu = gu;
                sgv = gv;
            }
            u = v;
            gu = gv;
        }
        if (skipped) a = cubic_root(su, sv, sgu, sgv);
    }
    T fa = q.value(a);
    T last = lo;
    bool any = false;
#if defined(__CUDA_ARCH__)
#pragma unroll 1
#endif
    for (int piece = 0; piece < 4; ++piece) {
        if (a > whi) break;
        // the right end b of the quartic's piece: the next root of the cubic, or hi
        T b = hi;
#if defined(__CUDA_ARCH__)
#pragma unroll 1
#endif
        while (u < hi) {
            const T v = next_split(u);
            const T gv = q.slope(v);
            if (!sign_change(gu, gv)) {
                u = v;
                gu = gv;
                continue;
            }
            const T w = cubic_root(u, v, gu, gv);
            u = v;
            gu = gv;
            if (w > a) {
                b = w;
                break;
            }
        }
        if (b > a || (b == hi && b >= a)) {
            const T fb = q.value(b);
            // the whole piece's sign change decides, not the window's part: near a graze the
            // quartic's rounding at a window end can say either, and a piece without a root
            // would give its end as one (tests/unit Quartic.WindowChangesNoRoot)
            if (b >= wlo && sign_change(fa, fb)) {
                const T x = fb == T(0) && fa != T(0) ? b : bracketed_root<T>(quartic, a, b, fa);
                if (x > whi) return false;  // and so is every later root
                if ((!any || x > last) && x >= wlo) {
                    any = true;
                    last = x;
                    if (on_root(x)) return true;
                }
            }
            a = b;
            fa = fb;
        }
        if (!(b < hi)) break;
    }
    return false;
}

/// quartic_roots_in over the whole of [lo, hi].
template <class T, class OnRoot>
GPURT_HD GPURT_INLINE bool quartic_roots_in(const Quartic<T>& q, T lo, T hi, OnRoot&& on_root) {
    return quartic_roots_in(q, lo, hi, lo, hi, static_cast<OnRoot&&>(on_root));
}

}  // namespace gpurt
