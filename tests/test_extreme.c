/*
 * test_extreme.c - the stiff and extreme cases (CTest label `extreme`): rays that wind around the
 * photon sphere, cameras from 1e6 M down to 2.001 M, poles and edge-on views, tiny and huge
 * fields of view, a disk from the horizon to 1e4 M, 10 K and 1e9 K, 1-pixel and 4096 x 2
 * images. Each case asserts no NaN or Inf in any buffer, the hit class of every ray or pixel
 * against the closed-form (analytic) solution, bounded error, and bounded work (unresolved rays
 * counted, steps per ray capped). Seconds in all.
 *
 * Exceptions, each with its reason: rays whose impact parameter is within ~1e-8 of sqrt(27)
 * may be classified differently by a numerical method (its own drift of the first integral,
 * ~1e-9 at tolerance 1e-10, moves b by more than that), so near-critical classes are compared
 * only where |b - sqrt 27| is well above it; pixels are compared with the same band, computed
 * from the float impact AOVs.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "screen_ray.h"
#include "physics/analytic.h"
#include "physics/constants.h"
#include "physics/geodesic.h"
#include "physics/kerr.h"
#include "physics/kerr_exact.h"
#include "physics/schwarzschild.h"
#include "render/render.h"
#include "scene/scene.h"

/* ---------------------------------------------------------------------------------------- */
/* Rays that wind: b - sqrt(27) = +-1e-3 .. 1e-12, from several starts, dopri5 and analytic.  */

static const double EX[3] = {0, 0, 1}, EY[3] = {1, 0, 0}; /* face-on: crossings at pi/2 + k pi */

static umb_ray ray_at(double u0, double b, int sgn)
{
    umb_ray r;
    memcpy(r.ex, EX, sizeof r.ex);
    memcpy(r.ey, EY, sizeof r.ey);
    r.u0 = u0;
    r.b = b;
    r.w0 = u0 == 0.0 ? sgn / b : sgn * sqrt(fmax(1.0 / (b * b) - u0 * u0 * (1.0 - 2.0 * u0), 0.0));
    r.radial = 0;
    return r;
}

static int finite_result(const umb_trace_result *r)
{
    return isfinite(r->phi_end) && isfinite(r->r_hit) && isfinite(r->drift) &&
           isfinite(r->dir[0]) && isfinite(r->dir[1]) && isfinite(r->dir[2]) &&
           !isnan(r->rmin);
}

static void test_winding_rays(void)
{
    static const double db[8] = {1e-3, -1e-3, 1e-6, -1e-6, 1e-9, -1e-9, 1e-12, -1e-12};
    /* starts: infinity (inward), r = 1e6 and 10 (inward), 3.5 (in and out), 2.5 (out) */
    static const struct {
        double r;
        int sgn;
    } starts[] = {{INFINITY, 1}, {1e6, 1}, {10.0, 1}, {3.5, 1}, {3.5, -1}, {2.5, -1}};
    int numerical_class_diff = 0, near_diff = 0;
    for (size_t s = 0; s < sizeof starts / sizeof starts[0]; s++)
        for (int i = 0; i < 8; i++) {
            const double b = UMB_SCHW_B_CRIT + db[i];
            const double u0 = isinf(starts[s].r) ? 0.0 : 1.0 / starts[s].r;
            umb_ray ray = ray_at(u0, b, starts[s].sgn);
            /* Outside r = 3 an inward ray with b > sqrt 27 turns at its periapsis and escapes,
             * one with b < sqrt 27 falls in, and an outward one always escapes; inside r = 3
             * an outward ray with b > sqrt 27 is trapped below its apoapsis and falls back. */
            const int outside = u0 < 1.0 / 3.0;
            const umb_hit want = outside ? (starts[s].sgn < 0 || db[i] > 0 ? UMB_HIT_SKY
                                                                           : UMB_HIT_HORIZON)
                                         : (db[i] > 0 ? UMB_HIT_HORIZON : UMB_HIT_SKY);
            for (int disk = 0; disk < 2; disk++) {
                umb_trace_opts o = {UMB_INTEGRATOR_ANALYTIC, 1e-10, 0.02, 100000, disk,
                                    2.0, 1e4, 1, 40.0, 0};
                umb_trace_result a, d;
                umb_trace(&ray, &o, &a);
                o.method = UMB_INTEGRATOR_DOPRI5;
                umb_trace(&ray, &o, &d);
                CHECK(finite_result(&a) && finite_result(&d));
                CHECK(a.steps <= 3 + 2); /* K, start, end, and a crossing or so */
                CHECK(d.hit != UMB_HIT_UNRESOLVED);
                CHECK(d.steps < 5000); /* bounded work: ~1000 steps at 1e-12 */
                if (!disk) {
                    CHECK(a.hit == want);
                    /* winding angle ~ -log|db| (Darwin 1959): about 2.3 per decade */
                    CHECK(a.phi_end > 2.0 && a.phi_end < 40.0);
                    /* crossings counted in full by the closed form */
                    if (a.hit == UMB_HIT_SKY)
                        CHECK(a.order == (int)floor((a.phi_end - 0.5 * UMB_PI) / UMB_PI) + 1);
                } else {
                    /* A disk through the photon sphere takes every winding ray. */
                    CHECK(a.hit == UMB_HIT_DISK || a.hit == want);
                }
                if (fabs(db[i]) >= 1e-6) {
                    numerical_class_diff += a.hit != d.hit || a.order != d.order;
                    if (a.hit == d.hit && a.hit == UMB_HIT_DISK)
                        CHECK_NEAR(d.r_hit, a.r_hit, 1e-7 * a.r_hit);
                    if (a.hit == d.hit && a.hit == UMB_HIT_SKY) /* error grows as e^phi */
                        CHECK(fabs(d.phi_end - a.phi_end) < 1e-8 * exp(a.phi_end - UMB_PI));
                } else {
                    near_diff += a.hit != d.hit;
                }
            }
        }
    CHECK(numerical_class_diff == 0);
    printf("winding rays: dopri5 (1e-10) class differs from the closed form on %d of 48 rays "
           "with |b - sqrt 27| <= 1e-9 (expected: its drift moves b by ~1e-9)\n",
           near_diff);
}

