/* footprint.c - the image-to-sky Jacobian from neighbouring rays (see footprint.h). */
#include "render/footprint.h"

#include <math.h>

#include "physics/constants.h"
#include "render/vec3.h"

#define FIT_MIN_SPREAD (1.0 / 16.0)   /* pixels: rms offset across the narrowest direction */
#define FIT_MAX_ANGLE 0.5             /* rad from the mean direction */
#define FIT_MAX_RESIDUAL 0.1          /* rms residual / rms spread of the directions */


/* The logarithmic map at the unit vector c: the tangent vector at c pointing toward the unit
 * d, of length the angle between them (0 for d = c; undefined, and 0, for d = -c). */
static void log_map(const double c[3], const double d[3], double out[3])
{
    const double cs = umb_dot3(c, d);
    double p[3];
    for (int k = 0; k < 3; k++)
        p[k] = d[k] - cs * c[k];
    const double sn = sqrt(umb_dot3(p, p));
    const double f = sn > 0.0 ? atan2(sn, cs) / sn : 1.0; /* theta / sin(theta) */
    for (int k = 0; k < 3; k++)
        out[k] = f * p[k];
}

umb_footprint_status umb_footprint_fit(int n, const double (*x)[2], const double (*d)[3],
                                       double jx[3], double jy[3])
{
    if (n < 3)
        return UMB_FOOTPRINT_FEW;
    /* Offsets from their mean, and the mean direction. */
    double xm[2] = {0, 0}, c[3] = {0, 0, 0};
    for (int i = 0; i < n; i++) {
        xm[0] += x[i][0] / n, xm[1] += x[i][1] / n;
        for (int k = 0; k < 3; k++)
            c[k] += d[i][k];
    }
    const double cn = sqrt(umb_dot3(c, c));
    if (!(cn > 0.0) || !isfinite(cn))
        return UMB_FOOTPRINT_WIDE;
    for (int k = 0; k < 3; k++)
        c[k] /= cn;
    double e1[3], e2[3];
    umb_tangent_basis(c, e1, e2);
    /* Sums of the centred offsets o and tangent-plane coordinates y: S_oo = sum o o^T,
     * S_yo = sum y o^T, S_yy = sum |y|^2; y's own mean is subtracted at the end
     * (sum (y - ym) o^T = S_yo since sum o = 0). */
    double soo[3] = {0, 0, 0}, syo[2][2] = {{0, 0}, {0, 0}}, ym[2] = {0, 0}, syy = 0.0;
    const double cos_max = cos(FIT_MAX_ANGLE);
    for (int i = 0; i < n; i++) {
        if (!(umb_dot3(c, d[i]) >= cos_max))
            return UMB_FOOTPRINT_WIDE;
        double t[3];
        log_map(c, d[i], t);
        const double y[2] = {umb_dot3(t, e1), umb_dot3(t, e2)};
        const double o[2] = {x[i][0] - xm[0], x[i][1] - xm[1]};
        soo[0] += o[0] * o[0], soo[1] += o[0] * o[1], soo[2] += o[1] * o[1];
        for (int a = 0; a < 2; a++) {
            syo[a][0] += y[a] * o[0], syo[a][1] += y[a] * o[1];
            ym[a] += y[a] / n;
        }
        syy += y[0] * y[0] + y[1] * y[1];
    }
    syy -= n * (ym[0] * ym[0] + ym[1] * ym[1]);
    /* The offsets must span the plane: the smaller eigenvalue of S_oo / n. */
    const double det = soo[0] * soo[2] - soo[1] * soo[1];
    const double half = 0.5 * (soo[0] + soo[2]), disc = hypot(0.5 * (soo[0] - soo[2]), soo[1]);
    const double lmin = det / (half + disc);
    if (!(lmin / n >= FIT_MIN_SPREAD * FIT_MIN_SPREAD))
        return UMB_FOOTPRINT_FLAT;
    /* J = S_yo S_oo^-1 (the normal equations of y - ym = J o). */
    const double inv[3] = {soo[2] / det, -soo[1] / det, soo[0] / det};
    double J[2][2];
    for (int a = 0; a < 2; a++) {
        J[a][0] = syo[a][0] * inv[0] + syo[a][1] * inv[1];
        J[a][1] = syo[a][0] * inv[1] + syo[a][1] * inv[2];
    }
    /* Residual sum of squares of a least-squares fit: S_yy - tr(J S_oy). */
    if (n > 3) {
        double explained = 0.0;
        for (int a = 0; a < 2; a++)
            explained += J[a][0] * syo[a][0] + J[a][1] * syo[a][1];
        const double rss = fmax(syy - explained, 0.0);
        if (!(rss <= FIT_MAX_RESIDUAL * FIT_MAX_RESIDUAL * syy))
            return UMB_FOOTPRINT_NONLINEAR;
    }
    for (int k = 0; k < 3; k++) {
        jx[k] = J[0][0] * e1[k] + J[1][0] * e2[k];
        jy[k] = J[0][1] * e1[k] + J[1][1] * e2[k];
    }
    return UMB_FOOTPRINT_OK;
}

