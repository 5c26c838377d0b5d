/*
 * test_thickness.c - the soft disk (disk.thickness > 0, docs/thickness.md).
 *
 * 1. The column a tracer reports through a thin slab equals its closed form at each crossing:
 *    for H << r the ray is straight across the slab, so
 *        C_k = integral exp(-z^2/2H^2) dlambda = H sqrt(2 pi) / |dz/dlambda|,
 *    and at the plane dz/dlambda = n_z'/r in Mino time with |n_z'| = sqrt(Q) there (the polar
 *    first integral at cos(theta) = 0, Carter 1968), so C_k = H sqrt(2 pi) r_k / sqrt(Q) for Kerr;
 *    for Schwarzschild Q = b^2 R_z^2 with R_z the amplitude of z/r along the orbit plane.
 * 2. Opacity -> infinity: the slab is opaque (A = 1 wherever the thin disk is hit), and as H -> 0
 *    the image converges to the opaque thin disk's (the tau = 1 surface sits ~ H sqrt(2 ln tau)
 *    above the plane, so the difference shrinks in proportion to H).
 * 3. Optical depth -> 0: A -> 0, in proportion to the opacity.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "physics/binet.h"
#include "physics/constants.h"
#include "physics/geodesic.h"
#include "physics/kerr.h"
#include "render/render.h"
#include "scene/scene.h"

#define DEG (UMB_PI / 180.0)
#define MAXK 8

/* Column and column-weighted radius per passage through the slab that crosses the plane. A
 * passage runs from one maximum of |z| to the next; its crossing splits it between two orders. */
typedef struct {
    double col[MAXK], rw[MAXK];
    int first_order[MAXK], crosses[MAXK];
    int n;                 /* passages so far (the current one is n - 1) */
    double last_z;
    int rising;
} per_order;

static int collect(void *ctx, const umb_layer_segment *s)
{
    per_order *p = ctx;
    const double az = fabs(s->z);
    if (p->n == 0 || (p->rising && az < p->last_z)) {
        if (p->n == MAXK)
            return 0;
        p->first_order[p->n] = s->order;
        p->n++;
        p->rising = 0;
    }
    if (az > p->last_z)
        p->rising = 1;
    p->last_z = az;
    const int k = p->n - 1;
    p->col[k] += s->column;
    p->rw[k] += s->column * s->r;
    p->crosses[k] |= s->order != p->first_order[k];
    return 0;
}

static umb_trace_opts opts(double tol, double r_in, double r_out)
{
    umb_trace_opts o;
    memset(&o, 0, sizeof o);
    o.method = UMB_INTEGRATOR_DOPRI5;
    o.tolerance = tol;
    o.step = 0.002;
    o.max_steps = 1000000;
    o.disk = 1;
    o.r_in = r_in;
    o.r_out = r_out;
    o.need_escape = 1;
    return o;
}

/* Compares each order's column with H sqrt(2 pi) r_k / sqrt(Q); returns the worst relative error. */
static double check_orders(const per_order *p, double H, double sqrt_q, int *orders)
{
    double worst = 0.0;
    *orders = 0;
    for (int k = 0; k < p->n; k++) {
        if (!p->crosses[k])
            continue;
        const double r = p->rw[k] / p->col[k];
        const double want = H * sqrt(2.0 * UMB_PI) * r / sqrt_q;
        worst = fmax(worst, fabs(p->col[k] / want - 1.0));
        if (getenv("VERBOSE"))
            fprintf(stderr, "  order %d r %.4f col %.6e want %.6e\n", k, r, p->col[k], want);
        (*orders)++;
    }
    return worst;
}