/* ---------------------------------------------------------------------------------------- */
/* Renders.                                                                                  */

typedef struct {
    long wrong, compared, near;
    double rhit_rel, g_abs;
} cmp_stats;

static int render(const char *yaml, const char *const *sets, int nsets, umb_image *img)
{
    umb_scene sc;
    char err[1024];
    if (umb_scene_load_string(yaml, "extreme", sets, nsets, &sc, err, sizeof err) != 0) {
        fprintf(stderr, "scene refused: %s\n", err);
        return -1;
    }
    const int rc = umb_render(&sc, 0, img, NULL, NULL, err, sizeof err);
    umb_scene_free(&sc);
    if (rc != 0)
        fprintf(stderr, "render failed: %s\n", err);
    return rc;
}

/*
 * TODO(render.c, float overflow of the beauty): a 10 K disk with output.exposure: auto is scaled
 * so that the unshifted 10 K blackbody has Y = 1 (exposure ~ 2500 stops); where the gas comes
 * toward the camera (g > 1) its Wien tail is e^(hc/(lambda k)(1/T - 1/(gT))) ~ 1e69 times that,
 * finite in double but beyond FLT_MAX, and finite_or_zero() in render.c casts it to +-Inf.
 * Fix proposed: clamp to +-FLT_MAX there (and count the saturated pixels in the stats), or have
 * `auto` normalise to the brightest observed (shifted) temperature. Set this to 1 once fixed.
 */
#define RGBA_OVERFLOW_FIXED 1

/* Non-finite values in the beauty planes. */
static long rgba_nonfinite(const umb_image *img)
{
    const size_t n = (size_t)img->width * img->height;
    long bad = 0;
    for (int k = 0; k < 4; k++)
        for (size_t i = 0; i < n; i++)
            bad += !isfinite(img->rgba[k][i]);
    return bad;
}

/* Every buffer finite; the beauty planes are skipped where the case is the known overflow. */
static int buffers_finite_ex(const umb_image *img, int skip_rgba)
{
    const size_t n = (size_t)img->width * img->height;
    if (!skip_rgba && rgba_nonfinite(img))
        return 0;
    for (int k = 0; k < UMB_CH_COUNT; k++)
        if (img->aov[k])
            for (size_t i = 0; i < n; i++)
                if (!isfinite(img->aov[k][i]))
                    return 0;
    for (size_t i = 0; i < n * (size_t)img->bins; i++)
        if (!isfinite(img->spectral[i]))
            return 0;
    return 1;
}

static int buffers_finite(const umb_image *img)
{
    return buffers_finite_ex(img, 0);
}

/* Pixel-centre AOVs of a render against the analytic render of the same scene. */
static cmp_stats compare(const umb_image *a, const umb_image *ref)
{
    cmp_stats s = {0, 0, 0, 0.0, 0.0};
    const size_t n = (size_t)a->width * a->height;
    for (size_t i = 0; i < n; i++) {
        const double al = ref->aov[UMB_CH_IMPACT_X][i], be = ref->aov[UMB_CH_IMPACT_Y][i];
        const double b = sqrt(al * al + be * be);
        if (fabs(b - UMB_SCHW_B_CRIT) < 1e-5 * UMB_SCHW_B_CRIT) { /* float impact AOVs */
            s.near++;
            continue;
        }
        s.compared++;
        const float h = a->aov[UMB_CH_HIT][i], hr = ref->aov[UMB_CH_HIT][i];
        if (h != hr || a->aov[UMB_CH_ORDER][i] != ref->aov[UMB_CH_ORDER][i]) {
            s.wrong++;
            continue;
        }
        if (hr == (float)UMB_HIT_DISK) {
            const double r = ref->aov[UMB_CH_RHIT][i];
            s.rhit_rel = fmax(s.rhit_rel, fabs(a->aov[UMB_CH_RHIT][i] - r) / r);
            s.g_abs = fmax(s.g_abs, fabs(a->aov[UMB_CH_REDSHIFT][i] -
                                         ref->aov[UMB_CH_REDSHIFT][i]));
        }
    }
    return s;
}

typedef struct {
    const char *name;
    const char *yaml;
    int min_disk, min_horizon; /* pixels of each class the analytic render must show */
    int rgba_overflow;         /* the known beauty overflow (see RGBA_OVERFLOW_FIXED) */
} scene_case;

