/*
 * test_footprint.c - the lensed beam of camera rays (footprint.h) against the Schwarzschild
 * lens's own Jacobian, and a star rendered through it: compact, with the flux the lens's
 * magnification gives.
 *
 * The lens in closed form. A backward ray leaves the camera (frame e_r outward, the screen
 * spanned by right and up) with the transverse unit ey; its orbit plane is (e_r, ey) and it
 * escapes along d = cos(Phi) e_r + sin(Phi) ey, Phi the total swept angle (geodesic.h),
 * which depends on the ray's screen radius rho alone (the impact parameter b for the distant
 * camera, tan psi for the pinhole). So a step of the screen point along ey turns d in its
 * plane by dPhi/drho, and a step across (along n = e_r x ey) turns the plane about e_r and
 * moves d by sin(Phi)/rho (its distance from the axis times the turn): the Jacobian has the
 * radial column dPhi/drho (-sin(Phi) e_r + cos(Phi) ey) and the tangential column
 * sin(Phi)/rho n. Phi comes from the closed form (analytic.h), dPhi/drho from a central
 * difference of it.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "physics/analytic.h"
#include "physics/colour.h"
#include "physics/constants.h"
#include "physics/geodesic.h"
#include "render/camera.h"
#include "render/footprint.h"
#include "render/render.h"
#include "render/sky.h"
#include "scene/scene.h"

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static double norm_diff(const double a[3], const double b[3])
{
    const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return sqrt(dot3(d, d));
}

/* ---- the closed-form lens ---- */

typedef struct {
    umb_camera cam;
    umb_trace_opts opts;          /* the closed form, escape directions */
    double s;                     /* screen units per pixel */
} lens;

static int lens_init(lens *L, const char *yaml)
{
    umb_scene sc;
    char err[512];
    if (umb_scene_load_string(yaml, "test", NULL, 0, &sc, err, sizeof err) != 0) {
        fprintf(stderr, "scene refused: %s\n", err);
        return -1;
    }
    umb_camera_init(&L->cam, &sc);
    umb_scene_free(&sc);
    memset(&L->opts, 0, sizeof L->opts);
    L->opts.method = UMB_INTEGRATOR_ANALYTIC;
    L->opts.max_steps = 100000;
    L->opts.need_escape = 1;
    L->s = 2.0 * L->cam.half_w / L->cam.width;
    return 0;
}

/* Screen point of image point (px, py), as camera.c. */
static void screen_of(const lens *L, double px, double py, double *sx, double *sy)
{
    *sx = (2.0 * px / L->cam.width - 1.0) * L->cam.half_w;
    *sy = (1.0 - 2.0 * py / L->cam.height) * L->cam.half_h;
}

static void pixel_of(const lens *L, double sx, double sy, double *px, double *py)
{
    *px = (sx / L->cam.half_w + 1.0) * 0.5 * L->cam.width;
    *py = (1.0 - sy / L->cam.half_h) * 0.5 * L->cam.height;
}

/* Traces the ray through image point (px, py) by the closed form. */
static void trace_at(const lens *L, const umb_trace_opts *o, double px, double py,
                     umb_trace_result *res)
{
    umb_camera_ray cr;
    umb_camera_generate(&L->cam, px, py, &cr);
    umb_trace(&cr.geo.schw, o, res);
}

/* Phi of the ray at screen radius rho (any direction: the lens is symmetric); -1 if it does
 * not escape. */
static double phi_of(const lens *L, double rho)
{
    double px, py;
    pixel_of(L, rho, 0.0, &px, &py);
    umb_trace_result res;
    trace_at(L, &L->opts, px, py, &res);
    return res.hit == UMB_HIT_SKY ? res.phi_end : -1.0;
}

static double dphi_of(const lens *L, double rho)
{
    const double h = 1e-5 * rho;
    return (phi_of(L, rho + h) - phi_of(L, rho - h)) / (2.0 * h);
}

