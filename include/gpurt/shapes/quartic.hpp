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

namespace gpurt {

GPURT_HD GPURT_INLINE double sqrt_d(double x) {
#if GPURT_DEVICE_CODE
    return ::sqrt(x);
#else
    return __builtin_sqrt(x);
#endif
}

/// c[0] + c[1] x + ... + c[n] x^n.
GPURT_HD GPURT_INLINE double poly_eval(const double* c, int n, double x) {
    double v = c[n];
    for (int i = n - 1; i >= 0; --i) v = v * x + c[i];
    return v;
}

/// The root of c (degree n) in [a, b], where c(a) and c(b) differ in sign or one is 0, and c
/// is monotone. Converges to |bracket| ≤ 1e-12 (b − a) or 64 steps.
GPURT_HD GPURT_INLINE double poly_bracketed_root(const double* c, int n, double a, double b) {
    double fa = poly_eval(c, n, a);
    if (fa == 0.0) return a;
    const double fb = poly_eval(c, n, b);
    if (fb == 0.0) return b;
    double dc[4];
    for (int i = 1; i <= n; ++i) dc[i - 1] = c[i] * i;
    const double tol = 1e-12 * (b - a);
    double x = 0.5 * (a + b);
    for (int it = 0; it < 64; ++it) {
        const double f = poly_eval(c, n, x);
        if (f == 0.0) return x;
        if ((f < 0.0) == (fa < 0.0)) {
            a = x;
            fa = f;
        } else {
            b = x;
        }
        if (b - a <= tol) break;
        const double df = poly_eval(dc, n - 1, x);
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
    // Degrees 1..n: coefficient rows of c^(n−k), k = derivative order, scaled by k!/... (kept exact).
    double rows[5][5];
    for (int i = 0; i <= n; ++i) rows[n][i] = c[i];
    for (int deg = n - 1; deg >= 1; --deg)
        for (int i = 0; i <= deg; ++i) rows[deg][i] = rows[deg + 1][i + 1] * (i + 1);
    // Roots of the linear derivative row, then climb: the roots of row deg−1 split row deg.
    double crit[4];
    int ncrit = 0;
    for (int deg = 1; deg <= n; ++deg) {
        double found[4];
        int nf = 0;
        double a = lo;
        for (int k = 0; k <= ncrit; ++k) {
            const double b = k < ncrit ? crit[k] : hi;
            if (b > a || (k == ncrit && b >= a)) {
                const double fa = poly_eval(rows[deg], deg, a), fb = poly_eval(rows[deg], deg, b);
                if ((fa <= 0.0 && fb >= 0.0) || (fa >= 0.0 && fb <= 0.0)) {
                    const double x = poly_bracketed_root(rows[deg], deg, a, b);
                    if (nf == 0 || x > found[nf - 1]) found[nf++] = x;  // a root on a split point once
                }
            }
            a = b > a ? b : a;
        }
        for (int i = 0; i < nf; ++i) crit[i] = found[i];
        ncrit = nf;
    }
    for (int i = 0; i < ncrit; ++i) roots[i] = crit[i];
    return ncrit;
}

}  // namespace gpurt