/* Buffers finite, with the beauty of a known-overflow case reported rather than asserted. */
static int case_finite(const scene_case *c, const umb_image *img, const char *method)
{
    const int skip = c->rgba_overflow && !RGBA_OVERFLOW_FIXED;
    if (skip && rgba_nonfinite(img))
        printf("TODO case %s, %s: %ld non-finite beauty values (render.c float overflow)\n",
               c->name, method, rgba_nonfinite(img));
    return buffers_finite_ex(img, skip);
}

/* Renders one case with the analytic method and with dopri5, rk4 and seed; checks all of them
 * for finiteness and bounded work, and dopri5 and rk4 for the analytic classes. */
static void run_case(const scene_case *c)
{
    const char *m_an[] = {"integrator.method=analytic"};
    umb_image ref;
    if (render(c->yaml, m_an, 1, &ref) != 0) {
        CHECK(0);
        return;
    }
    CHECK(case_finite(c, &ref, "analytic"));
    CHECK(ref.unresolved == 0);
    CHECK(ref.steps <= 8 * ref.rays); /* a few special-function evaluations per ray */
    CHECK(ref.hits[UMB_HIT_DISK] >= c->min_disk);
    CHECK(ref.hits[UMB_HIT_HORIZON] >= c->min_horizon);
    if (ref.hits[UMB_HIT_DISK] < c->min_disk ||
        ref.hits[UMB_HIT_HORIZON] < c->min_horizon)
        fprintf(stderr, "case %s: analytic render: disk %lld horizon %lld sky %lld\n", c->name,
                ref.hits[1], ref.hits[2], ref.hits[0]);

    static const char *const methods[3][2] = {
        {"integrator.method=dopri5", "integrator.tolerance=1e-10"},
        {"integrator.method=rk4", "integrator.step=0.02"},
        {"integrator.method=seed", "integrator.step=0.02"},
    };
    for (int m = 0; m < 3; m++) {
        umb_image img;
        if (render(c->yaml, methods[m], 2, &img) != 0) {
            CHECK(0);
            continue;
        }
        const int finite = case_finite(c, &img, methods[m][0]);
        CHECK(finite);
        /* bounded work: the cap is 1e5 steps a ray; nothing comes near it */
        CHECK(img.steps <= 5000 * img.rays);
        const cmp_stats s = compare(&img, &ref);
        if (m < 2) {
            CHECK(img.unresolved == 0);
            CHECK(s.wrong == 0);
            CHECK(s.rhit_rel < (m == 0 ? 1e-5 : 1e-4));
            CHECK(s.g_abs < (m == 0 ? 1e-5 : 1e-4));
        }
        if (!finite || (m < 2 && (s.wrong || img.unresolved || s.rhit_rel >= 1e-5)))
            fprintf(stderr, "case %s, %s: finite %d wrong %ld of %ld (near-critical %ld), "
                            "unresolved %lld, r_hit rel %.3g, g %.3g, steps/ray %.1f\n",
                    c->name, methods[m][0], finite, s.wrong, s.compared, s.near, img.unresolved,
                    s.rhit_rel, s.g_abs, (double)img.steps / (double)img.rays);
        if (m == 2)
            printf("case %-22s seed: %lld of %lld rays unresolved, %ld of %ld pixels off the "
                   "closed-form class\n",
                   c->name, img.unresolved, img.rays, s.wrong, s.compared);
        umb_image_free(&img);
    }
    umb_image_free(&ref);
}