/* The lens's Jacobian at image point (px, py), rad per pixel (see the top of the file). */
static void analytic_jacobian(const lens *L, double px, double py, double jx[3], double jy[3])
{
    double sx, sy, t[3], ey[3], n[3];
    screen_of(L, px, py, &sx, &sy);
    for (int k = 0; k < 3; k++)
        t[k] = sx * L->cam.right[k] + sy * L->cam.up[k];
    const double rho = sqrt(dot3(t, t));
    for (int k = 0; k < 3; k++)
        ey[k] = t[k] / rho;
    cross3(L->cam.er, ey, n);
    const double phi = phi_of(L, rho), dphi = dphi_of(L, rho);
    double rad[3], tan_[3];
    for (int k = 0; k < 3; k++) {
        rad[k] = dphi * (-sin(phi) * L->cam.er[k] + cos(phi) * ey[k]);
        tan_[k] = sin(phi) / rho * n[k];
    }
    /* d(screen)/d(px) = s right, d(screen)/d(py) = -s up */
    const double rx = dot3(ey, L->cam.right), nx = dot3(n, L->cam.right);
    const double ry = dot3(ey, L->cam.up), ny = dot3(n, L->cam.up);
    for (int k = 0; k < 3; k++) {
        jx[k] = L->s * (rx * rad[k] + nx * tan_[k]);
        jy[k] = -L->s * (ry * rad[k] + ny * tan_[k]);
    }
}

static double jac_diff(const double ax[3], const double ay[3], const double bx[3],
                       const double by[3])
{
    return hypot(norm_diff(ax, bx), norm_diff(ay, by));
}

static double jac_norm(const double jx[3], const double jy[3])
{
    return sqrt(dot3(jx, jx) + dot3(jy, jy));
}

typedef struct {
    const lens *L;
    const umb_trace_opts *o;
} trace_ctx;

static int trace_fn(void *vctx, double px, double py, double dir[3])
{
    const trace_ctx *t = vctx;
    umb_trace_result res;
    trace_at(t->L, t->o, px, py, &res);
    if (res.hit != UMB_HIT_SKY || !res.dir_valid)
        return 0;
    memcpy(dir, res.dir, 3 * sizeof(double));
    return 1;
}

/* The distant camera, 300 x 300 pixels of 0.1 M, inclined 60 degrees (the frame is generic). */
static const char *DISTANT = "camera: {model: distant, screen: 30, inclination: 60, roll: 20}\n"
                             "image: {width: 300, height: 300}\ndisk: {enabled: false}\n";

/* The footprint against the lens: one-sided differences and the fit of a pixel's samples,
 * at screen radii from 0.8 M outside the photon ring (8 pixels) to 20 M. */
