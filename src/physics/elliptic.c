/*
 * elliptic.c - Carlson's R_F, R_C, R_J, R_D by duplication and the Jacobi functions by the
 * arithmetic-geometric mean (see elliptic.h).
 *
 * Each R_ integral uses the duplication theorem (DLMF 19.26.18-19.26.20): replacing every
 * argument v by (v + lambda)/4, lambda = sqrt(x y) + sqrt(y z) + sqrt(z x), leaves R_F
 * unchanged and R_J, R_D changed by a known elementary term, while the arguments' spread falls
 * by 4 per step; once it is below the threshold Carlson (1995) derives for r = 2^-53, a
 * fifth-order (R_F, R_J, R_D) or seventh-order (R_C) series in the scaled deviations finishes.
 */
#include "physics/elliptic.h"

#include <float.h>
#include <math.h>

/* (3r)^(-1/6) with r = 2^-53, the relative truncation error Carlson (1995) allows. */
#define UMB_RF_QSCALE 379.82022430228585

double umb_carlson_rf(double x, double y, double z)
{
    /* Carlson (1995), algorithm for R_F: duplicate x -> (x + lambda)/4 until the arguments
     * agree to (3r)^(1/6), then the fifth-order series in the elementary symmetric functions
     * E2, E3 of the scaled deviations; relative error below r = 2^-53 after truncation. */
    const double a0 = (x + y + z) / 3.0;
    double q = fmax(fabs(a0 - x), fmax(fabs(a0 - y), fabs(a0 - z))) * UMB_RF_QSCALE;
    double a = a0, xm = x, ym = y, zm = z, scale = 1.0; /* scale = 4^-n */
    for (int n = 0; n < 100 && scale * q >= fabs(a); n++) {
        const double sx = sqrt(xm), sy = sqrt(ym), sz = sqrt(zm);
        const double lam = sx * (sy + sz) + sy * sz;
        xm = 0.25 * (xm + lam);
        ym = 0.25 * (ym + lam);
        zm = 0.25 * (zm + lam);
        a = 0.25 * (a + lam);
        scale *= 0.25;
    }
    const double X = (a0 - x) * scale / a, Y = (a0 - y) * scale / a, Z = -(X + Y);
    const double e2 = X * Y - Z * Z, e3 = X * Y * Z;
    return (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0) / sqrt(a);
}

/* sn, cn, dn by the arithmetic-geometric mean in Bulirsch's (1965) form: the AGM of 1 and k'
 * (a_n, b_n), then one sin/cos of the scaled argument and a rational descent back to
 * modulus k, c_{n-1} = c_n ... (no inverse sine per level, as Abramowitz and Stegun 16.4 has;
 * the same limit). The AGM stops where |a_n - b_n| <= 1e-8 a_n: one more mean would agree
 * to ~1e-17, below rounding (quadratic convergence). */
static void jacobi_agm(double w, double m, double m1, double *sn, double *cn, double *dn)
{
    if (m <= 0.0) {
        *sn = sin(w), *cn = cos(w), *dn = 1.0;
        return;
    }
    if (m1 <= 0.0) {
        *sn = tanh(w), *cn = *dn = 1.0 / cosh(w);
        return;
    }
    double am[16], bm[16];
    double a = 1.0, emc = m1, c = 1.0;
    int l = 0;
    for (int i = 0; i < 16; i++) {
        l = i;
        am[i] = a;
        emc = sqrt(emc);
        bm[i] = emc;
        c = 0.5 * (a + emc);
        if (fabs(a - emc) <= 1e-8 * a)
            break;
        emc *= a;
        a = c;
    }
    const double u = w * c;
    double s = sin(u), co = cos(u), d = 1.0;
    if (s != 0.0) {
        double r = co / s;
        c *= r;
        for (int i = l; i >= 0; i--) {
            const double b = am[i];
            r *= c;
            c *= d;
            d = (bm[i] + r) / (b + r);
            r = c / b;
        }
        /* c = cot(am w) at the end, the sign of sn that of sin u: the amplitude by atan2, so
         * that sn, cn are its sine and cosine and dn^2 + m sn^2 = 1 to rounding, as above */
        const double phi = atan2(s >= 0.0 ? 1.0 : -1.0, s >= 0.0 ? c : -c);
        s = sin(phi), co = cos(phi);
    }
    *sn = s, *cn = co, *dn = sqrt(co * co + m1 * s * s);
}