static void test_schwarzschild_column(void)
{
    const double H = 1e-4;
    double worst = 0.0;
    int total = 0;
    for (int i = 0; i < 12; i++) {
        /* Distant rays at 70 deg, offsets around the ring: several have orders 1 and 2 */
        const double inc = 70.0 * DEG, psi = 0.5 + 0.47 * i;
        const double b = 5.25 + 0.35 * i;
        umb_ray ray;
        memset(&ray, 0, sizeof ray);
        const double er[3] = {sin(inc), 0.0, cos(inc)}, up[3] = {-cos(inc), 0.0, sin(inc)};
        for (int j = 0; j < 3; j++) {
            ray.ex[j] = er[j];
            ray.ey[j] = cos(psi) * (j == 1) + sin(psi) * up[j];
        }
        ray.b = b;
        ray.u0 = 0.0;
        ray.w0 = 1.0 / b;
        per_order p;
        memset(&p, 0, sizeof p);
        const umb_layer layer = {H, collect, &p, 0.0};
        umb_trace_result res;
        const umb_trace_opts o = opts(1e-11, 2.0, 200.0);
        umb_trace_layer(&ray, &o, &layer, &res);
        CHECK(res.hit == UMB_HIT_SKY || res.hit == UMB_HIT_HORIZON);
        const double rz = hypot(ray.ex[2], ray.ey[2]);
        int n;
        worst = fmax(worst, check_orders(&p, H, b * rz, &n));
        total += n;
    }
    /* Simpson's rule on the Gaussian in steps of 0.4 H and the cut at 6 H (1.5e-8) err by ~1e-6;
     * the straight-line approximation by (H/r)^2 ~ 1e-9. */
    fprintf(stderr, "schwarzschild: %d crossings, column worst relative error %.2e\n", total, worst);
    CHECK(total >= 16);
    CHECK(worst < 1e-5); /* measured 9e-7 */
}

static void test_kerr_column(void)
{
    const double H = 1e-4;
    double worst = 0.0;
    int total = 0;
    for (int i = 0; i < 12; i++) {
        const double a = i % 2 ? 0.9 : -0.6, th = (40.0 + 5.0 * i) * DEG;
        const double psi = 0.3 + 0.53 * i, rho = 4.0 + 0.5 * i;
        umb_kerr_ray ray;
        CHECK(umb_kerr_ray_distant(a, th, rho * cos(psi), rho * sin(psi), &ray) == 0);
        per_order p;
        memset(&p, 0, sizeof p);
        const umb_layer layer = {H, collect, &p, 0.0};
        umb_trace_result res;
        const umb_trace_opts o = opts(1e-11, umb_kerr_horizon(a) * 1.01, 200.0);
        umb_kerr_trace_layer(&ray, &o, &layer, &res, NULL);
        int n;
        worst = fmax(worst, check_orders(&p, H, sqrt(ray.q), &n));
        total += n;
    }
    fprintf(stderr, "kerr: %d crossings, column worst relative error %.2e\n", total, worst);
    CHECK(total >= 16);
    CHECK(worst < 1e-5); /* measured 1.7e-6 */
}

/* Total column of a ray, summed over its segments. */
static int add_column(void *ctx, const umb_layer_segment *s)
{
    *(double *)ctx += s->column;
    return 0;
}

/* The disk's sharp radial edges: rays whose periapsis lies near r_in pass through the slab
 * along it and cross the edge inside the slab. Their column against an independent brute-force
 * sum (RK4 on the Binet equation in steps of 2e-5 rad, the midpoint rule on the Gaussian, the
 * edge cells weighted by the part of their radii inside). Without landing on the edges, Simpson steps straddling them erred by up
 * to 17% (5.6% on these rays); landed, 6.7e-4 of (C + 0.01). */