static void test_distant_jacobian(void)
{
    lens L;
    if (lens_init(&L, DISTANT) != 0) {
        CHECK(0);
        return;
    }
    /* the closed form's direction is the formula's (a check of the frame used above) */
    {
        umb_trace_result res;
        double sx, sy, t[3];
        trace_at(&L, &L.opts, 200.3, 110.7, &res);
        screen_of(&L, 200.3, 110.7, &sx, &sy);
        for (int k = 0; k < 3; k++)
            t[k] = sx * L.cam.right[k] + sy * L.cam.up[k];
        const double rho = sqrt(dot3(t, t)), phi = res.phi_end;
        double d[3];
        for (int k = 0; k < 3; k++)
            d[k] = cos(phi) * L.cam.er[k] + sin(phi) * t[k] / rho;
        CHECK_NEAR(norm_diff(d, res.dir), 0.0, 1e-12);
    }
    umb_trace_opts dopri = L.opts;
    dopri.method = UMB_INTEGRATOR_DOPRI5;
    dopri.tolerance = 1e-12;
    const double radii[] = {6.0, 6.5, 8.0, 12.0, 20.0};
    const double angles[] = {0.3, 1.9, 4.0};
    double worst_fd = 0.0, worst_fit = 0.0, worst_rt = 0.0;
    for (int r = 0; r < 5; r++)
        for (int a = 0; a < 3; a++) {
            /* the pixel whose corner is at this screen point */
            double px0, py0;
            pixel_of(&L, radii[r] * cos(angles[a]), radii[r] * sin(angles[a]), &px0, &py0);
            px0 = floor(px0), py0 = floor(py0);
            /* Differences (the renderer's: closed form, 1/8 pixel): the chord to the
             * neighbour is h J(x + h/2) to O(h^3), and its log map at d0 that chord's part
             * across d0 (to O(|J| h)^2 relative): so each column is J at the midpoint, taken
             * across d0. Bound: the midpoint rule's error is J'' h^2 / 24 per column, at most
             * a sixth of the second difference |J(x + h) - 2 J(x + h/2) + J(x)|
             * (= J'' h^2 / 4), plus (|J| h)^2 / 6 relative from the log map's length; the
             * closed form's direction error (~1e-15) over h |J| adds nothing visible. */
            const double h = UMB_FOOTPRINT_STEP, x = px0 + 0.5, y = py0 + 0.5;
            double jx[3], jy[3], ax[3], ay[3], bx[3], by[3], cx[3], cy[3], tmp[3];
            long long rays = 0;
            const trace_ctx tc = {&L, &L.opts};
            CHECK(umb_footprint_diff(trace_fn, (void *)&tc, x, y, h, jx, jy, &rays) == 0);
            CHECK(rays == 3);
            analytic_jacobian(&L, x + 0.5 * h, y, ax, tmp);
            analytic_jacobian(&L, x, y + 0.5 * h, tmp, ay);
            umb_trace_result r0;
            trace_at(&L, &L.opts, x, y, &r0);
            const double px_ = dot3(ax, r0.dir), py_ = dot3(ay, r0.dir);
            for (int k = 0; k < 3; k++) {
                ax[k] -= px_ * r0.dir[k];
                ay[k] -= py_ * r0.dir[k];
            }
            double e0x[3], e0y[3], e2x[3], e2y[3];
            analytic_jacobian(&L, x, y, e0x, e0y);
            analytic_jacobian(&L, x + h, y, e2x, tmp);
            analytic_jacobian(&L, x, y + h, tmp, e2y);
            double sdx[3], sdy[3];
            for (int k = 0; k < 3; k++) {
                sdx[k] = e2x[k] - 2.0 * ax[k] + e0x[k];
                sdy[k] = e2y[k] - 2.0 * ay[k] + e0y[k];
            }
            const double jn = jac_norm(ax, ay);
            const double bound = hypot(sqrt(dot3(sdx, sdx)), sqrt(dot3(sdy, sdy))) / 6.0 +
                                 jn * jn * jn * h * h / 6.0;
            const double err_fd = jac_diff(jx, jy, ax, ay);
            CHECK_NEAR(err_fd, 0.0, bound + 1e-9 * jac_norm(ax, ay));
            worst_fd = fmax(worst_fd, err_fd / jac_norm(ax, ay));
            /* The radial and tangential stretches of the renderer's differences themselves:
             * |J e_rho| = |dPhi/drho| s, |J e_t| = |sin Phi| / rho s (e_rho, e_t the screen's
             * radial and tangential units in pixel axes), J e_rho perpendicular to J e_t. The
             * columns are J at points h/2 apart: bound, J's change over h in each axis. */
            {
                double sx, sy;
                screen_of(&L, x, y, &sx, &sy);
                const double rho = hypot(sx, sy), ux = sx / rho, uy = -sy / rho; /* py down */
                double jr[3], jt[3], dx_[3], dy_[3];
                for (int k = 0; k < 3; k++) {
                    jr[k] = jx[k] * ux + jy[k] * uy;
                    jt[k] = -jx[k] * uy + jy[k] * ux;
                    dx_[k] = e2x[k] - e0x[k];
                    dy_[k] = e2y[k] - e0y[k];
                }
                const double tol = sqrt(dot3(dx_, dx_)) + sqrt(dot3(dy_, dy_));
                const double phi = phi_of(&L, rho);
                const double want_r = fabs(dphi_of(&L, rho)) * L.s;
                const double want_t = fabs(sin(phi)) / rho * L.s;
                CHECK_NEAR(sqrt(dot3(jr, jr)), want_r, tol);
                CHECK_NEAR(sqrt(dot3(jt, jt)), want_t, tol);
                CHECK_NEAR(dot3(jr, jt), 0.0, tol * jac_norm(jx, jy));
                worst_rt = fmax(worst_rt, fabs(sqrt(dot3(jt, jt)) / want_t - 1.0));
                worst_rt = fmax(worst_rt, fabs(sqrt(dot3(jr, jr)) / want_r - 1.0));
            }
            /* The fit of the pixel's own samples (the renderer's lattice), traced by dopri5:
             * a least-squares slope over the pixel, compared with J at the samples' centroid.
             * Bound: J's own variation over the pixel, max over its corners of
             * |J(corner) - J(centroid)| (the fit averages the slope over the pixel; for a
             * point set symmetric about its centroid the bias would be second order). */
            const int ns[] = {4, 16};
            for (int q = 0; q < 2; q++) {
                const int N = ns[q];
                double xs[16][2], ds[16][3], cxm = 0.0, cym = 0.0;
                int ok = 1;
                for (int s = 0; s < N; s++) {
                    xs[s][0] = px0 + (s + 0.5) / N;
                    xs[s][1] = py0 + fmod((s + 0.5) * 0.6180339887498949, 1.0);
                    const trace_ctx td = {&L, &dopri};
                    ok &= trace_fn((void *)&td, xs[s][0], xs[s][1], ds[s]);
                    cxm += xs[s][0] / N, cym += xs[s][1] / N;
                }
                CHECK(ok);
                const umb_footprint_status st = umb_footprint_fit(N, xs, ds, bx, by);
                CHECK(st == UMB_FOOTPRINT_OK);
                if (st != UMB_FOOTPRINT_OK)
                    continue;
                analytic_jacobian(&L, cxm, cym, cx, cy);
                double var = 0.0;
                for (int c = 0; c < 4; c++) {
                    double kx[3], ky[3];
                    analytic_jacobian(&L, px0 + (c & 1), py0 + (c >> 1), kx, ky);
                    var = fmax(var, jac_diff(kx, ky, cx, cy));
                }
                const double err_fit = jac_diff(bx, by, cx, cy);
                CHECK_NEAR(err_fit, 0.0, var + 1e-7 * jac_norm(cx, cy));
                worst_fit = fmax(worst_fit, err_fit / jac_norm(cx, cy));
            }
        }
    printf("distant-camera Jacobian, b = 6..20 M: differences within %.1e, pixel fits within "
           "%.1e of the closed form (relative); radial dPhi/db and tangential sin(Phi)/b "
           "stretches within %.1e\n", worst_fd, worst_fit, worst_rt);
}