void umb_jacobi(double w, double m, double m1, double kk, double *sn, double *cn, double *dn)
{
    if (!(m > 0.0) || !(m1 > 0.0) || !isfinite(kk)) {
        jacobi_agm(w, m, m1, sn, cn, dn);
        return;
    }
    /* Reduce to [0, K] with sn(w + 2K) = -sn w, cn(w + 2K) = -cn w, sn(2K - w) = sn w,
     * cn(2K - w) = -cn w (A&S 16.8), then to [0, K/2] with sn(K - t) = cd t,
     * cn(K - t) = k' sd t, dn(K - t) = k' nd t (A&S 16.8.1). */
    double ssign = 1.0, csign = 1.0;
    if (w < 0.0)
        w = -w, ssign = -1.0;
    const double p4 = 4.0 * kk;
    if (w >= p4)
        w -= p4 * floor(w / p4);
    if (w >= 2.0 * kk)
        w -= 2.0 * kk, ssign = -ssign, csign = -csign;
    if (w > kk)
        w = 2.0 * kk - w, csign = -csign;
    double s, c, d;
    if (w > 0.5 * kk) {
        double st, ct, dt;
        jacobi_agm(kk - w, m, m1, &st, &ct, &dt);
        const double kp = sqrt(m1);
        s = ct / dt, c = kp * st / dt, d = kp / dt;
    } else {
        jacobi_agm(w, m, m1, &s, &c, &d);
    }
    *sn = ssign * s, *cn = csign * c, *dn = d;
}


/* (3r)^(-1/8) and (r/4)^(-1/6) with r = 2^-53: Carlson's (1995) stopping thresholds for R_C and
 * for R_J, R_D (the truncated series then has relative error below r). */
#define UMB_RC_QSCALE 86.036664356376865
#define UMB_RJ_QSCALE 574.70056873439878

double umb_carlson_rc(double x, double y)
{
    if (y < 0.0) /* Cauchy principal value (Carlson 1995, eq. 2.14) */
        return sqrt(x / (x - y)) * umb_carlson_rc(x - y, -y);
    /* Carlson (1995), algorithm 2: lambda = 2 sqrt(x y) + y, then the series in
     * s = (y0 - A0) / (4^n A_n). */
    const double a0 = (x + 2.0 * y) / 3.0, q = fabs(a0 - x) * UMB_RC_QSCALE;
    double a = a0, xm = x, ym = y, scale = 1.0;
    for (int n = 0; n < 100 && scale * q >= fabs(a); n++) {
        const double lam = 2.0 * sqrt(xm) * sqrt(ym) + ym;
        xm = 0.25 * (xm + lam);
        ym = 0.25 * (ym + lam);
        a = 0.25 * (a + lam);
        scale *= 0.25;
    }
    const double s = (y - a0) * scale / a;
    const double tail = 3.0 / 8.0 + s * (9.0 / 22.0 + s * (159.0 / 208.0 + s * 9.0 / 8.0));
    const double poly = 1.0 + s * s * (3.0 / 10.0 + s * (1.0 / 7.0 + s * tail));
    return poly / sqrt(a);
}

/* R_C(1, 1 + e), the term R_J's duplication adds (Carlson 1995, eq. 2.19): arctan or artanh
 * of sqrt|e| over sqrt|e|, by its series near e = 0 where those lose precision. Inlined into
 * both R_J loops (gcc outlines it once it has two callers, and R_J ran 13% more
 * instructions). */
static inline __attribute__((always_inline)) double rc1p(double e)
{
    if (fabs(e) < 1e-4) /* 1 - e/3 + e^2/5 - e^3/7 + e^4/9: truncation below 1e-20 */
        return 1.0 + e * (-1.0 / 3.0 + e * (1.0 / 5.0 + e * (-1.0 / 7.0 + e / 9.0)));
    if (e > 0.0) {
        const double s = sqrt(e);
        return atan(s) / s;
    }
    if (e > -1.0) {
        const double s = sqrt(-e);
        return atanh(s) / s;
    }
    return umb_carlson_rc(1.0, 1.0 + e);
}

/* The fifth-order series of R_J and R_D in the elementary symmetric functions of the scaled
 * deviations (Carlson 1995, eq. 2.21). */
static double rj_series(double e2, double e3, double e4, double e5)
{
    return 1.0 - 3.0 * e2 / 14.0 + e3 / 6.0 + 9.0 * e2 * e2 / 88.0 - 3.0 * e4 / 22.0 -
           9.0 * e2 * e3 / 52.0 + 3.0 * e5 / 26.0;
}

