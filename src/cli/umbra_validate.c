/*
 * umbra_validate.c - the umbra-validate command: error against run time for every integrator.
 *
 *   umbra-validate [--quick] [--rays N] [--kerr-rays N] [--seed S] [--out DIR] [--no-scene]
 *                  [--no-kerr] [--repeat N]
 *   umbra-validate -h | --help | --version
 *
 * A fixed, seeded set of camera rays (pixels drawn at random from five cameras: far, close,
 * distant, inside the photon sphere, and one with no disk) is traced with every method - seed, rk4 at several fixed
 * steps, dopri5 at tolerances 1e-3 .. 1e-12, analytic - and each result is compared with the
 * analytic (closed-form, exact) trace of the same ray:
 *   r_hit   |r_hit - r_hit,exact| (M) where both end on the disk at the same crossing;
 *   g       |g - g_exact| of the redshift g = nu_obs / nu_gas (umb_disk_redshift, as render.c);
 *   dir     angle between the escape directions (radians) where both escape;
 *   wrong   rays whose end (sky, disk, horizon, unresolved) or crossing count differs;
 *   drift   the largest conserved-quantity drift |b^2 (u'^2 + u^2 (1-2u)) - 1| reported;
 * and the single-threaded wall time of the whole set (best of --repeat passes). Then a small
 * scene is rendered with each method through umb_render (one thread) and compared pixel by pixel
 * with the analytic render (wrong-class pixels, r_hit and redshift differences).
 *
 * Kerr (sets kerr*): a second seeded ray set (--kerr-rays, default as many as --rays) at spins
 * 0.5, 0.9, 0.998, 0.9999 and -0.9 from two distant and two ZAMO cameras each, disk from the
 * ISCO to 25 M, traced with umb_kerr_trace (dopri5) at tolerances 1e-4 .. 1e-13 and compared
 * with the closed form (umb_kx_trace, its own row "analytic"); a ray the closed form refuses
 * takes umb_kerr_trace at 1e-13 as its reference and is counted (rows kerr-fallback*). The
 * closed form is itself checked against umb_kerr_trace at 1e-13 on every ray, at a = 0 against
 * the Schwarzschild closed form, and at every spin against an independent Boyer-Lindquist RK4
 * step-doubling integrator (here). A 96 x 54 scene at a = 0.9 is rendered at a few tolerances
 * and compared with its 1e-13 render (the renderer's Kerr tracer is numerical).
 *
 * Writes DIR/work-precision.csv and DIR/work-precision.md (default DIR: out/validation, so
 * that a run never rewrites the committed validation/results unless --out names it);
 * validation/plot.sh turns the CSV into the plot. --quick: 300 rays, 320 Kerr rays, 48 x 27
 * scenes and one pass (about a second), for the CTest sanity check. Exit 0, 1 on an error, 2 on
 * a usage error.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "aov/aov_table.h"
#include "io/outfile.h"
#include "physics/constants.h"
#include "physics/disk.h"
#include "physics/geodesic.h"
#include "physics/kerr.h"
#include "physics/kerr_exact.h"
#include "render/camera.h"
#include "render/render.h"
#include "scene/scene.h"
#include "umbra_version.h"

#define PROG "umbra-validate"

typedef struct {
    const char *name;   /* seed, rk4, dopri5, analytic */
    umb_integrator m;
    double param;       /* rk4 step (rad) or dopri5 tolerance; 0 otherwise */
} method;

static const method METHODS[] = {
    {"seed", UMB_INTEGRATOR_SEED, 0},
    {"rk4", UMB_INTEGRATOR_RK4, 0.2},       {"rk4", UMB_INTEGRATOR_RK4, 0.1},
    {"rk4", UMB_INTEGRATOR_RK4, 0.05},      {"rk4", UMB_INTEGRATOR_RK4, 0.02},
    {"rk4", UMB_INTEGRATOR_RK4, 0.01},      {"rk4", UMB_INTEGRATOR_RK4, 0.005},
    {"dopri5", UMB_INTEGRATOR_DOPRI5, 1e-3}, {"dopri5", UMB_INTEGRATOR_DOPRI5, 1e-4},
    {"dopri5", UMB_INTEGRATOR_DOPRI5, 1e-5}, {"dopri5", UMB_INTEGRATOR_DOPRI5, 1e-6},
    {"dopri5", UMB_INTEGRATOR_DOPRI5, 1e-7}, {"dopri5", UMB_INTEGRATOR_DOPRI5, 1e-8},
    {"dopri5", UMB_INTEGRATOR_DOPRI5, 1e-9}, {"dopri5", UMB_INTEGRATOR_DOPRI5, 1e-10},
    {"dopri5", UMB_INTEGRATOR_DOPRI5, 1e-11}, {"dopri5", UMB_INTEGRATOR_DOPRI5, 1e-12},
    {"analytic", UMB_INTEGRATOR_ANALYTIC, 0},
};
#define NMETHODS ((int)(sizeof METHODS / sizeof METHODS[0]))

/* The cameras the rays come from: everyday views, a close one, and one inside r = 3. */
static const char *const CAMERAS[] = {
    "camera: {model: pinhole, distance: 40, fov: 50, inclination: 80}\n"
    "disk: {inner: isco, outer: 30}\n",
    "camera: {model: distant, screen: 40, inclination: 60}\n"
    "disk: {inner: isco, outer: 30}\n",
    "camera: {model: pinhole, distance: 10, fov: 120, inclination: 88}\n"
    "disk: {inner: 3, outer: 50}\n",
    "camera: {model: pinhole, distance: 2.5, fov: 150, inclination: 45}\n"
    "disk: {inner: 2, outer: 20}\n",
    /* no disk: every ray escapes or falls in, so the seed's escapes can be scored too */
    "camera: {model: pinhole, distance: 20, fov: 90, inclination: 70}\n"
    "disk: {enabled: false}\n",
};
#define NCAMERAS ((int)(sizeof CAMERAS / sizeof CAMERAS[0]))

/* The scene rendered with every method (pixels compared with the analytic render). */
static const char *SCENE = "camera: {model: pinhole, distance: 30, fov: 40, inclination: 80}\n"
                           "disk: {inner: isco, outer: 25, temperature: 8000}\n"
                           "output: {aovs: [hit, rhit, redshift, order]}\n";

typedef struct {
    umb_scene sc;
    umb_camera cam;
    umb_disk disk;
    umb_trace_opts base;
} camera_ctx;

typedef struct {
    umb_camera_ray cr;
    int cam;
} vray;