/* ---- footprint.c on synthetic maps ---- */

/* The exponential map at c of the tangent vector t (|t| < pi). */
static void exp_map(const double c[3], const double t[3], double out[3])
{
    const double a = sqrt(dot3(t, t));
    const double f = a > 0.0 ? sin(a) / a : 1.0;
    for (int k = 0; k < 3; k++)
        out[k] = cos(a) * c[k] + f * t[k];
}

typedef struct {
    double c[3], jx[3], jy[3], x0, y0;
    double hole_x;                /* rays with px > hole_x "do not escape" */
} synth;

/* d(x) = exp_c(J (x - x0)): exactly linear in the log map at c. */
static int synth_trace(void *vctx, double px, double py, double dir[3])
{
    const synth *S = vctx;
    if (px > S->hole_x)
        return 0;
    double t[3];
    for (int k = 0; k < 3; k++)
        t[k] = (px - S->x0) * S->jx[k] + (py - S->y0) * S->jy[k];
    exp_map(S->c, t, dir);
    return 1;
}

static void test_synthetic(void)
{
    const double c0[3] = {0.36, -0.48, 0.8};
    synth S = {.c = {0.36, -0.48, 0.8}, .x0 = 10.5, .y0 = 20.5, .hole_x = 1e9};
    /* a tangent pair at c: stretched and sheared, as a lens does */
    const double e1[3] = {0.8, 0.6, 0.0};
    double e2[3];
    cross3(c0, e1, e2);
    for (int k = 0; k < 3; k++) {
        S.jx[k] = 3e-3 * e1[k] + 1e-3 * e2[k];
        S.jy[k] = -0.5e-3 * e1[k] + 0.7e-3 * e2[k];
    }
    /* Fit: exact at the centre for points symmetric about it (a linear map in the log map at
     * c is not exactly linear in the log map at their mean direction unless the mean is c). */
    double xs[8][2], ds[8][3], jx[3], jy[3];
    const double off[8][2] = {{-0.4, -0.3}, {0.4, 0.3}, {0.3, -0.4}, {-0.3, 0.4},
                              {-0.1, 0.2}, {0.1, -0.2}, {0.25, 0.1}, {-0.25, -0.1}};
    for (int i = 0; i < 8; i++) {
        xs[i][0] = S.x0 + off[i][0], xs[i][1] = S.y0 + off[i][1];
        synth_trace(&S, xs[i][0], xs[i][1], ds[i]);
    }
    CHECK(umb_footprint_fit(8, xs, ds, jx, jy) == UMB_FOOTPRINT_OK);
    CHECK_NEAR(jac_diff(jx, jy, S.jx, S.jy) / jac_norm(S.jx, S.jy), 0.0, 1e-6);
    CHECK(umb_footprint_fit(2, xs, ds, jx, jy) == UMB_FOOTPRINT_FEW);
    /* collinear offsets: no second direction */
    double lx[4][2], ld[4][3];
    for (int i = 0; i < 4; i++) {
        lx[i][0] = S.x0 + 0.2 * i, lx[i][1] = S.y0 + 0.1 * i;
        synth_trace(&S, lx[i][0], lx[i][1], ld[i]);
    }
    CHECK(umb_footprint_fit(4, lx, ld, jx, jy) == UMB_FOOTPRINT_FLAT);
    /* one direction from another image (a different sheet of the map): no linear map fits */
    double bad[8][3];
    memcpy(bad, ds, sizeof bad);
    for (int k = 0; k < 3; k++)
        bad[5][k] = ds[5][k] + 0.02 * e1[k];
    CHECK(umb_footprint_fit(8, xs, bad, jx, jy) == UMB_FOOTPRINT_NONLINEAR);
    /* ... and 3 rays cannot tell (the fit is exact): the renderer's "all escaped" and WIDE
     * are what guard them */
    CHECK(umb_footprint_fit(3, xs, bad, jx, jy) == UMB_FOOTPRINT_OK);
    for (int k = 0; k < 3; k++)
        bad[5][k] = -ds[5][k];
    CHECK(umb_footprint_fit(8, xs, bad, jx, jy) == UMB_FOOTPRINT_WIDE);
    /* Differences: exact up to the map's curvature in the log map at the base (O(h |J|)^2) */
    long long rays = 0;
    CHECK(umb_footprint_diff(synth_trace, &S, S.x0, S.y0, 0.125, jx, jy, &rays) == 0);
    CHECK(rays == 3);
    CHECK_NEAR(jac_diff(jx, jy, S.jx, S.jy) / jac_norm(S.jx, S.jy), 0.0, 1e-6);
    /* the + neighbour in x "captured": the - one is used */
    S.hole_x = S.x0 + 0.1;
    rays = 0;
    CHECK(umb_footprint_diff(synth_trace, &S, S.x0, S.y0, 0.125, jx, jy, &rays) == 0);
    CHECK(rays == 4);
    CHECK_NEAR(jac_diff(jx, jy, S.jx, S.jy) / jac_norm(S.jx, S.jy), 0.0, 1e-6);
    /* the ray itself captured: nothing */
    S.hole_x = S.x0 - 0.1;
    CHECK(umb_footprint_diff(synth_trace, &S, S.x0, S.y0, 0.125, jx, jy, &rays) == -1);
    /* the beam of a sample: sqrt(share / pi) times J */
    umb_sky_beam beam;
    umb_footprint_beam(S.jx, S.jy, 0.25, &beam);
    for (int k = 0; k < 3; k++) {
        CHECK_NEAR(beam.u[k], S.jx[k] * sqrt(0.25 / UMB_PI), 1e-18);
        CHECK_NEAR(beam.v[k], S.jy[k] * sqrt(0.25 / UMB_PI), 1e-18);
    }
}