double umb_carlson_rj(double x, double y, double z, double p)
{
    /* Carlson (1995), algorithm 3, in the form that needs R_C only of (1, 1 + e_n):
     * d_n = (sqrt p + sqrt x)(sqrt p + sqrt y)(sqrt p + sqrt z),
     * e_n = 4^(-3n) (p - x)(p - y)(p - z) / d_n^2,
     * R_J = 4^-N A_N^(-3/2) series + 6 sum_n 4^-n R_C(1, 1 + e_n) / d_n. */
    const double a0 = (x + y + z + 2.0 * p) / 5.0;
    const double q = fmax(fmax(fabs(a0 - x), fabs(a0 - y)), fmax(fabs(a0 - z), fabs(a0 - p))) *
                     UMB_RJ_QSCALE;
    double delta = (p - x) * (p - y) * (p - z);
    double a = a0, xm = x, ym = y, zm = z, pm = p, scale = 1.0, sum = 0.0;
    for (int n = 0; n < 100 && scale * q >= fabs(a); n++) {
        const double sx = sqrt(xm), sy = sqrt(ym), sz = sqrt(zm), sp = sqrt(pm);
        const double dn = (sp + sx) * (sp + sy) * (sp + sz);
        const double en = delta / (dn * dn);
        if (en < -0.5 && en > -1.5) {
            /* 1 + e_n directly: 2 sqrt p (p + sqrt x (sqrt y + sqrt z) + sqrt y sqrt z) / d_n
             * (the duplication formula itself), since 1 + e_n would cancel */
            const double onep = 2.0 * sp * (pm + sx * (sy + sz) + sy * sz) / dn;
            sum += scale / dn * umb_carlson_rc(1.0, onep);
        } else {
            sum += scale / dn * rc1p(en);
        }
        const double lam = sx * (sy + sz) + sy * sz;
        xm = 0.25 * (xm + lam);
        ym = 0.25 * (ym + lam);
        zm = 0.25 * (zm + lam);
        pm = 0.25 * (pm + lam);
        a = 0.25 * (a + lam);
        scale *= 0.25;
        delta *= 1.0 / 64.0;
    }
    const double X = (a0 - x) * scale / a, Y = (a0 - y) * scale / a, Z = (a0 - z) * scale / a;
    const double P = -0.5 * (X + Y + Z);
    const double e2 = X * Y + X * Z + Y * Z - 3.0 * P * P;
    const double e3 = X * Y * Z + 2.0 * e2 * P + 4.0 * P * P * P;
    const double e4 = (2.0 * X * Y * Z + e2 * P + 3.0 * P * P * P) * P;
    const double e5 = X * Y * Z * P * P;
    return scale * rj_series(e2, e3, e4, e5) / (a * sqrt(a)) + 6.0 * sum;
}

double umb_carlson_rd(double x, double y, double z)
{
    /* Carlson (1995), algorithm 4: R_D = 4^-N A_N^(-3/2) series
     * + 3 sum_n 4^-n / (sqrt z_n (z_n + lambda_n)). */
    const double a0 = (x + y + 3.0 * z) / 5.0;
    const double q = fmax(fmax(fabs(a0 - x), fabs(a0 - y)), fabs(a0 - z)) * UMB_RJ_QSCALE;
    double a = a0, xm = x, ym = y, zm = z, scale = 1.0, sum = 0.0;
    for (int n = 0; n < 100 && scale * q >= fabs(a); n++) {
        const double sx = sqrt(xm), sy = sqrt(ym), sz = sqrt(zm);
        const double lam = sx * (sy + sz) + sy * sz;
        sum += scale / (sz * (zm + lam));
        xm = 0.25 * (xm + lam);
        ym = 0.25 * (ym + lam);
        zm = 0.25 * (zm + lam);
        a = 0.25 * (a + lam);
        scale *= 0.25;
    }
    const double X = (a0 - x) * scale / a, Y = (a0 - y) * scale / a, Z = -(X + Y) / 3.0;
    const double e2 = X * Y - 6.0 * Z * Z;
    const double e3 = (3.0 * X * Y - 8.0 * Z * Z) * Z;
    const double e4 = 3.0 * (X * Y - Z * Z) * Z * Z;
    const double e5 = X * Y * Z * Z * Z;
    return scale * rj_series(e2, e3, e4, e5) / (a * sqrt(a)) + 3.0 * sum;
}