static void test_edges(void)
{
    const double H = 0.3, r_in = 6.0, r_out = 12.0, inc = 80.0 * DEG;
    double worst = 0.0;
    int n = 0;
    for (int i = 0; i < 24; i++) {
        const double b = 5.6 + 0.07 * i, psi = 1.4 + 0.013 * i; /* periapses 4.1 .. 6.1 M */
        umb_ray ray;
        memset(&ray, 0, sizeof ray);
        const double er[3] = {sin(inc), 0.0, cos(inc)}, up[3] = {-cos(inc), 0.0, sin(inc)};
        for (int j = 0; j < 3; j++) {
            ray.ex[j] = er[j];
            ray.ey[j] = cos(psi) * (j == 1) + sin(psi) * up[j];
        }
        ray.b = b;
        ray.w0 = 1.0 / b;
        double col = 0.0;
        const umb_layer layer = {H, add_column, &col, 0.0};
        umb_trace_result res;
        const umb_trace_opts o = opts(1e-11, r_in, r_out);
        umb_trace_layer(&ray, &o, &layer, &res);
        /* brute force: from infinity until escape or capture */
        umb_binet_state y = {0.0, 1.0 / b};
        const double h = 2e-5;
        double ref = 0.0, phi = 0.0;
        for (long k = 0; k < 2000000; k++) {
            const umb_binet_state y1 = umb_rk4_step(y, h);
            const double um = 0.5 * (y.u + y1.u), pm = phi + 0.5 * h;
            if (y.u > 0.0 && y1.u > 0.0) {
                /* the part of the cell inside the radii, linear in r across it */
                const double ra = 1.0 / y.u, rb = 1.0 / y1.u;
                const double lo = fmin(ra, rb), hi = fmax(ra, rb);
                const double in = hi > lo ? fmax(0.0, fmin(hi, r_out) - fmax(lo, r_in)) / (hi - lo)
                                          : (lo >= r_in && lo <= r_out);
                const double zr = cos(pm) * ray.ex[2] + sin(pm) * ray.ey[2];
                const double x = zr / (um * H);
                ref += h * in * exp(-0.5 * x * x) / (um * um * b);
            }
            y = y1;
            phi += h;
            if (y.u <= 0.0 || y.u >= 0.5)
                break;
        }
        if (!(ref > 1e-3))
            continue;
        /* the landing leaves up to 1e-3 H of a step across an edge: an absolute floor */
        worst = fmax(worst, fabs(col - ref) / (ref + 0.01));
        n++;
        if (getenv("VERBOSE"))
            fprintf(stderr, "  b %.3f col %.6e ref %.6e hit %d steps %ld\n", b, col, ref, res.hit,
                    res.steps);
    }
    fprintf(stderr, "edges: %d rays through the inner edge, column worst error %.2e of (C + 0.01)\n",
            n, worst);
    CHECK(n >= 10);
    CHECK(worst < 2e-3); /* measured 6.7e-4 */
}

static const char *SCENE; /* below */

/* A radial ray (aimed at the centre) passes through the slab too: in the plane its column is
 * the length of [r_in, r_out] it crosses (dlambda = |dr| for E = 1), and the centre pixel of an
 * edge-on image looks like its neighbours. */
static void test_radial(void)
{
    umb_ray ray;
    memset(&ray, 0, sizeof ray);
    ray.ex[0] = 1.0;  /* camera on the x axis, in the plane */
    ray.ey[1] = 1.0;
    ray.u0 = 1.0 / 30.0;
    ray.w0 = 1.0;     /* inward */
    ray.radial = 1;
    double col = 0.0;
    const umb_layer layer = {0.1, add_column, &col, 0.0};
    umb_trace_result res;
    const umb_trace_opts o = opts(1e-11, 6.0, 20.0);
    umb_trace_layer(&ray, &o, &layer, &res);
    CHECK_NEAR(col, 14.0, 1e-12);
    CHECK(res.hit == UMB_HIT_HORIZON);

    umb_scene sc;
    umb_image img;
    char err[512];
    const char *sets[] = {"image.width=41", "image.height=21", "camera.inclination=90",
                          "disk.thickness=0.3", "disk.opacity=5"};
    CHECK(umb_scene_load_string(SCENE, "radial", sets, 5, &sc, err, sizeof err) == 0);
    CHECK(umb_render(&sc, 0, &img, NULL, NULL, err, sizeof err) == 0);
    const size_t c = (size_t)10 * 41 + 20, l = c - 1, r = c + 1;
    CHECK(img.aov[UMB_CH_HIT][c] == UMB_HIT_DISK);
    CHECK_NEAR(img.rgba[1][c] / (0.5 * (img.rgba[1][l] + img.rgba[1][r])), 1.0, 0.05);
    umb_image_free(&img);
    umb_scene_free(&sc);
}