static void test_scenes(void)
{
    static const scene_case cases[] = {
        /* camera distance */
        {"distance 1e6, fov 2e-3",
         "camera: {model: pinhole, distance: 1e6, fov: 0.002, inclination: 80}\n"
         "image: {width: 32, height: 18}\ndisk: {inner: isco, outer: 20}\n", 1, 1, 0},
        {"distance 10",
         "camera: {model: pinhole, distance: 10, fov: 90, inclination: 80}\n"
         "image: {width: 32, height: 18}\ndisk: {inner: isco, outer: 40}\n", 1, 1, 0},
        {"distance 3.5", /* the shadow fills 76 degrees around the view axis */
         "camera: {model: pinhole, distance: 3.5, fov: 170, inclination: 60}\n"
         "image: {width: 32, height: 18}\ndisk: {inner: 2, outer: 40}\n", 1, 1, 0},
        {"distance 2.5 (inside r=3)",
         "camera: {model: pinhole, distance: 2.5, fov: 150, inclination: 60}\n"
         "image: {width: 32, height: 18}\ndisk: {inner: 2, outer: 40}\n", 1, 1, 0},
        {"distance 2.001",
         "camera: {model: pinhole, distance: 2.001, fov: 170, inclination: 45}\n"
         "image: {width: 32, height: 18}\ndisk: {inner: 2, outer: 40}\n", 0, 1, 0},
        /* inclination */
        {"inclination 0",
         "camera: {model: pinhole, distance: 30, fov: 40, inclination: 0}\n"
         "image: {width: 33, height: 19}\ndisk: {inner: isco, outer: 20}\n", 1, 1, 0},
        {"inclination 180",
         "camera: {model: pinhole, distance: 30, fov: 40, inclination: 180}\n"
         "image: {width: 33, height: 19}\ndisk: {inner: isco, outer: 20}\n", 1, 1, 0},
        {"inclination 1e-6",
         "camera: {model: distant, screen: 40, inclination: 1e-6}\n"
         "image: {width: 33, height: 19}\ndisk: {inner: isco, outer: 20}\n", 1, 1, 0},
        {"inclination 90 (edge-on)",
         "camera: {model: distant, screen: 40, inclination: 90}\n"
         "image: {width: 33, height: 19}\ndisk: {inner: isco, outer: 20}\n", 1, 1, 0},
        {"inclination 90 pinhole",
         "camera: {model: pinhole, distance: 30, fov: 40, inclination: 90}\n"
         "image: {width: 33, height: 19}\ndisk: {inner: isco, outer: 20}\n", 1, 1, 0},
        /* field of view */
        {"fov 1e-4 deg",
         "camera: {model: pinhole, distance: 30, fov: 1e-4, inclination: 80}\n"
         "image: {width: 16, height: 9}\ndisk: {inner: isco, outer: 20}\n", 0, 1, 0},
        {"fov 170 deg",
         "camera: {model: pinhole, distance: 30, fov: 170, inclination: 80}\n"
         "image: {width: 49, height: 27}\ndisk: {inner: isco, outer: 20}\n", 1, 1, 0},
        /* disk edges and temperatures */
        {"disk 2 .. 1e4",
         "camera: {model: pinhole, distance: 50, fov: 60, inclination: 70}\n"
         "image: {width: 32, height: 18}\ndisk: {inner: 2, outer: 1e4}\n", 1, 1, 0},
        {"disk 10 K",
         "camera: {model: pinhole, distance: 30, fov: 40, inclination: 70}\n"
         "image: {width: 32, height: 18}\ndisk: {inner: isco, outer: 20, temperature: 10}\n",
         1, 1, 1},
        {"disk 1e9 K",
         "camera: {model: pinhole, distance: 30, fov: 40, inclination: 70}\n"
         "image: {width: 32, height: 18}\ndisk: {inner: isco, outer: 20, temperature: 1e9}\n",
         1, 1, 0},
        /* image shapes */
        {"1 pixel",
         "camera: {model: pinhole, distance: 30, fov: 40, inclination: 70}\n"
         "image: {width: 1, height: 1}\ndisk: {inner: isco, outer: 20}\n", 0, 1, 0},
        {"4096 x 2",
         "camera: {model: distant, screen: 60, inclination: 85}\n"
         "image: {width: 4096, height: 2}\ndisk: {inner: isco, outer: 25}\n", 1, 1, 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        run_case(&cases[i]);
}

/* 10 K and 1e9 K: underflow to exact zero is fine, overflow is not; and the hot disk shows. */
static void test_temperatures(void)
{
    const char *yaml = "camera: {model: pinhole, distance: 30, fov: 40, inclination: 70}\n"
                       "image: {width: 32, height: 18, samples: 2}\n"
                       "disk: {inner: isco, outer: 20}\n";
    const char *cold[] = {"disk.temperature=10", "integrator.method=analytic"};
    const char *hot[] = {"disk.temperature=1e9", "integrator.method=analytic"};
    umb_image img;
    if (render(yaml, cold, 2, &img) == 0) {
        /* TODO(render.c float overflow, RGBA_OVERFLOW_FIXED): the beauty planes overflow. */
        CHECK(buffers_finite_ex(&img, !RGBA_OVERFLOW_FIXED));
        CHECK(isfinite(img.exposure));
        umb_image_free(&img);
    } else {
        CHECK(0);
    }
    if (render(yaml, hot, 2, &img) == 0) {
        CHECK(buffers_finite(&img));
        int lit = 0;
        for (int i = 0; i < 32 * 18; i++)
            lit += img.rgba[1][i] > 0.0f;
        CHECK(lit > 20);
        umb_image_free(&img);
    } else {
        CHECK(0);
    }
}

/* ---------------------------------------------------------------------------------------- */
/* The Kerr closed form (umb_kx_trace) where closed forms break: the critical curve, the      */
/* poles, eta -> 0, nearly double roots, a -> 0 and a -> 1. Every result field finite; where  */
/* the closed form and umb_kerr_trace at 1e-13 both apply, the same end and crossing count and */
/* r_hit, azimuth, t_emit, rmin, Mino time to 1e-9 (relative; t over 1 + |t|), escape        */
/* directions to 1e-8 (the tracer's own error for rays winding near the critical curve).     */

#define DEG (UMB_PI / 180.0)

typedef struct {
    int rays, compared, refused;
    double worst; /* largest difference against the tracer, in the units above */
} kx_stats;

static umb_trace_opts kx_opts(int disk, double r_in, double r_out)
{
    umb_trace_opts o = {UMB_INTEGRATOR_DOPRI5, 1e-13, 0.002, 400000, disk, r_in, r_out, 1,
                        40.0, 1};
    return o;
}

/* Every double of the result and of the detail it fills is finite (rmin included: the
 * closed form reports the smallest r reached, r+ for a capture). */
static int kx_finite(const umb_trace_result *x, const umb_kerr_detail *d)
{
    int ok = isfinite(x->phi_end) && isfinite(x->r_hit) && isfinite(x->rmin) &&
             isfinite(x->drift) && isfinite(x->hit_azimuth) && isfinite(x->t_emit) &&
             isfinite(x->dir[0]) && isfinite(x->dir[1]) && isfinite(x->dir[2]) &&
             isfinite(d->mino) && x->order >= 0;
    for (int k = 0; k < d->n_cross && k < UMB_KERR_CROSS_MAX; k++)
        ok = ok && isfinite(d->r_cross[k]);
    if (x->hit == UMB_HIT_SKY)
        ok = ok && x->dir_valid && isfinite(d->theta_inf) && isfinite(d->phi_inf) &&
             fabs(x->dir[0] * x->dir[0] + x->dir[1] * x->dir[1] + x->dir[2] * x->dir[2] - 1.0) <
                 1e-12;
    if (x->hit == UMB_HIT_DISK)
        ok = ok && x->time_valid && x->hit_azimuth > -UMB_PI - 1e-15 &&
             x->hit_azimuth <= UMB_PI + 1e-15;
    return ok;
}

/* The difference between the closed form x and the tracer t (same end and order assumed). */
static double kx_difference(const umb_trace_result *x, const umb_trace_result *t)
{
    double d = fabs(x->rmin - t->rmin) / t->rmin;
    if (x->hit == UMB_HIT_DISK) {
        d = fmax(d, fabs(x->r_hit - t->r_hit) / t->r_hit);
        d = fmax(d, fabs(remainder(x->hit_azimuth - t->hit_azimuth, 2.0 * UMB_PI)));
        d = fmax(d, fabs(x->t_emit - t->t_emit) / (1.0 + fabs(t->t_emit)));
        d = fmax(d, (double)(x->outgoing_at_hit != t->outgoing_at_hit));
    }
    if (x->hit == UMB_HIT_SKY)
        for (int k = 0; k < 3; k++)
            d = fmax(d, 0.1 * fabs(x->dir[k] - t->dir[k]));
    if (x->hit != UMB_HIT_HORIZON) /* a capture's Mino time ends at r+, the tracer's above it */
        d = fmax(d, fabs(x->phi_end - t->phi_end) / t->phi_end);
    return d;
}

/* Traces the ray in closed form (x, must be finite); compare: 1 asserts agreement with the
 * tracer, 0 skips it, -1 only counts a class difference in *differs (rays too close to the
 * critical curve for the tracer's own error). Returns umb_kx_trace's code. */
static int kx_case(const umb_kerr_ray *ray, const umb_trace_opts *o, int compare,
                   umb_trace_result *x, kx_stats *st, int *differs)
{
    umb_kerr_detail dx;
    memset(x, 0, sizeof *x);
    x->hit = UMB_HIT_UNRESOLVED;
    const int rc = umb_kx_trace(ray, o, x, &dx);
    st->rays++;
    if (rc != 0) {
        st->refused++;
        return rc;
    }
    CHECK(kx_finite(x, &dx));
    CHECK(x->hit != UMB_HIT_UNRESOLVED);
    if (!kx_finite(x, &dx) || x->hit == UMB_HIT_UNRESOLVED)
        fprintf(stderr, "  a %.17g theta_o %.17g lambda %.17g eta %.17g: hit %d, rmin %g\n",
                ray->a, ray->theta_o, ray->lambda, ray->eta, x->hit, x->rmin);
    if (!compare)
        return rc;
    umb_trace_result t;
    umb_kerr_trace(ray, o, &t, NULL);
    const int same = x->hit == t.hit && x->order == t.order;
    if (compare < 0) {
        *differs += !same;
        return rc;
    }
    CHECK(same);
    if (!same) {
        fprintf(stderr, "  a %.17g theta_o %.17g lambda %.17g eta %.17g: closed form %d/%d, "
                "tracer %d/%d\n", ray->a, ray->theta_o, ray->lambda, ray->eta, x->hit, x->order,
                t.hit, t.order);
        return rc;
    }
    const double d = kx_difference(x, &t);
    CHECK(d < 1e-9);
    if (!(d < 1e-9))
        fprintf(stderr, "  a %.17g theta_o %.17g lambda %.17g eta %.17g: difference %.3g\n",
                ray->a, ray->theta_o, ray->lambda, ray->eta, d);
    st->worst = fmax(st->worst, d);
    st->compared++;
    return rc;
}

/* b near the critical curve: the screen point of the spherical photon orbit r_c scaled by
 * 1 +- 1e-6, 1e-9, 1e-12. Outside it the ray turns at r4 ~ r_c and escapes, inside it falls
 * in, after winding about -log|d| / gamma times (the Lyapunov exponent); a disk through the
 * photon shell takes most of them. The tracer is compared at 1e-6; at 1e-9 and 1e-12 only its
 * class differences are counted (its own error, ~1e-11 relative, may move a ray across). */
static void test_kx_critical(void)
{
    static const double spins[4] = {0.5, 0.9, 0.998, -0.9};
    static const double incl[3] = {17.0, 60.0, 90.0};
    static const double off[6] = {1e-6, -1e-6, 1e-9, -1e-9, 1e-12, -1e-12};
    kx_stats st = {0};
    int near_differs = 0, near_rays = 0, monotone = 1;
    for (int s = 0; s < 4; s++) {
        const double a = spins[s];
        double rlo, rhi;
        umb_kerr_photon_orbits(a, &rlo, &rhi);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                const double rc = rlo + (rhi - rlo) * (0.2 + 0.3 * j);
                double al, be;
                if (umb_kerr_critical_screen(a, incl[i] * DEG, rc, &al, &be) != 0)
                    continue;
                int prev_order[2] = {-1, -1};
                for (int e = 0; e < 6; e++) {
                    umb_kerr_ray ray;
                    CHECK(umb_kerr_ray_distant(a, incl[i] * DEG, al * (1.0 + off[e]),
                                               be * (1.0 + off[e]), &ray) == 0);
                    const int cmp = fabs(off[e]) >= 1e-6 ? 1 : -1;
                    near_rays += cmp < 0;
                    umb_trace_result x;
                    umb_trace_opts o = kx_opts(0, 0.0, 0.0);
                    CHECK(kx_case(&ray, &o, cmp, &x, &st, &near_differs) == 0);
                    CHECK(x.hit == (off[e] > 0.0 ? UMB_HIT_SKY : UMB_HIT_HORIZON));
                    /* closer to the curve, more windings: crossings do not decrease */
                    const int side = off[e] > 0.0;
                    monotone = monotone && x.order >= prev_order[side];
                    prev_order[side] = x.order;
                    o = kx_opts(1, a > 0.9 ? 1.5 : 2.5, 20.0);
                    CHECK(kx_case(&ray, &o, cmp, &x, &st, &near_differs) == 0);
                }
            }
    }
    CHECK(monotone);
    CHECK(st.refused == 0 && st.compared >= 100 && 3 * st.compared == st.rays);
    printf("kx critical curve: %d rays, %d compared with the tracer (worst %.2g); within 1e-9 "
           "of the curve the tracer's class differs on %d of %d\n",
           st.rays, st.compared, st.worst, near_differs, near_rays);
}

/* Rays through the poles: lambda = 0 (alpha = 0 from an inclined distant camera, every ray of
 * a pole-on camera at theta 0 or pi, distant or ZAMO), with and without a disk. */
static void test_kx_poles(void)
{
    static const double spins[4] = {0.5, 0.9, 0.998, -0.9};
    static const double betas[8] = {-9.0, -5.0, -2.0, 0.1, 2.0, 5.5, 8.0, 15.0};
    kx_stats st = {0};
    int dummy = 0, lambda0 = 0;
    for (int s = 0; s < 4; s++) {
        const double a = spins[s];
        const double r_in = a > 0.9 ? 1.5 : 2.5;
        for (int c = 0; c < 5; c++) {
            for (int k = 0; k < 8; k++) {
                umb_kerr_ray ray;
                if (c < 3) { /* distant: inclined 60 with alpha = 0, pole-on at 0 and pi */
                    const double th = c == 0 ? 60.0 * DEG : c == 1 ? 0.0 : UMB_PI;
                    const double al = c == 0 ? 0.0 : 0.3 * betas[k], be = betas[k];
                    CHECK(umb_kerr_ray_distant(a, th, al, be, &ray) == 0);
                } else { /* ZAMO on the axis at 30 M and 6 M, looking in at various angles */
                    const double ang = (5.0 + 10.0 * k) * DEG, r_o = c == 3 ? 30.0 : 6.0;
                    const double n[3] = {-cos(ang), sin(ang) * (k % 2 ? 1.0 : -1.0),
                                         0.3 * sin(ang)};
                    const double nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                    const double nu[3] = {n[0] / nn, n[1] / nn, n[2] / nn};
                    CHECK(umb_kerr_ray_zamo(a, r_o, k % 2 ? 0.0 : UMB_PI, nu, &ray) == 0);
                }
                lambda0 += fabs(ray.lambda) < 1e-12;
                for (int disk = 0; disk < 2; disk++) {
                    umb_trace_result x;
                    umb_trace_opts o = kx_opts(disk, r_in, 20.0);
                    CHECK(kx_case(&ray, &o, 1, &x, &st, &dummy) == 0);
                }
            }
        }
    }
    CHECK(st.refused == 0 && st.compared == st.rays);
    CHECK(lambda0 == 4 * 5 * 8);
    printf("kx poles: %d rays (%d with |lambda| < 1e-12), all compared with the tracer, worst "
           "%.2g\n", st.rays, lambda0, st.worst);
}

/* eta -> 0: rays from an equatorial camera with beta = 1e-3 .. 1e-12 (eta ~ beta^2: 1e-6 ..
 * 1e-24) and beta = 0 (eta = (alpha^2 - a^2) cos^2 theta_o ~ 1e-31), with a disk. The
 * crossings come every half period of a vanishing oscillation about the plane; the camera at
 * theta_o = pi/2 rounded is 6e-17 off the plane, a sizeable phase of an oscillation of
 * amplitude ~ beta / alpha, so the first crossing moves as beta -> 0 (by 6e-4 of r at beta =
 * 1e-12) and the tracer, which follows the same start, is the reference all the way down. */
static void test_kx_equatorial(void)
{
    static const double spins[3] = {0.5, 0.998, -0.9};
    static const double alphas[4] = {-8.0, -4.5, 6.0, 12.0};
    static const double betas[5] = {1e-3, 1e-6, 1e-9, 1e-12, 0.0};
    kx_stats st = {0};
    int dummy = 0, hits = 0;
    for (int s = 0; s < 3; s++)
        for (int i = 0; i < 4; i++)
            for (int sg = -1; sg <= 1; sg += 2)
                for (int k = 0; k < 5; k++) {
                    umb_kerr_ray ray;
                    CHECK(umb_kerr_ray_distant(spins[s], 0.5 * UMB_PI, alphas[i],
                                               sg * betas[k], &ray) == 0);
                    CHECK(ray.eta >= 0.0 && ray.eta < 2e-6);
                    umb_trace_result x;
                    umb_trace_opts o = kx_opts(1, spins[s] > 0.9 ? 1.5 : 2.5, 20.0);
                    CHECK(kx_case(&ray, &o, 1, &x, &st, &dummy) == 0);
                    hits += x.hit == UMB_HIT_DISK;
                }
    CHECK(st.refused == 0 && st.compared == st.rays && hits >= st.rays / 2);
    printf("kx eta -> 0: %d rays (%d disk hits), all compared with the tracer, worst %.2g\n",
           st.rays, hits, st.worst);
}

/* A ray on the critical curve to rounding (eta = eta_c of umb_kerr_critical) can come out of
 * the root finder as a complex pair r3 +- i 3e-8 with m = 1 + 2e-16, m1 = 0: umb_kx_orbit_init
 * must refuse it (-1, so the renderer falls back to dopri5), never trace it to max_steps and an
 * unresolved ray with rmin = INFINITY. */
#define KX_DOUBLE_ROOT_FIXED 1

/* Nearly double roots: lambda of a spherical photon orbit with eta = eta_c (1 +- d), d = 1e-8 ..
 * 1e-14, and d = 0 (an exact double root: refused, or traced finite). Down to d = 1e-12 the
 * classification is exact (TURN outside, COMPLEX2 inside: escape and capture); at d = 1e-8
 * the tracer agrees on the class (its escape direction and Mino time there, after 7 to 10
 * windings, are good to ~1e-7 only). */
static void test_kx_double_roots(void)
{
    static const double spins[4] = {0.5, 0.9, 0.998, -0.9};
    static const double ds[4] = {1e-8, 1e-10, 1e-12, 1e-14};
    kx_stats st = {0};
    int differs = 0, exact_traced = 0, exact_unresolved = 0;
    for (int s = 0; s < 4; s++) {
        const double a = spins[s];
        double rlo, rhi;
        umb_kerr_photon_orbits(a, &rlo, &rhi);
        for (int j = 1; j < 4; j++) {
            double lam, eta;
            umb_kerr_critical(a, rlo + (rhi - rlo) * j / 4.0, &lam, &eta);
            const double th = 75.0 * DEG;
            for (int k = -1; k < 4; k++)
                for (int sg = -1; sg <= 1; sg += 2) {
                    const double e = k < 0 ? eta : eta * (1.0 + sg * ds[k]);
                    double al, be;
                    umb_kerr_bardeen(a, lam, e, th, 1, &al, &be);
                    umb_kerr_ray ray;
                    CHECK(umb_kerr_ray_distant(a, th, al, be, &ray) == 0);
                    umb_trace_result x;
                    umb_trace_opts o = kx_opts(0, 0.0, 0.0);
                    if (k < 0) { /* the exact double root (both signs: the same ray) */
                        umb_kerr_detail dx;
                        if (umb_kx_trace(&ray, &o, &x, &dx) != 0)
                            continue;
                        exact_traced++;
                        if (!KX_DOUBLE_ROOT_FIXED && x.hit == UMB_HIT_UNRESOLVED &&
                            isinf(x.rmin)) {
                            exact_unresolved++;
                            x.rmin = 0.0;
                        }
                        CHECK(kx_finite(&x, &dx));
                        CHECK(x.hit != UMB_HIT_UNRESOLVED);
                        continue;
                    }
                    const int rc = kx_case(&ray, &o, k == 0 ? -1 : 0, &x, &st, &differs);
                    CHECK(rc == 0);
                    if (rc == 0 && ds[k] >= 1e-12)
                        CHECK(x.hit == (sg > 0 ? UMB_HIT_SKY : UMB_HIT_HORIZON));
                }
        }
    }
    CHECK(st.refused == 0 && differs == 0);
    CHECK(exact_unresolved == 0);
    printf("kx nearly double roots: %d rays, class equal to the tracer's at d = 1e-8; of 24 "
           "exact double roots %d traced (finite, resolved), the rest refused\n",
           st.rays, exact_traced);
}

/* a -> 0: at a = +-1e-9 the closed form joins umb_trace_analytic (Schwarzschild) continuously:
 * the same end and crossing count, r_hit, azimuth and t_emit within 1e3 a (the response to a
 * small spin is linear and below 1e3 per unit a, tests/test_kerr_exact.c), and agrees with the
 * tracer. */
static void test_kx_small_spin(void)
{
    static const double pts[8][2] = {{5, 3}, {-4, 2}, {2, -6}, {0.5, 7},
                                     {-6, -1}, {0, 5}, {3, 0.01}, {-9, 4}};
    static const double incl[4] = {5.0, 60.0, 89.0, 150.0};
    kx_stats st = {0};
    int dummy = 0, n = 0;
    double worst = 0.0;
    for (int sp = -1; sp <= 1; sp += 2)
        for (int i = 0; i < 4; i++)
            for (int p = 0; p < 8; p++) {
                const double a = sp * 1e-9, th = incl[i] * DEG;
                umb_kerr_ray ray;
                CHECK(umb_kerr_ray_distant(a, th, pts[p][0], pts[p][1], &ray) == 0);
                umb_ray sr;
                schw_from_screen(th, pts[p][0], pts[p][1], &sr);
                for (int disk = 0; disk < 2; disk++) {
                    umb_trace_opts o = kx_opts(disk, 2.5, 20.0);
                    umb_trace_result x, s;
                    CHECK(kx_case(&ray, &o, 1, &x, &st, &dummy) == 0);
                    umb_trace_opts oa = o;
                    oa.method = UMB_INTEGRATOR_ANALYTIC;
                    umb_trace(&sr, &oa, &s); /* umb_trace_analytic, with the hit azimuth */
                    CHECK(x.hit == s.hit && x.order == s.order);
                    if (x.hit != s.hit || x.order != s.order)
                        continue;
                    double d = 0.0;
                    if (x.hit == UMB_HIT_DISK) {
                        d = fmax(d, fabs(x.r_hit - s.r_hit) / s.r_hit);
                        d = fmax(d, fabs(remainder(x.hit_azimuth - s.hit_azimuth, 2.0 * UMB_PI)));
                        d = fmax(d, fabs(x.t_emit - s.t_emit) / (1.0 + fabs(s.t_emit)));
                        CHECK(x.outgoing_at_hit == s.outgoing_at_hit);
                    }
                    if (x.hit == UMB_HIT_SKY)
                        for (int k = 0; k < 3; k++)
                            d = fmax(d, fabs(x.dir[k] - s.dir[k]));
                    CHECK(d <= 1e3 * 1e-9);
                    worst = fmax(worst, d);
                    n++;
                }
            }
    CHECK(st.refused == 0 && n == 128);
    printf("kx a = +-1e-9: %d rays against umb_trace_analytic, worst difference %.2g (1e3 a "
           "allowed); against the tracer worst %.2g\n",
           n, worst, st.worst);
}

/* a -> 1: a = 0.9999 and 1 - 1e-9 (and their negatives) against the tracer, distant and ZAMO
 * cameras (down to 1.2 M: inside the ergoregion, where some rays have E <= 0 and are refused);
 * a = +-1 and 1 - 1e-11 refused with -1 and the result left as it was (never NaN). */
static void test_kx_extremal(void)
{
    static const double spins[4] = {0.9999, 1.0 - 1e-9, -0.9999, -(1.0 - 1e-9)};
    static const double pts[6][2] = {{5, 3}, {-4, 2}, {2, -6}, {-2.5, 0.5}, {1.9, 1.0}, {7, -7}};
    kx_stats st = {0};
    int dummy = 0, zamo_refused = 0;
    for (int s = 0; s < 4; s++) {
        const double a = spins[s];
        for (int i = 0; i < 3; i++)
            for (int p = 0; p < 6; p++) {
                umb_kerr_ray ray;
                CHECK(umb_kerr_ray_distant(a, (20.0 + 30.0 * i) * DEG, pts[p][0], pts[p][1],
                                           &ray) == 0);
                for (int disk = 0; disk < 2; disk++) {
                    umb_trace_result x;
                    umb_trace_opts o = kx_opts(disk, 1.2, 20.0);
                    CHECK(kx_case(&ray, &o, 1, &x, &st, &dummy) == 0);
                }
            }
        for (int k = 0; k < 12; k++) {
            const double r_o = k < 6 ? 6.0 : 1.2, ang = (15.0 + 27.0 * k) * DEG;
            const double n[3] = {cos(ang), 0.6 * sin(ang), 0.8 * sin(ang)};
            umb_kerr_ray ray;
            CHECK(umb_kerr_ray_zamo(a, r_o, 80.0 * DEG, n, &ray) == 0);
            umb_trace_result x;
            umb_trace_opts o = kx_opts(1, 1.2, 20.0);
            const int before = st.refused;
            kx_case(&ray, &o, 1, &x, &st, &dummy);
            if (st.refused > before) {
                zamo_refused++;
                CHECK(r_o < 2.0 && ray.e <= 0.0); /* only negative-energy rays, in the ergoregion */
            }
        }
    }
    CHECK(st.compared >= 4 * 36);
    /* |a| = 1 and beyond the threshold: -1, and nothing written */
    const double refused[3] = {1.0, -1.0, 1.0 - 1e-11};
    for (int s = 0; s < 3; s++) {
        umb_kerr_ray ray;
        CHECK(umb_kerr_ray_distant(refused[s], 60.0 * DEG, 3.0, 4.0, &ray) == 0);
        umb_trace_opts o = kx_opts(1, 1.2, 20.0);
        umb_trace_result x;
        memset(&x, 0, sizeof x);
        x.hit = UMB_HIT_UNRESOLVED;
        x.r_hit = 42.0;
        CHECK(umb_kx_trace(&ray, &o, &x, NULL) == -1);
        CHECK(x.hit == UMB_HIT_UNRESOLVED && x.r_hit == 42.0 && x.steps == 0);
    }
    printf("kx a -> 1: %d rays, %d compared with the tracer (worst %.2g), %d ZAMO rays refused "
           "(E <= 0); a = +-1 and 1 - 1e-11 refused\n",
           st.rays, st.compared, st.worst, zamo_refused);
}

int main(void)
{
    test_winding_rays();
    test_scenes();
    test_temperatures();
    test_kx_critical();
    test_kx_poles();
    test_kx_equatorial();
    test_kx_double_roots();
    test_kx_small_spin();
    test_kx_extremal();
    CHECK_DONE();
}
