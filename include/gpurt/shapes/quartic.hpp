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

/// Coefficient of x^i in the k-th derivative of c: c[i + k] (i + k)!/i!.
GPURT_HD GPURT_INLINE double poly_derivative_coef(const double* c, int k, int i) {
    double f = c[i + k];
    GPURT_NO_UNROLL
    for (int j = 1; j <= k; ++j) f *= static_cast<double>(i + j);
    return f;
}

/// The k-th derivative of c[0] + c[1] x + ... + c[n] x^n at x (f) and its slope (df), by one
/// Horner pass over c[i] i!/(i−k)!: no coefficient rows are stored, so the solver's state is a
/// handful of doubles.
GPURT_HD GPURT_INLINE void poly_eval(const double* c, int n, int k, double x, double& f, double& df) {
    f = 0.0;
    df = 0.0;
    GPURT_NO_UNROLL
    for (int i = n - k; i >= 0; --i) {
        df = df * x + f;
        f = f * x + poly_derivative_coef(c, k, i);
    }
}

/// The k-th derivative of c at x.
GPURT_HD GPURT_INLINE double poly_value(const double* c, int n, int k, double x) {
    double f, df;
    poly_eval(c, n, k, x, f, df);
    return f;
}

/// The root in [a, b] of the k-th derivative of c (degree n), where it is monotone and its
/// values at a and b differ in sign or one is 0 (fa is its value at a). Safeguarded Newton:
/// converges to |bracket| ≤ 1e-12 (b − a), a Newton step below that, or 64 steps.
GPURT_HD GPURT_INLINE double poly_bracketed_root(const double* c, int n, int k, double a, double b, double fa) {
    if (fa == 0.0) return a;
    const double tol = 1e-12 * (b - a);
    double x = 0.5 * (a + b);
    GPURT_NO_UNROLL
    for (int it = 0; it < 64; ++it) {
        double f, df;
        poly_eval(c, n, k, x, f, df);
        if (f == 0.0) return x;
        if ((f < 0.0) == (fa < 0.0)) {
            a = x;
            fa = f;
        } else {
            b = x;
        }
        if (b - a <= tol) break;
        double next = df != 0.0 ? x - f / df : a;
        if (!(next > a && next < b)) {
            next = 0.5 * (a + b);  // Newton left the bracket: bisect
        } else if ((next > x ? next - x : x - next) <= tol) {
            return next;  // converged
        }
        x = next;
    }
    return x;
}

/// Writes the real roots of c (degree 1 ≤ n ≤ 4, c[n] != 0) in [lo, hi] to roots in ascending
/// order, at most `max_roots` of them (the first ones: a nearest hit needs one); returns how
/// many. A double root (the polynomial touches 0 at a local extremum) gives one root when the
/// extremum is exactly 0, none when it stays on one side.
GPURT_HD GPURT_INLINE int poly_roots_in(const double* c, int n, double lo, double hi, double* roots,
                                        int max_roots = 4) {
    // From the linear (n−1)-th derivative up to c itself: the roots of the k+1-th derivative
    // split [lo, hi] into pieces where the k-th is monotone; each sign change holds one root.
    // The two lowest levels, linear and quadratic, are solved in closed form (their roots only
    // split the next level's interval); the others by isolation.
    int count = 0;  // roots[0 .. count): those of the derivative one order up
    {
        const double x = -poly_derivative_coef(c, n - 1, 0) / poly_derivative_coef(c, n - 1, 1);
        if (x >= lo && x <= hi) roots[count++] = x;
    }
    if (n == 1) return count < max_roots ? count : max_roots;
    {
        const double qa = poly_derivative_coef(c, n - 2, 2), qb = poly_derivative_coef(c, n - 2, 1),
                     qc = poly_derivative_coef(c, n - 2, 0);
        const double disc = qb * qb - 4.0 * qa * qc;
        count = 0;
        if (disc >= 0.0) {
            const double root = sqrt_d(disc);
            const double q = qb < 0.0 ? -0.5 * (qb - root) : -0.5 * (qb + root);
            double r0 = q != 0.0 ? q / qa : 0.0, r1 = q != 0.0 ? qc / q : 0.0;
            if (r0 > r1) {
                const double x = r0;
                r0 = r1;
                r1 = x;
            }
            if (r0 >= lo && r0 <= hi) roots[count++] = r0;
            if (r1 > r0 && r1 >= lo && r1 <= hi) roots[count++] = r1;
        }
        if (n == 2) return count < max_roots ? count : max_roots;
    }
    GPURT_NO_UNROLL
    for (int k = n - 3; k >= 0; --k) {
        double found[4];
        int nf = 0;
        const int limit = k == 0 ? max_roots : 4;
        double a = lo, fa = poly_value(c, n, k, lo);
        GPURT_NO_UNROLL
        for (int j = 0; j <= count && nf < limit; ++j) {
            const double b = j < count ? roots[j] : hi;
            if (b > a || (j == count && b >= a)) {
                const double fb = poly_value(c, n, k, b);
                if ((fa <= 0.0 && fb >= 0.0) || (fa >= 0.0 && fb <= 0.0)) {
                    const double x = fb == 0.0 && fa != 0.0 ? b : poly_bracketed_root(c, n, k, a, b, fa);
                    if (nf == 0 || x > found[nf - 1]) found[nf++] = x;  // a root on a split point once
                }
                a = b;
                fa = fb;
            }
        }
        GPURT_NO_UNROLL
        for (int i = 0; i < nf; ++i) roots[i] = found[i];
        count = nf;
    }
    return count;
}

}  // namespace gpurt