/* A tracer with a layer that never stops it finds the same geometry as without one. */
static void test_layer_keeps_geometry(void)
{
    umb_kerr_ray ray;
    CHECK(umb_kerr_ray_distant(0.9, 60.0 * DEG, 2.0, 5.5, &ray) == 0);
    per_order p;
    memset(&p, 0, sizeof p);
    const umb_layer layer = {0.01, collect, &p, 0.0};
    umb_trace_result r0, r1;
    umb_trace_opts o = opts(1e-11, 3.0, 30.0);
    umb_kerr_trace_layer(&ray, &o, &layer, &r1, NULL);
    o.disk = 0;
    umb_kerr_trace(&ray, &o, &r0, NULL);
    CHECK(r1.hit == r0.hit);
    CHECK(r1.order == r0.order);
    for (int i = 0; i < 3; i++)
        CHECK_NEAR(r1.dir[i], r0.dir[i], 1e-8);
}

static const char *SCENE =
    "camera: {model: pinhole, distance: 40, fov: 45, inclination: 75}\n"
    "image: {width: 64, height: 36, samples: 1}\n"
    "disk: {outer: 16, temperature: 8000}\n"
    "output: {aovs: [hit, rhit, redshift, time], exposure: 0}\n";

static int render(const char *const *sets, int n, umb_image *img)
{
    umb_scene sc;
    char err[512];
    if (umb_scene_load_string(SCENE, "thickness", sets, n, &sc, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return -1;
    }
    const int rc = umb_render(&sc, 0, img, NULL, NULL, err, sizeof err);
    if (rc)
        fprintf(stderr, "%s\n", err);
    umb_scene_free(&sc);
    return rc;
}

/* Statistics of the soft render against the thin one over the pixels both see as disk. */
typedef struct {
    int n;               /* pixels compared */
    double a_min;        /* smallest A of the soft render where the thin disk is hit */
    double rhit_med;     /* median |rhit difference| */
    double beauty_med;   /* median relative |beauty difference| (luminance-like: R+G+B) */
    double time_med;     /* median |physics.time difference|, M */
} compare;

static int cmp_d(const void *x, const void *y)
{
    const double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

static compare compare_to_thin(const umb_image *thin, const umb_image *soft)
{
    compare c = {0, 1.0, 0.0, 0.0, 0.0};
    const size_t np = (size_t)thin->width * thin->height;
    double *dr = malloc(np * sizeof *dr), *db = malloc(np * sizeof *db);
    double *dt = malloc(np * sizeof *dt);
    for (size_t i = 0; i < np; i++) {
        if (thin->aov[UMB_CH_HIT][i] != UMB_HIT_DISK)
            continue;
        c.a_min = fmin(c.a_min, soft->rgba[3][i]);
        if (soft->aov[UMB_CH_HIT][i] != UMB_HIT_DISK)
            continue;
        const double b0 = thin->rgba[0][i] + thin->rgba[1][i] + thin->rgba[2][i];
        const double b1 = soft->rgba[0][i] + soft->rgba[1][i] + soft->rgba[2][i];
        if (!(b0 > 0.0))
            continue;
        dr[c.n] = fabs(soft->aov[UMB_CH_RHIT][i] - thin->aov[UMB_CH_RHIT][i]);
        db[c.n] = fabs(b1 / b0 - 1.0);
        dt[c.n] = fabs(soft->aov[UMB_CH_TIME][i] - thin->aov[UMB_CH_TIME][i]);
        c.n++;
    }
    if (c.n) {
        qsort(dr, c.n, sizeof *dr, cmp_d);
        qsort(db, c.n, sizeof *db, cmp_d);
        c.rhit_med = dr[c.n / 2];
        c.beauty_med = db[c.n / 2];
        qsort(dt, c.n, sizeof *dt, cmp_d);
        c.time_med = dt[c.n / 2];
    }
    free(dr);
    free(db);
    free(dt);
    return c;
}

static void test_opaque_limit(const char *spin)
{
    umb_image thin, soft;
    CHECK(render(&spin, 1, &thin) == 0);
    double prev_r = INFINITY, prev_b = INFINITY;
    const char *hs[] = {"disk.thickness=0.1", "disk.thickness=0.01", "disk.thickness=0.001"};
    const double H[] = {0.1, 0.01, 0.001};
    for (int k = 0; k < 3; k++) {
        const char *sets[] = {spin, hs[k], "disk.opacity=1000"};
        CHECK(render(sets, 3, &soft) == 0);
        const compare c = compare_to_thin(&thin, &soft);
        fprintf(stderr, "%s H %s tau 1000: %d pixels, A min %.9f, rhit median %.2e M, beauty "
                        "median %.2e, time median %.2e M\n", spin, hs[k] + 15, c.n, c.a_min, c.rhit_med,
                c.beauty_med, c.time_med);
        /* opaque: what the thin disk covers, the slab covers, to the tracer's stopping point */
        CHECK(c.a_min > 1.0 - 2e-6);
        CHECK(c.n > 500);
        /* ... and converging to it as H -> 0, at least 5x per decade (linear in H) */
        CHECK(c.rhit_med < 0.2 * prev_r || c.rhit_med < 1e-5);
        CHECK(c.beauty_med < 0.2 * prev_b || c.beauty_med < 1e-4);
        /* the emission time of the tau = 1 point: within a few H of the plane's (light
         * crosses the slab's upper layers in ~ H sqrt(2 ln tau) / cos i) */
        CHECK(c.time_med < 20.0 * H[k]);
        prev_r = c.rhit_med;
        prev_b = c.beauty_med;
        umb_image_free(&soft);
    }
    /* at H = 0.001: rhit within ~6 H (the tau = 1 surface seen at 75 deg), beauty within 0.1% */
    CHECK(prev_r < 1e-2);
    CHECK(prev_b < 1e-3);
    umb_image_free(&thin);
}

static void test_transparent_limit(void)
{
    /* Optical depth is linear in the opacity: with tau10 = -ln(1 - A(opacity / 10)), the full
     * opacity gives A = 1 - (1 - A(opacity / 10))^10 exactly (float32 storage: ~1e-7). */
    umb_image a1, a2;
    const char *s1[] = {"disk.thickness=0.05", "disk.opacity=1e-3"};
    const char *s2[] = {"disk.thickness=0.05", "disk.opacity=1e-4"};
    CHECK(render(s1, 2, &a1) == 0);
    CHECK(render(s2, 2, &a2) == 0);
    const size_t np = (size_t)a1.width * a1.height;
    double amax = 0.0, err = 0.0;
    int n = 0;
    for (size_t i = 0; i < np; i++) {
        if (a1.aov[UMB_CH_HIT][i] != UMB_HIT_SKY)
            continue; /* the hole's A is 1 */
        amax = fmax(amax, a1.rgba[3][i]);
        if (a1.rgba[3][i] > 1e-5) {
            const double want = -expm1(10.0 * log1p(-(double)a2.rgba[3][i]));
            err = fmax(err, fabs(a1.rgba[3][i] / want - 1.0));
            n++;
        }
    }
    fprintf(stderr, "opacity 1e-3: %d translucent sky pixels, A max %.3e, A vs 1 - (1 - "
                    "A(1e-4))^10 worst relative %.2e\n", n, amax, err);
    CHECK(n > 300);
    CHECK(amax > 1e-3 && amax < 0.2);
    CHECK(err < 1e-5);
    umb_image_free(&a1);
    umb_image_free(&a2);
}

int main(void)
{
    test_schwarzschild_column();
    test_kerr_column();
    test_layer_keeps_geometry();
    test_edges();
    test_radial();
    test_opaque_limit("spacetime.spin=0");
    test_opaque_limit("spacetime.spin=0.7");
    test_transparent_limit();
    CHECK_DONE();
}
