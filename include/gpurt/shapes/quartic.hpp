#pragma once
/// \file shapes/quartic.hpp
/// Real roots of a polynomial of degree ≤ 4 inside an interval, by isolation rather than by
/// the closed-form (Ferrari) formulas, which lose all digits near a double root (a grazing
/// ray): the roots of the derivative split the interval into pieces where the polynomial is
/// monotone, and each piece with a sign change holds one root, found by safeguarded Newton
/// (Newton steps kept inside the shrinking bracket, else bisection). The derivative's roots
/// come the same way from its own derivative, down to a quadratic. In double precision on
/// the host and the device alike; no recursion, fixed-size arrays.
#include "gpurt/config.hpp"

// Loops kept as loops on the GPU: unrolled, the solver's state would sit in registers that every
// kernel reaching a shape test then reserves.
#if defined(__CUDA_ARCH__)  // the device pass only: the host compiler knows no such pragma
#define GPURT_NO_UNROLL _Pragma("unroll 1")
#else
#define GPURT_NO_UNROLL
#endif

namespace gpurt {

GPURT_HD GPURT_INLINE double sqrt_d(double x) {
#if GPURT_DEVICE_CODE
    return ::sqrt(x);
#else
    return __builtin_sqrt(x);
#endif
}

/// The k-th derivative of c[0] + c[1] x + ... + c[n] x^n at x (k = 0: the value), by Horner
/// over c[i] i!/(i−k)!: no coefficient rows are stored, so the solver's state is a handful of
/// doubles (it runs inside the GPU's shape call, whose registers every kernel pays for).
GPURT_HD GPURT_INLINE double poly_eval(const double* c, int n, int k, double x) {
    double v = 0.0;
GPURT_NO_UNROLL
    for (int i = n; i >= k; --i) {
        double f = c[i];
        for (int j = 0; j < k; ++j) f *= static_cast<double>(i - j);
        v = v * x + f;
    }
    return v;
}

/// The root in [a, b] of the k-th derivative of c (degree n), where it is monotone and its
/// values at a and b differ in sign or one is 0. Converges to |bracket| ≤ 1e-12 (b − a) or 64
/// steps.
GPURT_HD GPURT_INLINE double poly_bracketed_root(const double* c, int n, int k, double a, double b) {
    double fa = poly_eval(c, n, k, a);
    if (fa == 0.0) return a;
    if (poly_eval(c, n, k, b) == 0.0) return b;
    const double tol = 1e-12 * (b - a);
    double x = 0.5 * (a + b);
GPURT_NO_UNROLL
    for (int it = 0; it < 64; ++it) {
        const double f = poly_eval(c, n, k, x);
        if (f == 0.0) return x;
        if ((f < 0.0) == (fa < 0.0)) {
            a = x;
            fa = f;
        } else {
            b = x;
        }
        if (b - a <= tol) break;
        const double df = poly_eval(c, n, k + 1, x);
        double next = df != 0.0 ? x - f / df : a;
        if (!(next > a && next < b)) next = 0.5 * (a + b);  // Newton left the bracket: bisect
        x = next;
    }
    return x;
}

/// Writes the real roots of c (degree n ≤ 4, c[n] != 0) in [lo, hi] to roots in ascending
/// order; returns how many. A double root (the polynomial touches 0 at a local extremum)
/// gives one root when the extremum is exactly 0, none when it stays on one side.
GPURT_HD GPURT_INLINE int poly_roots_in(const double* c, int n, double lo, double hi, double* roots) {
    // From the linear (n−1)-th derivative up to c itself: the roots of the k+1-th derivative
    // split [lo, hi] into pieces where the k-th is monotone; each sign change holds one root.
    int count = 0;  // roots[0 .. count): those of the derivative one order up
GPURT_NO_UNROLL
    for (int k = n - 1; k >= 0; --k) {
        double found[4];
        int nf = 0;
        double a = lo;
GPURT_NO_UNROLL
        for (int j = 0; j <= count; ++j) {
            const double b = j < count ? roots[j] : hi;
            if (b > a || (j == count && b >= a)) {
                const double fa = poly_eval(c, n, k, a), fb = poly_eval(c, n, k, b);
                if ((fa <= 0.0 && fb >= 0.0) || (fa >= 0.0 && fb <= 0.0)) {
                    const double x = poly_bracketed_root(c, n, k, a, b);
                    if (nf == 0 || x > found[nf - 1]) found[nf++] = x;  // a root on a split point once
                }
            }
            a = b > a ? b : a;
        }
GPURT_NO_UNROLL
        for (int i = 0; i < nf; ++i) roots[i] = found[i];
        count = nf;
    }
    return count;
}

}  // namespace gpurt