/* ---- a star rendered through the lens ---- */

/* Where the star along the unit s has its image with total swept angle Phi = target on the
 * side ey = sign * (the star's transverse unit): the screen radius by bisection on Phi(rho)
 * (monotone outside the shadow), between rho_in (just outside the shadow) and rho_out.
 * Returns 0 and the image point, or -1 if the target is out of range. */
static int image_of(const lens *L, const double s[3], double target, int sign, double rho_in,
                    double rho_out, double *px, double *py, double *rho_out_p)
{
    const double ca = dot3(s, L->cam.er);
    double w[3];
    for (int k = 0; k < 3; k++)
        w[k] = sign * (s[k] - ca * L->cam.er[k]);
    const double wn = sqrt(dot3(w, w));
    if (!(wn > 0.0))
        return -1;
    const double p_in = phi_of(L, rho_in), p_out = phi_of(L, rho_out);
    if (!(p_in > target && target > p_out))
        return -1;
    double lo = rho_in, hi = rho_out;
    for (int i = 0; i < 48; i++) { /* rho to 2^-48 of the frame */
        const double mid = 0.5 * (lo + hi);
        if (phi_of(L, mid) > target)
            lo = mid;
        else
            hi = mid;
    }
    const double rho = 0.5 * (lo + hi);
    const double sx = rho * dot3(w, L->cam.right) / wn, sy = rho * dot3(w, L->cam.up) / wn;
    pixel_of(L, sx, sy, px, py);
    *rho_out_p = rho;
    return 0;
}