/* One axis of the differences: the neighbour at +h, else at -h. */
static int diff_axis(umb_footprint_trace_fn trace, void *ctx, double px, double py, double sx,
                     double sy, const double d0[3], double h, double j[3], long long *rays)
{
    for (int sg = 1; sg >= -1; sg -= 2) {
        double d1[3];
        ++*rays;
        if (trace(ctx, px + sg * sx * h, py + sg * sy * h, d1)) {
            double t[3];
            log_map(d0, d1, t);
            for (int k = 0; k < 3; k++)
                j[k] = sg * t[k] / h;
            return 0;
        }
    }
    return -1;
}

int umb_footprint_diff(umb_footprint_trace_fn trace, void *ctx, double px, double py, double h,
                       double jx[3], double jy[3], long long *rays)
{
    double d0[3];
    ++*rays;
    if (!trace(ctx, px, py, d0))
        return -1;
    if (diff_axis(trace, ctx, px, py, 1.0, 0.0, d0, h, jx, rays) != 0)
        return -1;
    return diff_axis(trace, ctx, px, py, 0.0, 1.0, d0, h, jy, rays);
}

void umb_footprint_beam(const double jx[3], const double jy[3], double share,
                        umb_sky_beam *beam)
{
    const double k = sqrt(share / UMB_PI);
    for (int i = 0; i < 3; i++) {
        beam->u[i] = k * jx[i];
        beam->v[i] = k * jy[i];
    }
}

/* |c_k| for the renderer's N samples at x_s = (s + 1/2)/N, y_s = frac((s + 1/2) phi):
 * c_k = (1/N) sum_s e^(2 pi i k.o_s) = (1/N) sum_s e^(2 pi i (s + 1/2) theta) with
 * theta = k_x / N + k_y phi (integer k_y drops the frac), a geometric series:
 * |c_k| = |sin(pi N theta)| / (N |sin(pi theta)|). N = 1 is the pixel centre: |c_k| = 1. */
static double harmonic(int N, int kx, int ky)
{
    if (N == 1)
        return 1.0;
    double th = (double)kx / N + ky * UMB_FOOTPRINT_PHI;
    th -= floor(th);
    const double den = N * fabs(sin(UMB_PI * th));
    return den > 1e-12 ? fabs(sin(UMB_PI * N * th)) / den : 1.0;
}

/* The ripple bound of a round Gaussian of variance v (pixels^2) sampled by the pattern. */
static double ripple(int N, double v)
{
    /* terms beyond |k| = K are below e^-40 each */
    const int K = (int)ceil(sqrt(40.0 / (2.0 * UMB_PI * UMB_PI * v)));
    double a = 0.0;
    for (int kx = -K; kx <= K; kx++)
        for (int ky = 0; ky <= K; ky++) {
            if (ky == 0 && kx <= 0)
                continue; /* k and -k: the same modulus, counted twice below */
            const double k2 = (double)kx * kx + (double)ky * ky;
            if (k2 > (double)K * K)
                continue;
            a += 2.0 * harmonic(N, kx, ky) * exp(-2.0 * UMB_PI * UMB_PI * v * k2);
        }
    return a;
}

double umb_footprint_share(int N)
{
    if (N < 1)
        N = 1;
    /* Poisson summation: a Gaussian of variance v per axis (pixels), drawn at every sample
     * of every pixel, sums to 1 + sum_{k != 0} c_k exp(-2 pi^2 v |k|^2) e^(-2 pi i k.x0)
     * over its position x0 (per unit of image area), so the flux seen varies by at most
     * A(v) = sum |c_k| exp(-2 pi^2 v |k|^2). v = share / pi; share = 1 gives A <= 0.8 % for
     * any pattern, so the bisection is between 1/N and 1. */
    double lo = 1.0 / N, hi = 1.0;
    if (ripple(N, lo / UMB_PI) <= UMB_FOOTPRINT_RIPPLE)
        return lo;
    for (int i = 0; i < 40; i++) {
        const double mid = 0.5 * (lo + hi);
        if (ripple(N, mid / UMB_PI) <= UMB_FOOTPRINT_RIPPLE)
            hi = mid;
        else
            lo = mid;
    }
    return hi;
}