typedef struct {
    long n_rhit, n_dir, n_g;
    double rhit_max, rhit_med, g_max, g_med, dir_max, dir_med, drift_max;
    long wrong, unresolved;
    double seconds, steps_per_ray;
    long count;
} metrics;

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static uint64_t rng_state;
static double urand(void)
{
    rng_state ^= rng_state << 13, rng_state ^= rng_state >> 7, rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) * (1.0 / 9007199254740992.0);
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, long n)
{
    if (n <= 0)
        return 0.0;
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static int load(const char *yaml, const char *const *sets, int nsets, umb_scene *sc)
{
    char err[1024];
    if (umb_scene_load_string(yaml, PROG, sets, nsets, sc, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": scene refused: %s\n", err);
        return -1;
    }
    return 0;
}

static int camera_setup(camera_ctx *c, const char *yaml, int width, int height)
{
    char w[64], h[64];
    snprintf(w, sizeof w, "image.width=%d", width);
    snprintf(h, sizeof h, "image.height=%d", height);
    const char *sets[] = {w, h};
    if (load(yaml, sets, 2, &c->sc) != 0)
        return -1;
    umb_camera_init(&c->cam, &c->sc);
    umb_disk_init(&c->disk, 0.0, UMB_FLUX_NOVIKOV_THORNE, c->sc.disk.inner, c->sc.disk.outer,
                  c->sc.disk.temperature);
    const int disk = c->sc.disk.enabled;
    umb_trace_opts o = {UMB_INTEGRATOR_ANALYTIC, 0, 0, c->sc.integrator.max_steps, disk,
                        c->sc.disk.inner, c->sc.disk.outer, 1,
                        fmax(1.5 * (disk ? c->sc.disk.outer : 0.0), 40.0), 0}; /* as render.c */
    c->base = o;
    return 0;
}

/* Redshift g = E_obs / E_emit of a disk hit, as render.c computes it. */
static double redshift(const camera_ctx *c, const umb_camera_ray *cr, const umb_trace_result *r)
{
    const double b = cr->geo.schw.b;
    const umb_disk_photon p = {1.0, cr->geo.lambda, b * b, c->cam.nu_obs};
    return umb_disk_redshift(&c->disk, r->r_hit, &p, !r->outgoing_at_hit, NULL);
}

static double angle_between(const double a[3], const double b[3])
{
    const double cx = a[1] * b[2] - a[2] * b[1], cy = a[2] * b[0] - a[0] * b[2],
                 cz = a[0] * b[1] - a[1] * b[0];
    return atan2(sqrt(cx * cx + cy * cy + cz * cz), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

static umb_trace_opts opts_for(const camera_ctx *c, const method *m)
{
    umb_trace_opts o = c->base;
    o.method = m->m;
    o.tolerance = m->m == UMB_INTEGRATOR_DOPRI5 ? m->param : 1e-10;
    o.step = m->m == UMB_INTEGRATOR_RK4 ? m->param : 0.02;
    return o;
}

/* Traces every ray with method m (best of `repeat` timed passes) and compares with ref. */
static void run_rays(const camera_ctx *cams, const vray *rays, long n, const method *m,
                     const umb_trace_result *ref, umb_trace_result *out, int repeat,
                     metrics *mt, double *scratch)
{
    memset(mt, 0, sizeof *mt);
    mt->count = n;
    double best = INFINITY;
    for (int p = 0; p < repeat; p++) {
        const double t0 = now();
        for (long i = 0; i < n; i++) {
            const umb_trace_opts o = opts_for(&cams[rays[i].cam], m);
            umb_trace(&rays[i].cr.geo.schw, &o, &out[i]);
        }
        best = fmin(best, now() - t0);
    }
    mt->seconds = best;
    long steps = 0;
    for (long i = 0; i < n; i++) {
        steps += out[i].steps;
        mt->unresolved += out[i].hit == UMB_HIT_UNRESOLVED;
        mt->drift_max = fmax(mt->drift_max, out[i].drift);
    }
    mt->steps_per_ray = (double)steps / n;
    if (!ref)
        return;
    /* r_hit */
    long k = 0;
    for (long i = 0; i < n; i++) {
        const int same = out[i].hit == ref[i].hit && out[i].order == ref[i].order;
        mt->wrong += !same;
        if (same && ref[i].hit == UMB_HIT_DISK) {
            const double e = fabs(out[i].r_hit - ref[i].r_hit);
            scratch[k++] = e;
            mt->rhit_max = fmax(mt->rhit_max, e);
        }
    }
    mt->n_rhit = k;
    mt->rhit_med = median(scratch, k);
    /* g */
    k = 0;
    for (long i = 0; i < n; i++)
        if (out[i].hit == UMB_HIT_DISK && ref[i].hit == UMB_HIT_DISK &&
            out[i].order == ref[i].order) {
            const camera_ctx *c = &cams[rays[i].cam];
            const double e = fabs(redshift(c, &rays[i].cr, &out[i]) -
                                  redshift(c, &rays[i].cr, &ref[i]));
            scratch[k++] = e;
            mt->g_max = fmax(mt->g_max, e);
        }
    mt->n_g = k;
    mt->g_med = median(scratch, k);
    /* escape direction */
    k = 0;
    for (long i = 0; i < n; i++)
        if (out[i].hit == UMB_HIT_SKY && ref[i].hit == UMB_HIT_SKY && out[i].dir_valid &&
            ref[i].dir_valid) {
            const double e = angle_between(out[i].dir, ref[i].dir);
            scratch[k++] = e;
            mt->dir_max = fmax(mt->dir_max, e);
        }
    mt->n_dir = k;
    mt->dir_med = median(scratch, k);
}

/* Renders the scene with method m on one thread; compares with the analytic render. */
static int run_scene(const char *yaml, int width, int height, const method *m,
                     const umb_image *ref, umb_image *img, metrics *mt, double *scratch,
                     int repeat)
{
    char mset[64], pset[64], w[64], h[64];
    snprintf(mset, sizeof mset, "integrator.method=%s", m->name);
    if (m->m == UMB_INTEGRATOR_RK4)
        snprintf(pset, sizeof pset, "integrator.step=%.17g", m->param);
    else
        snprintf(pset, sizeof pset, "integrator.tolerance=%.17g",
                 m->m == UMB_INTEGRATOR_DOPRI5 ? m->param : 1e-10);
    snprintf(w, sizeof w, "image.width=%d", width);
    snprintf(h, sizeof h, "image.height=%d", height);
    const char *sets[] = {mset, pset, w, h};
    umb_scene sc;
    if (load(yaml, sets, 4, &sc) != 0)
        return -1;
    char err[256];
    double best = INFINITY;
    for (int p = 0; p < repeat; p++) { /* best of `repeat` renders: the machine is shared */
        if (p)
            umb_image_free(img);
        const int rc = umb_render(&sc, 1, img, NULL, NULL, err, sizeof err);
        if (rc != 0) {
            umb_scene_free(&sc);
            fprintf(stderr, PROG ": render failed: %s\n", err);
            return -1;
        }
        best = fmin(best, img->seconds);
    }
    umb_scene_free(&sc);
    memset(mt, 0, sizeof *mt);
    const long n = (long)width * height;
    mt->count = n;
    mt->seconds = best;
    mt->steps_per_ray = (double)img->steps / (double)img->rays;
    mt->unresolved = img->unresolved;
    mt->drift_max = img->drift_max;
    if (!ref)
        return 0;
    const float *hit = img->aov[UMB_CH_HIT], *rh = img->aov[UMB_CH_RHIT];
    const float *g = img->aov[UMB_CH_REDSHIFT], *ord = img->aov[UMB_CH_ORDER];
    long k = 0, kg = 0;
    for (long i = 0; i < n; i++) {
        const int same = hit[i] == ref->aov[UMB_CH_HIT][i] && ord[i] == ref->aov[UMB_CH_ORDER][i];
        mt->wrong += !same;
        if (same && hit[i] == (float)UMB_HIT_DISK) {
            const double e = fabs((double)rh[i] - ref->aov[UMB_CH_RHIT][i]);
            scratch[k++] = e;
            mt->rhit_max = fmax(mt->rhit_max, e);
            mt->g_max = fmax(mt->g_max, fabs((double)g[i] - ref->aov[UMB_CH_REDSHIFT][i]));
            kg++;
        }
    }
    mt->n_rhit = k, mt->n_g = kg;
    mt->rhit_med = median(scratch, k);
    return 0;
}

static void param_text(const method *m, char *buf, size_t len)
{
    if (m->m == UMB_INTEGRATOR_RK4)
        snprintf(buf, len, "step=%g", m->param);
    else if (m->m == UMB_INTEGRATOR_DOPRI5)
        snprintf(buf, len, "tol=%.0e", m->param);
    else if (m->m == UMB_INTEGRATOR_SEED)
        snprintf(buf, len, "125 steps");
    else
        snprintf(buf, len, "closed form");
}

static void csv_row(FILE *f, const char *set, const method *m, const metrics *t)
{
    fprintf(f, "%s,%s,%.17g,%ld,%.6g,%.6g,%.6g,%ld,%ld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n",
            set, m->name, m->param, t->count, t->seconds,
            t->count ? 1e6 * t->seconds / t->count : 0.0,
            t->steps_per_ray, t->unresolved, t->wrong, t->rhit_max, t->rhit_med, t->g_max,
            t->g_med, t->dir_max, t->dir_med, t->drift_max);
}

static void md_row(FILE *f, const method *m, const metrics *t, int scene)
{
    char p[64];
    param_text(m, p, sizeof p);
    if (!scene)
        fprintf(f, "| %s | %s | %.3g | %.1f | %ld | %ld | %.2g | %.2g | %.2g | %.2g | %.2g | %.2g |\n",
                m->name, p, 1e6 * t->seconds / t->count, t->steps_per_ray, t->wrong,
                t->unresolved, t->rhit_max, t->rhit_med, t->g_max, t->dir_max, t->dir_med,
                t->drift_max);
    else
        fprintf(f, "| %s | %s | %.3g | %.1f | %ld | %ld | %.2g | %.2g | %.2g |\n", m->name, p,
                1e3 * t->seconds, t->steps_per_ray, t->wrong, t->unresolved, t->rhit_max,
                t->rhit_med, t->g_max);
}

/* ======================================================================================== */
/* Kerr (umb_kerr_trace, dopri5, against the closed form umb_kx_trace)                      */
/*
 * The Kerr rays: pixels drawn at random from four cameras (two distant, two ZAMO pinholes) at
 * each spin of KERR_SPINS, disk from the ISCO to 25 M. Every ray is traced with umb_kerr_trace
 * at the tolerances of KERR_TOLS and compared with the closed-form trace (umb_kx_trace,
 * kerr_exact.h), the reference; a ray the closed form does not cover (it returns -1) takes
 * umb_kerr_trace at KERR_NUM_TOL as its reference instead, and is counted. The closed form is
 * itself checked against independent solutions: at a = 0 against the Schwarzschild closed form
 * (the same cameras, the same pixels), and at every spin of the set against umb_kerr_trace at
 * KERR_NUM_TOL on every ray and against a second integrator written here on a subset (bl_*:
 * Boyer-Lindquist theta and phi instead of the Cartesian sphere point, classical RK4 with step
 * doubling and Richardson extrapolation instead of Dormand-Prince; the one of
 * tests/test_kerr.c, with the disk added).
 */
static const double KERR_SPINS[] = {0.5, 0.9, 0.998, 0.9999, -0.9};
#define NKSPINS ((int)(sizeof KERR_SPINS / sizeof KERR_SPINS[0]))

static const char *const KERR_CAMERAS[] = {
    "camera: {model: distant, screen: 56, inclination: 60}\n",
    "camera: {model: distant, screen: 24, inclination: 17}\n",
    "camera: {model: pinhole, distance: 30, fov: 70, inclination: 85}\n",
    "camera: {model: pinhole, distance: 5, fov: 120, inclination: 30}\n",
};
#define NKCAMS ((int)(sizeof KERR_CAMERAS / sizeof KERR_CAMERAS[0]))
#define KERR_CAMERA_TEXT                                                                    \
    "distant at inclination 60 (screen 56 M), distant at inclination 17 (screen 24 M), ZAMO " \
    "pinhole at 30 M (inclination 85, fov 70), ZAMO pinhole at 5 M (inclination 30, fov 120)"

static const double KERR_TOLS[] = {1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12,
                                   1e-13};
#define NKTOLS ((int)(sizeof KERR_TOLS / sizeof KERR_TOLS[0]))
/* The numerical tracer's tightest setting: the fallback reference, the scene's reference, and
 * the tolerance of the Boyer-Lindquist check */
#define KERR_NUM_TOL 1e-13
/* Step cap of the Boyer-Lindquist reference (bl_trace: RK4 with step doubling, so many more
 * steps than dopri5 at the same tolerance): far above what a ray takes, only to bound one that
 * never ends (the scene's integrator.max_steps is sized for dopri5). */
#define BL_MAX_STEPS 3000000L
static const double KERR_SCENE_TOLS[] = {1e-4, 1e-6, 1e-8, 1e-10, 1e-11, 1e-12};
#define NKSTOLS ((int)(sizeof KERR_SCENE_TOLS / sizeof KERR_SCENE_TOLS[0]))

/* The Kerr scene, rendered at KERR_SCENE_TOLS and compared with its KERR_NUM_TOL render (the
 * renderer traces Kerr numerically). */
static const char *KERR_SCENE = "spacetime: {spin: 0.9}\n"
                                "camera: {model: pinhole, distance: 30, fov: 40, inclination: 80}\n"
                                "disk: {inner: isco, outer: 25, temperature: 8000}\n"
                                "output: {aovs: [hit, rhit, redshift, order]}\n";

typedef struct {
    umb_scene sc;
    umb_camera cam;      /* as the renderer builds it (spin 0: the Schwarzschild camera) */
    umb_camera kcam;     /* the same camera with Kerr rays (at spin 0 too: the a = 0 check) */
    umb_disk disk;       /* the disk at this spin, for both tracers */
    umb_trace_opts kopts;   /* umb_kerr_trace: dopri5, disk, escape direction wanted */
    umb_trace_opts aopts;   /* spin 0 only: umb_trace, closed form */
    double spin;
} kcam_ctx;

typedef struct {
    umb_camera_ray cr;   /* Kerr ray in cr.geo.kerr; at spin 0 the Schwarzschild one, geo.schw */
    umb_camera_ray sr;
    int ctx;
} kvray;

static int kcam_setup(kcam_ctx *c, const char *cam_yaml, double spin, int width, int height)
{
    char yaml[512], sp[64], w[64], h[64];
    snprintf(yaml, sizeof yaml, "%sdisk: {inner: isco, outer: 25}\n", cam_yaml);
    snprintf(sp, sizeof sp, "spacetime.spin=%.17g", spin);
    snprintf(w, sizeof w, "image.width=%d", width);
    snprintf(h, sizeof h, "image.height=%d", height);
    const char *sets[] = {sp, w, h};
    if (load(yaml, sets, 3, &c->sc) != 0)
        return -1;
    c->spin = spin;
    umb_camera_init(&c->cam, &c->sc);
    c->kcam = c->cam;
    c->kcam.st.kind = UMB_SPACETIME_KERR; /* spin 0: Kerr rays, umb_kerr_ray_* at a = 0 */
    /* the disk edges as render.c passes them to the Kerr disk */
    const double r_in = fmax(c->sc.disk.inner, umb_kerr_horizon(spin) * (1.0 + 1e-9));
    if (umb_disk_init(&c->disk, spin, UMB_FLUX_NOVIKOV_THORNE, r_in, c->sc.disk.outer,
                      c->sc.disk.temperature) != 0) {
        fprintf(stderr, PROG ": Kerr disk %g..%g refused at spin %g\n", r_in, c->sc.disk.outer,
                spin);
        return -1;
    }
    umb_trace_opts o = {UMB_INTEGRATOR_DOPRI5, KERR_NUM_TOL, 0.02, c->sc.integrator.max_steps,
                        1, c->sc.disk.inner, c->sc.disk.outer, 1, 40.0, 0};
    c->kopts = o;
    o.method = UMB_INTEGRATOR_ANALYTIC;
    o.r_start = fmax(1.5 * c->sc.disk.outer, 40.0);
    c->aopts = o;
    return 0;
}

/* g = 1 / nu_gas of a Kerr disk hit (rays normalised to unit energy at the camera), as
 * render.c; NaN where there is no disk hit. */
static double kerr_g(const kcam_ctx *c, const umb_kerr_ray *kr, const umb_trace_result *r)
{
    if (r->hit != UMB_HIT_DISK)
        return NAN;
    const umb_disk_photon p = {kr->e, kr->lz, umb_disk_carter_k(kr->a, kr->e, kr->lz, kr->q), 1.0};
    return umb_disk_redshift(&c->disk, r->r_hit, &p, !r->outgoing_at_hit, NULL);
}

/* Traces rays [lo, hi) with umb_kerr_trace at tolerance tol; returns the wall time. */
static double kerr_trace_set(const kcam_ctx *cx, const kvray *rays, long lo, long hi,
                             double tol, umb_trace_result *out)
{
    const double t0 = now();
    for (long i = lo; i < hi; i++) {
        umb_trace_opts o = cx[rays[i].ctx].kopts;
        o.tolerance = tol;
        umb_kerr_trace(&rays[i].cr.geo.kerr, &o, &out[i], NULL);
    }
    return now() - t0;
}

/* Compares out[i] with ref[i] (g_out, g_ref: their redshifts, NaN off the disk) for i in
 * [lo, hi); the work counts (steps, unresolved, drift) are out's. seconds is left to the caller. */
static void compare_set(const umb_trace_result *ref, const umb_trace_result *out,
                        const double *g_ref, const double *g_out, long lo, long hi, metrics *mt,
                        double *scratch)
{
    memset(mt, 0, sizeof *mt);
    mt->count = hi - lo;
    long steps = 0;
    for (long i = lo; i < hi; i++) {
        steps += out[i].steps;
        mt->unresolved += out[i].hit == UMB_HIT_UNRESOLVED;
        mt->drift_max = fmax(mt->drift_max, out[i].drift);
    }
    mt->steps_per_ray = mt->count ? (double)steps / mt->count : 0.0;
    long k = 0;
    for (long i = lo; i < hi; i++) {
        const int same = out[i].hit == ref[i].hit && out[i].order == ref[i].order;
        mt->wrong += !same;
        if (same && ref[i].hit == UMB_HIT_DISK) {
            const double e = fabs(out[i].r_hit - ref[i].r_hit);
            scratch[k++] = e;
            mt->rhit_max = fmax(mt->rhit_max, e);
        }
    }
    mt->n_rhit = k;
    mt->rhit_med = median(scratch, k);
    k = 0;
    for (long i = lo; i < hi; i++)
        if (out[i].hit == UMB_HIT_DISK && ref[i].hit == UMB_HIT_DISK &&
            out[i].order == ref[i].order) {
            const double e = fabs(g_out[i] - g_ref[i]);
            scratch[k++] = e;
            mt->g_max = fmax(mt->g_max, e);
        }
    mt->n_g = k;
    mt->g_med = median(scratch, k);
    k = 0;
    for (long i = lo; i < hi; i++)
        if (out[i].hit == UMB_HIT_SKY && ref[i].hit == UMB_HIT_SKY && out[i].dir_valid &&
            ref[i].dir_valid) {
            const double e = angle_between(out[i].dir, ref[i].dir);
            scratch[k++] = e;
            mt->dir_max = fmax(mt->dir_max, e);
        }
    mt->n_dir = k;
    mt->dir_med = median(scratch, k);
}

/* ---- The independent reference: Boyer-Lindquist RK4 with step doubling ---------------- */

typedef struct {
    double a, e, l, q, c, k;
    int nerr; /* components under error control: 5 with phi, 4 without */
} bl_ctx;

/* y = (u, du/ds, theta, dtheta/ds, phi) in backward Mino time s (as tests/test_kerr.c). */
static void bl_rhs(const bl_ctx *c, const double *y, double *d)
{
    const double u = y[0], th = y[2];
    const double s = sin(th), co = cos(th), a = c->a;
    d[0] = y[1];
    /* u'' = U'(u)/2, U = (E + c u^2)^2 - K u^2 (1 - 2u + a^2 u^2) */
    d[1] = 2.0 * c->c * u * (c->e + c->c * u * u) -
           c->k * u * (1.0 - 3.0 * u + 2.0 * a * a * u * u);
    d[2] = y[3];
    /* theta'' = Theta'(theta)/2, Theta = Q + a^2 E^2 cos^2 - L^2 cot^2 (Carter 1968) */
    d[3] = -a * a * c->e * c->e * s * co + c->l * c->l * co / (s * s * s);
    /* dphi/dl = a ((r^2 + a^2) E - a L)/Delta - a E + L/sin^2, in u, reversed */
    const double dlu = 1.0 - 2.0 * u + a * a * u * u;
    d[4] = -(a * ((1.0 + a * a * u * u) * c->e - a * c->l * u * u) / dlu - a * c->e +
             c->l / (s * s));
}

static void bl_rk4(const bl_ctx *c, const double *y, double h, double *out)
{
    double k1[5], k2[5], k3[5], k4[5], t[5];
    bl_rhs(c, y, k1);
    for (int i = 0; i < 5; i++)
        t[i] = y[i] + 0.5 * h * k1[i];
    bl_rhs(c, t, k2);
    for (int i = 0; i < 5; i++)
        t[i] = y[i] + 0.5 * h * k2[i];
    bl_rhs(c, t, k3);
    for (int i = 0; i < 5; i++)
        t[i] = y[i] + h * k3[i];
    bl_rhs(c, t, k4);
    for (int i = 0; i < 5; i++)
        out[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

/* One step of length h, doubled and Richardson-extrapolated (fifth order); returns the error
 * norm (max over the controlled components of |e| / (tol (1 + |y|))). */
static double bl_step(const bl_ctx *c, const double *y, double h, double tol, double *out)
{
    double full[5], half[5], two[5];
    bl_rk4(c, y, h, full);
    bl_rk4(c, y, 0.5 * h, half);
    bl_rk4(c, half, 0.5 * h, two);
    double err = 0.0;
    for (int i = 0; i < 5; i++) {
        const double e = (two[i] - full[i]) / 15.0;
        out[i] = two[i] + e;
        if (i < c->nerr)
            err = fmax(err, fabs(e) / (tol * (1.0 + fabs(two[i]))));
    }
    return isfinite(err) ? err : INFINITY;
}

/* Traces the backward ray to a disk hit (opts->disk, r_in..r_out), an escape (u = 0, with its
 * direction) or capture (r <= r+ (1 + 1e-9), as kerr.c), counting the equatorial crossings;
 * fills hit, order, r_hit, outgoing_at_hit, dir, dir_valid and steps of res. */
static void bl_trace(const umb_kerr_ray *ray, const umb_trace_opts *opts, double tol,
                     int with_phi, long max_steps, umb_trace_result *res)
{
    memset(res, 0, sizeof *res);
    res->hit = UMB_HIT_UNRESOLVED;
    bl_ctx c = {ray->a, ray->e, ray->lz, ray->q, 0, 0, with_phi ? 5 : 4};
    c.c = c.a * (c.a * c.e - c.l);
    c.k = c.q + (c.l - c.a * c.e) * (c.l - c.a * c.e);
    const double st = sin(ray->theta_o), ct = cos(ray->theta_o);
    const double eth[3] = {ct, 0.0, -st};
    double y[5] = {ray->u0, ray->du0, ray->theta_o,
                   ray->dn0[0] * eth[0] + ray->dn0[1] * eth[1] + ray->dn0[2] * eth[2], 0.0};
    const double rp = 1.0 + sqrt(1.0 - c.a * c.a);
    const double ucap = 1.0 / rp / (1.0 + 1e-9);
    const double wn = sqrt(fmax(0.0, c.q + c.l * c.l + c.a * c.a * c.e * c.e));
    double h = 1e-4 / (wn + 1.0);
    /* side of the equatorial plane, as the tracer: the start point is not a crossing */
    int side = cos(y[2]) > 1e-15 ? 1 : cos(y[2]) < -1e-15 ? -1 : (y[3] < 0.0 ? 1 : -1);
    for (long it = 0; it < max_steps; it++) {
        double hh = fmin(h, 0.25 / (wn + 1e-300)), y1[5], ys[5];
        res->steps++;
        const double err = bl_step(&c, y, hh, tol, y1);
        if (!(err <= 1.0)) {
            h = hh * fmax(0.1, 0.9 * pow(err, -0.2));
            continue;
        }
        h = hh * fmin(4.0, 0.9 * pow(fmax(err, 1e-30), -0.2));
        if (side * cos(y1[2]) < 0.0) {
            /* Newton on the step length for theta = pi/2, from the secant estimate */
            const double c0 = fmax(0.0, side * cos(y[2]));
            double s = hh * c0 / (c0 - side * cos(y1[2]));
            for (int k = 0; k < 30; k++) {
                bl_step(&c, y, s, tol, ys);
                const double ds = -(ys[2] - 0.5 * UMB_PI) / ys[3];
                s += ds;
                if (!(fabs(ds) >= 1e-16 * fabs(s)))
                    break;
            }
            bl_step(&c, y, s, tol, ys);
            if (ys[0] > 0.0 && ys[0] < ucap) { /* before the escape or capture, if any */
                const double r = 1.0 / ys[0];
                if (opts->disk && r >= opts->r_in && r <= opts->r_out) {
                    res->hit = UMB_HIT_DISK;
                    res->r_hit = r;
                    res->outgoing_at_hit = ys[1] < 0.0;
                    return;
                }
                res->order++;
                side = -side;
                memcpy(y, ys, sizeof y);
                continue;
            }
        }
        if (y1[0] >= ucap) {
            res->hit = UMB_HIT_HORIZON;
            return;
        }
        if (y1[0] <= 0.0) {
            double s = hh * y[0] / (y[0] - y1[0]);
            for (int k = 0; k < 30; k++) {
                bl_step(&c, y, s, tol, ys);
                const double ds = -ys[0] / ys[1];
                s += ds;
                if (!(fabs(ds) >= 1e-16 * fabs(s)))
                    break;
            }
            bl_step(&c, y, s, tol, ys);
            res->hit = UMB_HIT_SKY;
            res->dir[0] = sin(ys[2]) * cos(ys[4]);
            res->dir[1] = sin(ys[2]) * sin(ys[4]);
            res->dir[2] = cos(ys[2]);
            res->dir_valid = 1;
            return;
        }
        memcpy(y, y1, sizeof y);
    }
}

static void kerr_method(method *m, double tol)
{
    m->name = "dopri5";
    m->m = UMB_INTEGRATOR_DOPRI5;
    m->param = tol;
}

static void md_check_row(FILE *f, const char *what, const char *against, const metrics *t)
{
    fprintf(f, "| %s | %s | %ld | %ld | %ld | %.2g | %.2g | %.2g | %.2g | %.2g | %.2g |\n", what,
            against, t->count, t->wrong, t->unresolved, t->rhit_max, t->rhit_med, t->g_max,
            t->dir_max, t->dir_med, t->drift_max);
}

/* Traces rays [lo, hi) with the closed form (umb_kx_trace); a ray it refuses is marked in
 * refused[] and out[i] left as it was. Returns the wall time. */
static double kx_trace_set(const kcam_ctx *cx, const kvray *rays, long lo, long hi,
                           umb_trace_result *out, unsigned char *refused)
{
    const double t0 = now();
    for (long i = lo; i < hi; i++)
        refused[i] = umb_kx_trace(&rays[i].cr.geo.kerr, &cx[rays[i].ctx].kopts, &out[i], NULL) != 0;
    return now() - t0;
}

static void kx_method(method *m)
{
    m->name = "analytic";
    m->m = UMB_INTEGRATOR_ANALYTIC;
    m->param = 0.0;
}

/* The Kerr part of the study: rays, reference checks, scene; rows into csv and md. */
static int run_kerr(FILE *csv, FILE *md, long nk, uint64_t seed, int repeat, int quick,
                    int scene)
{
    const int nctx = NKSPINS * NKCAMS;
    kcam_ctx *kc = calloc((size_t)nctx, sizeof *kc), *k0 = calloc(NKCAMS, sizeof *k0);
    if (!kc || !k0)
        return -1;
    for (int s = 0; s < NKSPINS; s++)
        for (int c = 0; c < NKCAMS; c++)
            if (kcam_setup(&kc[s * NKCAMS + c], KERR_CAMERAS[c], KERR_SPINS[s], 320, 180) != 0)
                return -1;
    for (int c = 0; c < NKCAMS; c++)
        if (kcam_setup(&k0[c], KERR_CAMERAS[c], 0.0, 320, 180) != 0)
            return -1;
    const long n0 = quick ? 200 : (nk / 4 > 200 ? nk / 4 : 200); /* a = 0 check */
    const long nbl_spin = quick ? 10 : (nk / 80 > 10 ? nk / 80 : 10); /* BL check, per spin */
    const long nmax = nk > n0 ? nk : n0;
    kvray *kr = malloc(sizeof *kr * nk), *kz = malloc(sizeof *kz * n0);
    /* ref: the closed form (or the fallback); num: umb_kerr_trace at KERR_NUM_TOL; res: the
     * tolerance under test; cref, cres: the checks' pairs */
    umb_trace_result *ref = malloc(sizeof *ref * nk), *num = malloc(sizeof *num * nk);
    umb_trace_result *res = malloc(sizeof *res * nk);
    umb_trace_result *cref = malloc(sizeof *cref * nmax), *cres = malloc(sizeof *cres * nmax);
    double *gref = malloc(sizeof *gref * nk), *gnum = malloc(sizeof *gnum * nk);
    double *gout = malloc(sizeof *gout * nmax), *gcref = malloc(sizeof *gcref * nmax);
    unsigned char *refused = malloc(nmax), *refused0 = malloc(n0);
    double *scratch = malloc(sizeof *scratch * (nmax > 96 * 54 ? nmax : 96 * 54));
    if (!kr || !kz || !ref || !num || !res || !cref || !cres || !gref || !gnum || !gout ||
        !gcref || !refused || !refused0 || !scratch) {
        fprintf(stderr, PROG ": out of memory\n");
        return -1;
    }
    /* A stream of its own: the Kerr set depends on the seed and --kerr-rays only. */
    rng_state = (seed ? seed : 1) ^ 0x6B657272ull;
    long lo[NKSPINS + 1];
    for (int s = 0; s <= NKSPINS; s++)
        lo[s] = (long)((long long)s * nk / NKSPINS);
    for (int s = 0; s < NKSPINS; s++)
        for (long i = lo[s]; i < lo[s + 1]; i++) {
            kr[i].ctx = s * NKCAMS + (int)((i - lo[s]) % NKCAMS);
            const umb_camera *cam = &kc[kr[i].ctx].kcam;
            umb_camera_generate(cam, urand() * cam->width, urand() * cam->height, &kr[i].cr);
        }
    for (long i = 0; i < n0; i++) {
        kz[i].ctx = (int)(i % NKCAMS);
        const umb_camera *cam = &k0[kz[i].ctx].cam;
        const double px = urand() * cam->width, py = urand() * cam->height;
        umb_camera_generate(&k0[kz[i].ctx].kcam, px, py, &kz[i].cr);
        umb_camera_generate(cam, px, py, &kz[i].sr);
    }

    /* The closed form first (the reference), then every tolerance. The timed passes run one
     * after the other over all the rows, not row by row, so a burst of load on a shared machine
     * spoils one pass of several rows rather than every pass of one; the time is the best
     * pass. Results do not change from pass to pass: the comparisons come from the first.
     * Row KX is the closed form; its time leaves out the fallback of the rays it refuses
     * (their refusal is in it), which is timed on its own. */
    enum { KX = NKTOLS };
    metrics mall[NKTOLS + 1], mspin[NKTOLS + 1][NKSPINS];
    double tbest[NKTOLS + 1][NKSPINS], t_fall[NKSPINS];
    long nfall[NKSPINS], kx_steps[NKSPINS], kx_cov[NKSPINS];
    for (int t = 0; t <= NKTOLS; t++)
        for (int s = 0; s < NKSPINS; s++)
            tbest[t][s] = INFINITY;
    printf("kerr: %ld rays, %d spins x %d cameras, %d passes\n", nk, NKSPINS, NKCAMS, repeat);
    for (int p = 0; p < repeat; p++)
        for (int tt = 0; tt <= NKTOLS; tt++) {
            const int t = tt == 0 ? KX : tt - 1;
            /* the last tolerance (KERR_NUM_TOL) is kept for the fallback and the check */
            umb_trace_result *out = t == KX ? ref : t == NKTOLS - 1 ? num : res;
            for (int s = 0; s < NKSPINS; s++)
                tbest[t][s] = fmin(tbest[t][s],
                                   t == KX ? kx_trace_set(kc, kr, lo[s], lo[s + 1], ref, refused)
                                           : kerr_trace_set(kc, kr, lo[s], lo[s + 1],
                                                            KERR_TOLS[t], out));
            if (p)
                continue;
            if (t == KX) {
                /* the rays the closed form refuses: umb_kerr_trace at KERR_NUM_TOL instead */
                for (int s = 0; s < NKSPINS; s++) {
                    nfall[s] = kx_steps[s] = kx_cov[s] = 0;
                    const double t0 = now();
                    for (long i = lo[s]; i < lo[s + 1]; i++)
                        if (refused[i]) {
                            umb_trace_opts o = kc[kr[i].ctx].kopts;
                            o.tolerance = KERR_NUM_TOL;
                            umb_kerr_trace(&kr[i].cr.geo.kerr, &o, &ref[i], NULL);
                            nfall[s]++;
                        } else {
                            kx_steps[s] += ref[i].steps;
                            kx_cov[s]++;
                        }
                    t_fall[s] = now() - t0;
                }
                for (long i = 0; i < nk; i++)
                    gref[i] = kerr_g(&kc[kr[i].ctx], &kr[i].cr.geo.kerr, &ref[i]);
            }
            double *go = t == NKTOLS - 1 ? gnum : gout;
            for (long i = 0; i < nk; i++)
                go[i] = kerr_g(&kc[kr[i].ctx], &kr[i].cr.geo.kerr, &out[i]);
            compare_set(ref, out, gref, go, 0, nk, &mall[t], scratch);
            for (int s = 0; s < NKSPINS; s++)
                compare_set(ref, out, gref, go, lo[s], lo[s + 1], &mspin[t][s], scratch);
        }
    /* the closed form's work: steps (crossings evaluated plus one) and unresolved rays over
     * the rays it traced, not the fallback's */
    long fall_all = 0, cov_all = 0, kxs_all = 0;
    double tf_all = 0.0;
    for (int s = 0; s < NKSPINS; s++) {
        long unres = 0;
        for (long i = lo[s]; i < lo[s + 1]; i++)
            unres += !refused[i] && ref[i].hit == UMB_HIT_UNRESOLVED;
        mspin[KX][s].unresolved = unres;
        mspin[KX][s].steps_per_ray = kx_cov[s] ? (double)kx_steps[s] / kx_cov[s] : 0.0;
        mspin[KX][s].drift_max = 0.0;
        fall_all += nfall[s], cov_all += kx_cov[s], kxs_all += kx_steps[s], tf_all += t_fall[s];
    }
    mall[KX].unresolved = 0;
    for (int s = 0; s < NKSPINS; s++)
        mall[KX].unresolved += mspin[KX][s].unresolved;
    mall[KX].steps_per_ray = cov_all ? (double)kxs_all / cov_all : 0.0;
    mall[KX].drift_max = 0.0;
    for (int t = 0; t <= NKTOLS; t++) {
        mall[t].seconds = 0.0;
        for (int s = 0; s < NKSPINS; s++) {
            mspin[t][s].seconds = tbest[t][s];
            mall[t].seconds += tbest[t][s];
        }
    }
    for (int t = 0; t <= NKTOLS; t++) {
        method m;
        if (t == KX)
            kx_method(&m);
        else
            kerr_method(&m, KERR_TOLS[t]);
        csv_row(csv, "kerr", &m, &mall[t]);
        const metrics *q = &mall[t];
        char p[64];
        param_text(&m, p, sizeof p);
        printf("%-9s %-12s %9.3g %9.1f %6ld %6ld %10.3g %10.3g %10.3g %10.3g\n", "kerr", p,
               1e6 * q->seconds / nk, q->steps_per_ray, q->wrong, q->unresolved, q->rhit_max,
               q->g_max, q->dir_max, q->drift_max);
    }
    for (int s = 0; s < NKSPINS; s++)
        for (int t = 0; t <= NKTOLS; t++) {
            char set[32];
            snprintf(set, sizeof set, "kerr-a%g", KERR_SPINS[s]);
            method m;
            if (t == KX)
                kx_method(&m);
            else
                kerr_method(&m, KERR_TOLS[t]);
            csv_row(csv, set, &m, &mspin[t][s]);
        }
    /* The fallback: rays the closed form refused, traced at KERR_NUM_TOL (rays: how many). */
    {
        method m;
        kerr_method(&m, KERR_NUM_TOL);
        metrics mf;
        memset(&mf, 0, sizeof mf);
        mf.count = fall_all, mf.seconds = tf_all;
        csv_row(csv, "kerr-fallback", &m, &mf);
        for (int s = 0; s < NKSPINS; s++) {
            char set[48];
            snprintf(set, sizeof set, "kerr-fallback-a%g", KERR_SPINS[s]);
            memset(&mf, 0, sizeof mf);
            mf.count = nfall[s], mf.seconds = t_fall[s];
            csv_row(csv, set, &m, &mf);
        }
        printf("kerr closed form: %ld of %ld rays refused, traced with umb_kerr_trace at %.0e "
               "instead\n", fall_all, nk, KERR_NUM_TOL);
    }

    /* Check 1, every spin, every ray the closed form covers: the closed form against
     * umb_kerr_trace at KERR_NUM_TOL (the pairs packed, spin by spin). */
    metrics mnum, mnums[NKSPINS];
    {
        long k = 0, jlo[NKSPINS + 1];
        for (int s = 0; s < NKSPINS; s++) {
            jlo[s] = k;
            for (long i = lo[s]; i < lo[s + 1]; i++)
                if (!refused[i]) {
                    cres[k] = ref[i], cref[k] = num[i];
                    gout[k] = gref[i], gcref[k] = gnum[i];
                    k++;
                }
        }
        jlo[NKSPINS] = k;
        method m;
        kerr_method(&m, KERR_NUM_TOL);
        compare_set(cref, cres, gcref, gout, 0, k, &mnum, scratch);
        mnum.seconds = mall[KX].seconds;
        csv_row(csv, "kerr-check", &m, &mnum);
        for (int s = 0; s < NKSPINS; s++) {
            char set[32];
            snprintf(set, sizeof set, "kerr-check-a%g", KERR_SPINS[s]);
            compare_set(cref, cres, gcref, gout, jlo[s], jlo[s + 1], &mnums[s], scratch);
            mnums[s].seconds = tbest[KX][s];
            csv_row(csv, set, &m, &mnums[s]);
        }
        printf("kerr check closed form vs umb_kerr_trace at %.0e: %ld rays, wrong %ld, rhit_max "
               "%.3g, g_max %.3g, dir_max %.3g\n", KERR_NUM_TOL, k, mnum.wrong, mnum.rhit_max,
               mnum.g_max, mnum.dir_max);
    }

    /* Check 2, a = 0: the closed form against the Schwarzschild closed form. */
    metrics m0;
    long fall0 = 0;
    {
        for (long i = 0; i < n0; i++)
            umb_trace(&kz[i].sr.geo.schw, &k0[kz[i].ctx].aopts, &cref[i]);
        const double t0 = now();
        for (long i = 0; i < n0; i++)
            refused0[i] =
                umb_kx_trace(&kz[i].cr.geo.kerr, &k0[kz[i].ctx].kopts, &cres[i], NULL) != 0;
        const double t_k0 = now() - t0;
        for (long i = 0; i < n0; i++) {
            const kcam_ctx *c = &k0[kz[i].ctx];
            if (refused0[i]) { /* as the rays above */
                umb_kerr_trace(&kz[i].cr.geo.kerr, &c->kopts, &cres[i], NULL);
                fall0++;
            }
            gout[i] = kerr_g(c, &kz[i].cr.geo.kerr, &cres[i]);
            gcref[i] = NAN;
            if (cref[i].hit == UMB_HIT_DISK) { /* as render.c at spin 0 */
                const double b = kz[i].sr.geo.schw.b;
                const umb_disk_photon p = {1.0, kz[i].sr.geo.lambda, b * b, c->cam.nu_obs};
                gcref[i] = umb_disk_redshift(&c->disk, cref[i].r_hit, &p,
                                             !cref[i].outgoing_at_hit, NULL);
            }
        }
        compare_set(cref, cres, gcref, gout, 0, n0, &m0, scratch);
        m0.seconds = t_k0;
        method an;
        kx_method(&an);
        csv_row(csv, "kerr-check", &an, &m0);
        printf("kerr check a=0 closed form vs Schwarzschild closed form: %ld rays (%ld refused), "
               "wrong %ld, rhit_max %.3g, g_max %.3g, dir_max %.3g\n", n0, fall0, m0.wrong,
               m0.rhit_max, m0.g_max, m0.dir_max);
    }

    /* Check 3, every spin: the closed form against the Boyer-Lindquist RK4 integrator on a
     * subset (nbl_spin rays a spin, all cameras). */
    metrics mbl, mbls[NKSPINS];
    long nbl = 0, bl_nophi = 0, bl_excluded = 0, bl_steps = 0, bl_fall = 0;
    double t_bl = 0.0;
    long jlo[NKSPINS + 1];
    {
        for (int s = 0; s < NKSPINS; s++) {
            jlo[s] = nbl;
            const long size = lo[s + 1] - lo[s];
            long qstep = size / NKCAMS / nbl_spin;
            if (qstep < 1)
                qstep = 1;
            for (long j = 0; j < nbl_spin; j++) {
                const long i = lo[s] + NKCAMS * (j * qstep) + (j % NKCAMS);
                if (i >= lo[s + 1])
                    break;
                const kcam_ctx *c = &kc[kr[i].ctx];
                umb_trace_result b;
                const double t0 = now();
                bl_trace(&kr[i].cr.geo.kerr, &c->kopts, KERR_NUM_TOL, 1, BL_MAX_STEPS, &b);
                if (b.hit == UMB_HIT_UNRESOLVED) {
                    /* phi out of the error control (it diverges at the horizon): class only */
                    bl_trace(&kr[i].cr.geo.kerr, &c->kopts, KERR_NUM_TOL, 0, BL_MAX_STEPS, &b);
                    b.dir_valid = 0;
                    bl_nophi++;
                }
                t_bl += now() - t0;
                bl_steps += b.steps;
                if (b.hit == UMB_HIT_UNRESOLVED) {
                    bl_excluded++;
                    continue;
                }
                bl_fall += refused[i];
                cref[nbl] = b;
                cres[nbl] = ref[i];
                gcref[nbl] = kerr_g(c, &kr[i].cr.geo.kerr, &b);
                gout[nbl] = gref[i];
                nbl++;
            }
        }
        jlo[NKSPINS] = nbl;
        const method bl = {"bl-rk4", UMB_INTEGRATOR_RK4, KERR_NUM_TOL};
        compare_set(cref, cres, gcref, gout, 0, nbl, &mbl, scratch);
        csv_row(csv, "kerr-check", &bl, &mbl);
        for (int s = 0; s < NKSPINS; s++) {
            char set[32];
            snprintf(set, sizeof set, "kerr-check-a%g", KERR_SPINS[s]);
            compare_set(cref, cres, gcref, gout, jlo[s], jlo[s + 1], &mbls[s], scratch);
            csv_row(csv, set, &bl, &mbls[s]);
        }
        printf("kerr check closed form vs Boyer-Lindquist RK4: %ld rays (%ld with phi out of the "
               "error control, %ld excluded, %ld whose reference is the fallback), wrong %ld, "
               "rhit_max %.3g, g_max %.3g, dir_max %.3g; %.0f us/ray, %.0f steps/ray\n",
               nbl, bl_nophi, bl_excluded, bl_fall, mbl.wrong, mbl.rhit_max, mbl.g_max,
               mbl.dir_max, 1e6 * t_bl / (nbl + bl_excluded),
               (double)bl_steps / (nbl + bl_excluded));
    }

    /* Markdown: the Kerr rays, per spin, the reference checks. */
    fprintf(md, "\nKerr rays: %ld camera rays (seed %llu), about %ld at each spin a = ", nk,
            (unsigned long long)seed, nk / NKSPINS);
    for (int s = 0; s < NKSPINS; s++)
        fprintf(md, "%g%s", KERR_SPINS[s], s + 2 < NKSPINS ? ", " : s + 1 < NKSPINS ? " and " : "");
    fprintf(md, ", pixels drawn at random from four cameras (" KERR_CAMERA_TEXT "), disk from "
                "the ISCO of each spin to 25 M; traced with umb_kerr_trace (dopri5) at each "
                "tolerance and with the closed form (umb_kx_trace, the last row), single "
                "thread, best of %d passes. **The errors are against the closed form**: the "
                "exact solution, checked against independent solutions below. ",
            repeat);
    if (fall_all)
        fprintf(md, "The closed form refused %ld of the %ld rays (", fall_all, nk);
    else
        fprintf(md, "The closed form covered every ray (0 refused");
    for (int s = 0; fall_all && s < NKSPINS; s++)
        fprintf(md, "%ld at a = %g%s", nfall[s], KERR_SPINS[s], s + 1 < NKSPINS ? ", " : "");
    if (fall_all)
        fprintf(md, "); their reference is umb_kerr_trace at %.0e (%.3g us a ray, not in the "
                    "closed form's time; in every dopri5 row at %.0e they count as exact)",
                KERR_NUM_TOL, 1e6 * tf_all / fall_all, KERR_NUM_TOL);
    else
        fprintf(md, ")");
    fprintf(md, ". The closed form's steps/ray are its crossing evaluations plus one (a ray "
                "winding near the critical curve evaluates more crossings). r_hit in M, g "
                "absolute (umb_disk_redshift, as render.c), escape direction in radians; max "
                "and median over the rays where both agree on the class; drift is the largest "
                "relative violation of the first integrals (radial, polar, L_z, |n| = 1; "
                "kerr.h), 0 for the closed form (it keeps them by construction).\n\n");
    fprintf(md, "| method | setting | us/ray | steps/ray | wrong class | unresolved | "
                "r_hit max | r_hit median | g max | dir max | dir median | drift max |\n");
    fprintf(md, "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int t = 0; t <= NKTOLS; t++) {
        method m;
        if (t == KX) {
            kx_method(&m);
            m.name = "analytic (reference)";
        } else {
            kerr_method(&m, KERR_TOLS[t]);
        }
        md_row(md, &m, &mall[t], 0);
    }
    fprintf(md, "\nKerr rays by spin (about %ld rays each, the same columns):\n\n", nk / NKSPINS);
    fprintf(md, "| a | setting | us/ray | steps/ray | wrong class | unresolved | r_hit max | "
                "r_hit median | g max | dir max | dir median | drift max |\n");
    fprintf(md, "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int s = 0; s < NKSPINS; s++)
        for (int t = 0; t <= NKTOLS; t++) {
            method m;
            char name[32];
            if (t == KX)
                kx_method(&m);
            else
                kerr_method(&m, KERR_TOLS[t]);
            snprintf(name, sizeof name, "%g", KERR_SPINS[s]);
            m.name = name;
            md_row(md, &m, &mspin[t][s], 0);
        }
    fprintf(md, "\nThe closed form (the reference) against independent solutions, ray by ray: "
                "at each spin of the set against umb_kerr_trace at %.0e on every ray it covers "
                "(%ld rays); at a = 0 against the Schwarzschild closed form (umb_trace, "
                "analytic) of the same pixels (%ld rays from the same four cameras at spin 0, "
                "the ZAMO pinhole then being the static one; g from umb_disk_redshift, as "
                "render.c at spin 0; %ld refused and traced numerically); at each spin against a "
                "second integrator of %s (Boyer-Lindquist theta and phi, classical RK4 with step "
                "doubling and Richardson extrapolation, tolerance %.0e; %ld rays a spin from all "
                "four cameras, %.0f us and %.0f steps a ray",
            KERR_NUM_TOL, cov_all, n0, fall0, PROG, KERR_NUM_TOL, nbl_spin,
            1e6 * t_bl / (nbl + bl_excluded), (double)bl_steps / (nbl + bl_excluded));
    if (bl_nophi || bl_excluded)
        fprintf(md, "; %ld with phi taken out of its error control after stalling (class and "
                    "r_hit compared, direction not), %ld left out unresolved",
                bl_nophi, bl_excluded);
    if (bl_fall)
        fprintf(md, "; %ld whose reference is the fallback", bl_fall);
    fprintf(md, "). Wrong class, r_hit, g, dir: the closed form minus the independent "
                "solution; unresolved and drift: the closed form's own.\n\n");
    fprintf(md, "| spin | compared with | rays | wrong class | unresolved | r_hit max | "
                "r_hit median | g max | dir max | dir median | drift max |\n");
    fprintf(md, "|---|---|---|---|---|---|---|---|---|---|---|\n");
    char against[64];
    snprintf(against, sizeof against, "umb_kerr_trace (dopri5, %.0e)", KERR_NUM_TOL);
    for (int s = 0; s < NKSPINS; s++) {
        char what[32];
        snprintf(what, sizeof what, "%g", KERR_SPINS[s]);
        md_check_row(md, what, against, &mnums[s]);
    }
    md_check_row(md, "all", against, &mnum);
    md_check_row(md, "0", "Schwarzschild closed form (umb_trace, analytic)", &m0);
    for (int s = 0; s < NKSPINS; s++) {
        char what[32];
        snprintf(what, sizeof what, "%g", KERR_SPINS[s]);
        md_check_row(md, what, "Boyer-Lindquist RK4, step doubling", &mbls[s]);
    }
    md_check_row(md, "all", "Boyer-Lindquist RK4, step doubling", &mbl);

    /* The Kerr scene through umb_render (numerical: the renderer's Kerr tracer), against its
     * KERR_NUM_TOL render. */
    if (scene) {
        const int kw = quick ? 48 : 96, kh = quick ? 27 : 54;
        umb_image refimg, img;
        metrics mt;
        method m;
        kerr_method(&m, KERR_NUM_TOL);
        if (run_scene(KERR_SCENE, kw, kh, &m, NULL, &refimg, &mt, scratch, repeat) != 0)
            return -1;
        const metrics mref = mt;
        fprintf(md, "\nKerr scene: %d x %d pixels (spin 0.9, ZAMO pinhole at 30 M, inclination "
                    "80, fov 40, disk isco..25 M), rendered by umb_render with its numerical "
                    "Kerr tracer, one thread, best of %d renders (the time includes shading); "
                    "errors per pixel (float32 AOVs) against the render at tolerance %.0e (the "
                    "last row).\n\n",
                kw, kh, repeat, KERR_NUM_TOL);
        fprintf(md, "| method | setting | ms | steps/ray | wrong pixels | unresolved | "
                    "r_hit max | r_hit median | g max |\n");
        fprintf(md, "|---|---|---|---|---|---|---|---|---|\n");
        printf("kerr scene %d x %d:\n", kw, kh);
        for (int t = 0; t < NKSTOLS; t++) {
            kerr_method(&m, KERR_SCENE_TOLS[t]);
            if (run_scene(KERR_SCENE, kw, kh, &m, &refimg, &img, &mt, scratch, repeat) != 0)
                return -1;
            csv_row(csv, "kerr-scene", &m, &mt);
            md_row(md, &m, &mt, 1);
            printf("%-9s tol=%-8.0e %9.3g ms %6ld wrong %6ld unres %10.3g %10.3g\n", "kerr",
                   m.param, 1e3 * mt.seconds, mt.wrong, mt.unresolved, mt.rhit_max, mt.g_max);
            umb_image_free(&img);
        }
        kerr_method(&m, KERR_NUM_TOL);
        csv_row(csv, "kerr-scene", &m, &mref);
        m.name = "dopri5 (reference)";
        md_row(md, &m, &mref, 1);
        umb_image_free(&refimg);
    }
    for (int c = 0; c < nctx; c++)
        umb_scene_free(&kc[c].sc);
    for (int c = 0; c < NKCAMS; c++)
        umb_scene_free(&k0[c].sc);
    free(kc), free(k0), free(kr), free(kz), free(ref), free(num), free(res), free(cref);
    free(cres), free(gref), free(gnum), free(gout), free(gcref), free(refused), free(refused0);
    free(scratch);
    return 0;
}

static int mkdirs(const char *path)
{
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *p = buf + 1; *p; p++)
        if (*p == '/') {
            *p = 0;
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return -1;
            *p = '/';
        }
    return mkdir(buf, 0777) != 0 && errno != EEXIST ? -1 : 0;
}

/* Writes both reports through hidden temporaries and renames them into place together. */
static int publish_reports(const char *csv_path, const char *csv, size_t csv_len,
                           const char *md_path, const char *md, size_t md_len, char *err,
                           size_t errlen)
{
    umb_outfile a, b;
    umb_outfile *both[2] = {&a, &b};
    if (umb_outfile_open(&a, csv_path, err, errlen) != 0)
        return -1;
    if (umb_outfile_open(&b, md_path, err, errlen) != 0) {
        umb_outfile_discard(&a);
        return -1;
    }
    if (umb_outfile_write(&a, csv, csv_len, err, errlen) != 0 ||
        umb_outfile_write(&b, md, md_len, err, errlen) != 0 ||
        umb_outfile_finish(&a, err, errlen) != 0 || umb_outfile_finish(&b, err, errlen) != 0 ||
        umb_outfile_publish(both, 2, err, errlen) != 0) {
        umb_outfile_discard(&a);
        umb_outfile_discard(&b);
        return -1;
    }
    return 0;
}

#define DEFAULT_OUT "out/validation"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: " PROG " [--quick] [--rays N] [--kerr-rays N] [--seed S] [--out DIR]\n"
            "                      [--no-scene] [--no-kerr] [--repeat N]\n"
            "       " PROG " -h | --help | --version\n"
            "Error against run time of every integrator on a seeded ray set, against the closed\n"
            "forms (docs/validation.md). Writes DIR/work-precision.csv and DIR/work-precision.md.\n"
            "  --out DIR       where to write (default " DEFAULT_OUT "; validation/results is the\n"
            "                  committed copy: regenerate it only on purpose)\n"
            "  --rays N        Schwarzschild rays (default 20000)\n"
            "  --kerr-rays N   Kerr rays (default: as many as --rays)\n"
            "  --seed S        seed of both ray sets (default 20240601)\n"
            "  --repeat N      timing passes, the best is kept (default 3)\n"
            "  --quick         300 rays, 320 Kerr rays, 48 x 27 scenes, one pass (about a second)\n"
            "  --no-scene      skip the scene renders compared pixel by pixel\n"
            "  --no-kerr       skip the Kerr ray set and its scene\n"
            "  -h, --help      this help\n"
            "  --version       the program version\n"
            "Exit status: 0 done, 1 an error, 2 a usage error.\n");
}

/* A positive count, or -1 after a one-line message naming the option and the value. */
static long positive(const char *opt, const char *v)
{
    char *end;
    errno = 0;
    long n = strtol(v, &end, 10);
    if (errno || end == v || *end || n < 1) {
        fprintf(stderr, PROG ": %s \"%s\" is not a positive whole number\n", opt, v);
        return -1;
    }
    return n;
}

int main(int argc, char **argv)
{
    long nrays = 20000, kerr_rays = -1; /* -1: as many as --rays */
    int quick = 0, scene = 1, repeat = 3, kerr = 1;
    uint64_t seed = 20240601;
    const char *out = DEFAULT_OUT;
    umb_signals_install();
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const int more = i + 1 < argc;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--version")) {
            printf(PROG " %s\n", UMBRA_VERSION);
            return 0;
        } else if ((!strcmp(a, "--rays") || !strcmp(a, "--kerr-rays") || !strcmp(a, "--repeat")) &&
                   more) {
            const long n = positive(a, argv[++i]);
            if (n < 0)
                return 2;
            if (!strcmp(a, "--rays"))
                nrays = n;
            else if (!strcmp(a, "--kerr-rays"))
                kerr_rays = n;
            else if (n > 1000) {
                fprintf(stderr, PROG ": --repeat \"%s\" is out of range (1 to 1000)\n", argv[i]);
                return 2;
            } else
                repeat = (int)n;
            continue;
        }
        if (!strcmp(argv[i], "--quick"))
            quick = 1;
        else if (!strcmp(argv[i], "--no-scene"))
            scene = 0;
        else if (!strcmp(argv[i], "--no-kerr"))
            kerr = 0;
        else if (!strcmp(argv[i], "--seed") && more)
            seed = strtoull(argv[++i], NULL, 10);
        else if (!strcmp(argv[i], "--out") && more)
            out = argv[++i];
        else {
            const int valued = !strcmp(a, "--rays") || !strcmp(a, "--kerr-rays") ||
                               !strcmp(a, "--repeat") || !strcmp(a, "--seed") ||
                               !strcmp(a, "--out");
            fprintf(stderr, PROG ": %s \"%s\" (" PROG " --help lists the options)\n",
                    valued ? "a value must follow" : a[0] == '-' ? "unknown option"
                                                               : "unexpected argument", a);
            return 2;
        }
    }
    if (quick)
        nrays = 300, kerr_rays = 320, repeat = 1;
    else if (kerr_rays == -1)
        kerr_rays = nrays;
    if (nrays < 1 || repeat < 1 || kerr_rays < 1) {
        fprintf(stderr, PROG ": --rays, --kerr-rays and --repeat must be positive\n");
        return 1;
    }
    rng_state = seed ? seed : 1;
    const int sw = quick ? 48 : 160, sh = quick ? 27 : 90;

    camera_ctx cams[NCAMERAS];
    for (int c = 0; c < NCAMERAS; c++)
        if (camera_setup(&cams[c], CAMERAS[c], 320, 180) != 0)
            return 1;
    vray *rays = malloc(sizeof *rays * nrays);
    umb_trace_result *ref = malloc(sizeof *ref * nrays), *res = malloc(sizeof *res * nrays);
    double *scratch = malloc(sizeof *scratch * (nrays > sw * sh ? nrays : sw * sh));
    if (!rays || !ref || !res || !scratch) {
        fprintf(stderr, PROG ": out of memory\n");
        return 1;
    }
    for (long i = 0; i < nrays; i++) {
        rays[i].cam = (int)(i % NCAMERAS);
        const umb_camera *cam = &cams[rays[i].cam].cam;
        umb_camera_generate(cam, urand() * cam->width, urand() * cam->height, &rays[i].cr);
    }

    if (mkdirs(out) != 0) {
        fprintf(stderr, PROG ": cannot create %s: %s\n", out, strerror(errno));
        return 1;
    }
    /* Both reports are built in memory and published together at the end (outfile.h), so an
     * interrupted or failed study leaves the previous reports as they were. */
    char csv_path[4096], md_path[4096], err[1024];
    snprintf(csv_path, sizeof csv_path, "%s/work-precision.csv", out);
    snprintf(md_path, sizeof md_path, "%s/work-precision.md", out);
    const char *const outs[2] = {csv_path, md_path};
    if (umb_output_check(csv_path, err, sizeof err) != 0 ||
        umb_output_check(md_path, err, sizeof err) != 0 ||
        umb_output_check_distinct(outs, 2, NULL, 0, err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", err);
        return 1;
    }
    char *csv_text = NULL, *md_text = NULL;
    size_t csv_len = 0, md_len = 0;
    FILE *csv = open_memstream(&csv_text, &csv_len);
    FILE *md = open_memstream(&md_text, &md_len);
    if (!csv || !md) {
        fprintf(stderr, PROG ": out of memory for the reports\n");
        return 1;
    }
    fprintf(csv, "set,method,param,rays,seconds,us_per_ray,steps_per_ray,unresolved,wrong,"
                 "rhit_max,rhit_median,g_max,g_median,dir_max,dir_median,drift_max\n");

    /* The reference first: the analytic trace of every ray. */
    const method *exact = &METHODS[NMETHODS - 1];
    metrics mt;
    run_rays(cams, rays, nrays, exact, NULL, ref, 1, &mt, scratch);

    fprintf(md, "Rays: %ld camera rays, seed %llu, single thread, best of %d passes. Errors "
                "against the analytic trace: r_hit in M, g (redshift) absolute, escape "
                "direction in radians; max and median over the rays where both agree on the "
                "class.\n\n",
            nrays, (unsigned long long)seed, repeat);
    fprintf(md, "| method | setting | us/ray | steps/ray | wrong class | unresolved | "
                "r_hit max | r_hit median | g max | dir max | dir median | drift max |\n");
    fprintf(md, "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    printf("%-9s %-12s %9s %9s %6s %6s %10s %10s %10s %10s\n", "method", "setting", "us/ray",
           "steps", "wrong", "unres", "rhit_max", "g_max", "dir_max", "drift_max");
    for (int k = 0; k < NMETHODS; k++) {
        const method *m = &METHODS[k];
        run_rays(cams, rays, nrays, m, ref, res, repeat, &mt, scratch);
        csv_row(csv, "rays", m, &mt);
        md_row(md, m, &mt, 0);
        char p[64];
        param_text(m, p, sizeof p);
        printf("%-9s %-12s %9.3g %9.1f %6ld %6ld %10.3g %10.3g %10.3g %10.3g\n", m->name, p,
               1e6 * mt.seconds / nrays, mt.steps_per_ray, mt.wrong, mt.unresolved, mt.rhit_max,
               mt.g_max, mt.dir_max, mt.drift_max);
    }

    if (scene) {
        umb_image refimg, img;
        if (run_scene(SCENE, sw, sh, exact, NULL, &refimg, &mt, scratch, 1) != 0)
            return 1;
        fprintf(md, "\nScene: %d x %d pixels (%s), one thread, best of %d renders (the time "
                    "includes shading); errors against the analytic render, per pixel "
                    "(float32 AOVs).\n\n",
                sw, sh, "pinhole at 30 M, inclination 80, disk isco..25 M", repeat);
        fprintf(md, "| method | setting | ms | steps/ray | wrong pixels | unresolved | "
                    "r_hit max | r_hit median | g max |\n");
        fprintf(md, "|---|---|---|---|---|---|---|---|---|\n");
        printf("scene %d x %d:\n", sw, sh);
        for (int k = 0; k < NMETHODS; k++) {
            const method *m = &METHODS[k];
            if (run_scene(SCENE, sw, sh, m, &refimg, &img, &mt, scratch, repeat) != 0)
                return 1;
            csv_row(csv, "scene", m, &mt);
            md_row(md, m, &mt, 1);
            char p[64];
            param_text(m, p, sizeof p);
            printf("%-9s %-12s %9.3g ms %6ld wrong %6ld unres %10.3g %10.3g\n", m->name, p,
                   1e3 * mt.seconds, mt.wrong, mt.unresolved, mt.rhit_max, mt.g_max);
            umb_image_free(&img);
        }
        umb_image_free(&refimg);
    }
    if (kerr && run_kerr(csv, md, kerr_rays, seed, repeat, quick, scene) != 0)
        return 1;
    const int closed = fclose(csv) | fclose(md);
    if (closed != 0 || publish_reports(csv_path, csv_text, csv_len, md_path, md_text, md_len,
                                       err, sizeof err) != 0) {
        fprintf(stderr, PROG ": %s\n", closed ? "out of memory for the reports" : err);
        free(csv_text), free(md_text);
        return 1;
    }
    free(csv_text), free(md_text);
    for (int c = 0; c < NCAMERAS; c++)
        umb_scene_free(&cams[c].sc);
    free(rays), free(ref), free(res), free(scratch);
    printf("wrote %s/work-precision.csv and %s/work-precision.md\n", out, out);
    return 0;
}