/* The screen radius of the shadow's edge (the last captured ray), by bisection. */
static double shadow_rho(const lens *L, double hi)
{
    double lo = 0.0;
    for (int i = 0; i < 48; i++) { /* rho to 2^-48 of the frame */
        const double mid = 0.5 * (lo + hi);
        if (phi_of(L, mid) < 0.0)
            lo = mid;
        else
            hi = mid;
    }
    return hi;
}

typedef struct {
    double px, py, rho, mu, stretch; /* image point, screen radius, magnification, mu_t/mu_r */
    umb_sky_star star;
} star_image;

/* Image measure per sky solid angle at screen radius rho: distant, screen area (M^2) /
 * dOmega = rho / (|sin Phi| |Phi'|); pinhole, camera solid angle / dOmega with rho = tan psi:
 * sin psi / ((1 + rho^2) |sin Phi| |Phi'|). Also the tangential over the radial stretch. */
static double magnification(const lens *L, double rho, double *stretch)
{
    const double phi = phi_of(L, rho), dphi = fabs(dphi_of(L, rho));
    if (L->cam.distant) {
        *stretch = rho / fabs(sin(phi)) * dphi;
        return rho / (fabs(sin(phi)) * dphi);
    }
    const double psi = atan(rho);
    *stretch = sin(psi) / fabs(sin(phi)) * dphi * (1.0 + rho * rho);
    return sin(psi) / ((1.0 + rho * rho) * fabs(sin(phi)) * dphi);
}

/* The primary (or, for order 1, the secondary) images of every star of the catalogue on
 * the image, into out (at most max); returns how many. */
static int all_images(const lens *L, const umb_sky *sky, double rho_sh, star_image *out,
                      int max)
{
    umb_sky_star stars[512];
    const double any[3] = {0, 0, 1};
    const int n = umb_sky_stars_near(sky, any, UMB_PI, 0.0, stars, 512);
    const double rho_max = 1.5 * L->cam.half_w;
    int m = 0;
    for (int i = 0; i < n && i < 512; i++) {
        const double g = acos(fmax(-1.0, fmin(1.0, dot3(stars[i].dir, L->cam.er))));
        /* direct and first wound images: Phi = g (same side) or 2 pi - g (the other), and
         * the next ones, 2 pi + g and 4 pi - g, near the shadow */
        const double targets[4] = {g, 2.0 * UMB_PI - g, 2.0 * UMB_PI + g, 4.0 * UMB_PI - g};
        const int signs[4] = {1, -1, 1, -1};
        for (int o = 0; o < 4 && m < max; o++) {
            star_image im;
            if (image_of(L, stars[i].dir, targets[o], signs[o], rho_sh * (1.0 + 1e-9), rho_max,
                         &im.px, &im.py, &im.rho) != 0)
                continue;
            im.mu = magnification(L, im.rho, &im.stretch);
            im.star = stars[i];
            out[m++] = im;
        }
    }
    return m;
}