void umb_carlson_rdj(double x, double y, double z, int n, const double *p, double *rd, double *rj)
{
    /* Algorithms 3 and 4 of Carlson (1995) side by side: x, y, z and lambda_n are the same in
     * every one of them, so their square roots are taken once a step; each integral keeps its
     * own A_n (and p_n, delta_n, R_C sum). The loop runs until the last has converged (a
     * longer duplication only shrinks the series' truncation error). */
    double a[UMB_RDJ_MAX + 1], q[UMB_RDJ_MAX + 1], a0[UMB_RDJ_MAX + 1], pm[UMB_RDJ_MAX];
    double delta[UMB_RDJ_MAX], sum[UMB_RDJ_MAX + 1];
    const int m = n < UMB_RDJ_MAX ? n : UMB_RDJ_MAX;
    a0[m] = (x + y + 3.0 * z) / 5.0; /* R_D's, last */
    q[m] = fmax(fmax(fabs(a0[m] - x), fabs(a0[m] - y)), fabs(a0[m] - z)) * UMB_RJ_QSCALE;
    for (int i = 0; i < m; i++) {
        a0[i] = (x + y + z + 2.0 * p[i]) / 5.0;
        q[i] = fmax(fmax(fabs(a0[i] - x), fabs(a0[i] - y)), fmax(fabs(a0[i] - z), fabs(a0[i] - p[i]))) *
               UMB_RJ_QSCALE;
        delta[i] = (p[i] - x) * (p[i] - y) * (p[i] - z);
        pm[i] = p[i];
    }
    for (int i = 0; i <= m; i++)
        a[i] = a0[i], sum[i] = 0.0;
    double xm = x, ym = y, zm = z, scale = 1.0;
    for (int it = 0; it < 100; it++) {
        int more = rd && scale * q[m] >= fabs(a[m]);
        for (int i = 0; i < m && !more; i++)
            more = scale * q[i] >= fabs(a[i]);
        if (!more)
            break;
        const double sx = sqrt(xm), sy = sqrt(ym), sz = sqrt(zm);
        const double lam = sx * (sy + sz) + sy * sz;
        sum[m] += scale / (sz * (zm + lam));
        for (int i = 0; i < m; i++) {
            const double sp = sqrt(pm[i]);
            const double dn = (sp + sx) * (sp + sy) * (sp + sz);
            const double en = delta[i] / (dn * dn);
            if (en < -0.5 && en > -1.5) {
                const double onep = 2.0 * sp * (pm[i] + sx * (sy + sz) + sy * sz) / dn;
                sum[i] += scale / dn * umb_carlson_rc(1.0, onep);
            } else {
                sum[i] += scale / dn * rc1p(en);
            }
            pm[i] = 0.25 * (pm[i] + lam);
            delta[i] *= 1.0 / 64.0;
        }
        xm = 0.25 * (xm + lam);
        ym = 0.25 * (ym + lam);
        zm = 0.25 * (zm + lam);
        for (int i = 0; i <= m; i++)
            a[i] = 0.25 * (a[i] + lam);
        scale *= 0.25;
    }
    for (int i = 0; i < m; i++) {
        const double X = (a0[i] - x) * scale / a[i], Y = (a0[i] - y) * scale / a[i],
                     Z = (a0[i] - z) * scale / a[i];
        const double P = -0.5 * (X + Y + Z);
        const double e2 = X * Y + X * Z + Y * Z - 3.0 * P * P;
        const double e3 = X * Y * Z + 2.0 * e2 * P + 4.0 * P * P * P;
        const double e4 = (2.0 * X * Y * Z + e2 * P + 3.0 * P * P * P) * P;
        const double e5 = X * Y * Z * P * P;
        rj[i] = scale * rj_series(e2, e3, e4, e5) / (a[i] * sqrt(a[i])) + 6.0 * sum[i];
    }
    if (rd) {
        const double X = (a0[m] - x) * scale / a[m], Y = (a0[m] - y) * scale / a[m],
                     Z = -(X + Y) / 3.0;
        const double e2 = X * Y - 6.0 * Z * Z;
        const double e3 = (3.0 * X * Y - 8.0 * Z * Z) * Z;
        const double e4 = 3.0 * (X * Y - Z * Z) * Z * Z;
        const double e5 = X * Y * Z * Z * Z;
        *rd = scale * rj_series(e2, e3, e4, e5) / (a[m] * sqrt(a[m])) + 3.0 * sum[m];
    }
}