/* Renders a star near the shadow and checks its image: compact (a point, not an arc, where
 * the lens stretches it tangentially), with the total flux mu times the star's flux. */
static void star_case(const char *yaml, const char *name, double density, int samples,
                      double rho_lo_px, double rho_hi_px, double min_stretch)
{
    lens L;
    if (lens_init(&L, yaml) != 0) {
        CHECK(0);
        return;
    }
    const double rho_sh = shadow_rho(&L, 2.0 * L.cam.half_w);
    /* A sparse catalogue (`density` stars per sr): the first seed with a star imaged at
     * rho_lo..rho_hi pixels outside the shadow, stretched >= min_stretch tangentially, with
     * no other image that matters within 12 pixels and 10 pixels inside the frame. */
    star_image im[2048], pick;
    int found = 0;
    unsigned seed = 0;
    for (seed = 1; seed < 40 && !found; seed++) {
        umb_sky_params p;
        umb_sky_params_defaults(&p);
        p.model = UMB_SKY_STARFIELD;
        p.seed = seed;
        p.density = density;
        umb_sky sky;
        char err[256];
        if (umb_sky_init(&sky, &p, err, sizeof err) != 0)
            break;
        const int n = all_images(&L, &sky, rho_sh, im, 2048);
        umb_sky_free(&sky);
        for (int i = 0; i < n && !found; i++) {
            const double out_px = (im[i].rho - rho_sh) / L.s;
            if (out_px < rho_lo_px || out_px > rho_hi_px || im[i].stretch < min_stretch)
                continue;
            if (im[i].px < 10 || im[i].py < 10 || im[i].px > L.cam.width - 10 ||
                im[i].py > L.cam.height - 10)
                continue;
            /* alone: no other image within 12 pixels with a thousandth of its flux (the
             * higher orders crowd the shadow's edge, each ~e^-2pi fainter than the last) */
            int alone = 1;
            for (int j = 0; j < n && alone; j++)
                alone = j == i || hypot(im[j].px - im[i].px, im[j].py - im[i].py) > 12.0 ||
                        im[j].mu * im[j].star.flux < 1e-3 * im[i].mu * im[i].star.flux;
            if (alone)
                pick = im[i], found = 1;
        }
    }
    seed--;
    CHECK(found);
    if (!found)
        return;
    char sets[3][64];
    snprintf(sets[0], sizeof sets[0], "sky.seed=%u", seed);
    snprintf(sets[1], sizeof sets[1], "image.samples=%d", samples);
    snprintf(sets[2], sizeof sets[2], "sky.density=%.17g", density);
    const char *set_ptrs[3] = {sets[0], sets[1], sets[2]};
    char full[1024];
    snprintf(full, sizeof full,
             "%ssky: {model: starfield, exposure: 0}\n"
             "output: {exposure: 0, aovs: []}\nintegrator: {method: analytic}\n", yaml);
    umb_scene sc;
    umb_image img;
    char err[512];
    if (umb_scene_load_string(full, "test", set_ptrs, 3, &sc, err, sizeof err) != 0 ||
        umb_render(&sc, 0, &img, NULL, NULL, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        CHECK(0);
        return;
    }
    /* The image's flux (image measure per pixel times the pixel's radiance) within 6 pixels
     * of the predicted point, its centroid, second moments and the part within 1.5 pixels. */
    double flux[3] = {0, 0, 0}, core = 0.0, m0 = 0.0, mx = 0.0, my = 0.0, mxx = 0.0, myy = 0.0,
           mxy = 0.0;
    const int W = img.width;
    for (int y = (int)pick.py - 7; y <= (int)pick.py + 7; y++)
        for (int x = (int)pick.px - 7; x <= (int)pick.px + 7; x++) {
            const double dx = x + 0.5 - pick.px, dy = y + 0.5 - pick.py;
            if (hypot(dx, dy) > 6.0)
                continue;
            double sx, sy;
            screen_of(&L, x + 0.5, y + 0.5, &sx, &sy);
            const double meas = L.cam.distant ? L.s * L.s
                                              : L.s * L.s / pow(1.0 + sx * sx + sy * sy, 1.5);
            for (int k = 0; k < 3; k++)
                flux[k] += img.rgba[k][(size_t)y * W + x] * meas;
            const double g = img.rgba[1][(size_t)y * W + x] * meas;
            m0 += g, mx += g * dx, my += g * dy, mxx += g * dx * dx, myy += g * dy * dy;
            mxy += g * dx * dy;
            if (hypot(dx, dy) <= 1.5)
                core += g;
        }
    mx /= m0, my /= m0;
    const double cxx = mxx / m0 - mx * mx, cyy = myy / m0 - my * my, cxy = mxy / m0 - mx * my;
    const double hh = 0.5 * (cxx + cyy), dd = hypot(0.5 * (cxx - cyy), cxy);
    const double major = sqrt(hh + dd), minor = sqrt(fmax(hh - dd, 0.0));
    /* What the lens gives: mu times the star's flux, a blackbody at nu_obs T. */
    double xyz[3], want[3];
    umb_blackbody_xyz(L.cam.nu_obs * pick.star.temperature, log(pick.star.solid_angle), xyz);
    umb_xyz_to_acescg(xyz, want);
    double rel = 0.0;
    for (int k = 0; k < 3; k++)
        rel = fmax(rel, fabs(flux[k] / (pick.mu * want[k]) - 1.0));
    printf("%s, %d samples: star %.1f px outside the shadow, stretched %.1f x tangentially: "
           "flux / (mu x unlensed) - 1 = %.2e, %.0f %% within 1.5 px, axes %.2f x %.2f px, "
           "centroid off by %.2f px\n",
           name, samples, (pick.rho - rho_sh) / L.s, pick.stretch, rel, 100.0 * core / m0, major,
           minor, hypot(mx, my));
    /* Tolerances. Flux: the kernel is normalised on the sky, so the image holds the flux
     * times the lens's own magnification, up to the sampling ripple of a Gaussian one sample
     * wide (0.4 % per axis, test_sky) and the variation of mu and of the beam across the
     * image (second order; ~1 % 10 pixels from the shadow): 3 %. Shape: the image is the
     * round Gaussian of one sample's beam, sd sqrt(1 / (pi N)) pixels, convolved with the
     * pixel's box (sd 0.29 px) -- axes ~0.4-0.6 px whatever the stretch (an unlensed
     * footprint would give an arc stretch times longer than wide). */
    CHECK_NEAR(rel, 0.0, 0.03);
    CHECK(core / m0 > 0.9);
    CHECK(major < 0.9 && major / minor < 1.6);
    CHECK(hypot(mx, my) < 0.5);
    umb_image_free(&img);
    umb_scene_free(&sc);
}

static void test_star_images(void)
{
    /* The static pinhole at 30 M (the shadow 36 pixels in radius), and the distant camera;
     * the fit (N >= 3) and differences (N < 3); three rolls move the star across a pixel. */
    const int ns[] = {1, 2, 4, 5};
    for (int q = 0; q < 4; q++)
        for (int r = 0; r < 3; r++) {
            char pin[256];
            snprintf(pin, sizeof pin,
                     "camera: {model: pinhole, distance: 30, fov: 50, inclination: 70, "
                     "roll: %g}\nimage: {width: 200, height: 200}\ndisk: {enabled: false}\n",
                     0.3 * r);
            star_case(pin, "pinhole", 20.0, ns[q], 8.0, 20.0, 3.0);
        }
    const char *far = "camera: {model: distant, screen: 30, inclination: 70}\n"
                      "image: {width: 200, height: 200}\ndisk: {enabled: false}\n";
    star_case(far, "distant", 2.0, 4, 6.0, 30.0, 3.0);
    star_case(far, "distant", 2.0, 1, 6.0, 30.0, 3.0);
}

int main(void)
{
    test_synthetic();
    test_distant_jacobian();
    test_star_images();
    CHECK_DONE();
}
