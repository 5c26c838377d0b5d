/*
 * test_validate.c - runs `umbra-validate --quick` (300 Schwarzschild rays, 320 Kerr rays and
 * two 48 x 27 scenes, about a second) and checks that its work-precision table is sane:
 *   - dopri5 at the default 1e-11 puts disk hits within 1e-6 M of the exact radius and
 *     misclassifies nothing;
 *   - dopri5 at 1e-12 and the analytic solution agree (r_hit to 1e-8 M, g to 1e-9, escape
 *     directions to 1e-8 rad);
 *   - rk4 converges with its step: each halving-or-so of the step does not make it worse
 *     (beyond a factor 2 of noise), and from step 0.2 to 0.005 the error falls by 1e4 or more
 *     (fourth order would give 40^4 = 2.6e6);
 *   - the analytic row is the reference (zero error) and its drift is at rounding level;
 *   - every method's row is present, with finite numbers.
 * Kerr (umb_kerr_trace, dopri5, against the closed form umb_kx_trace, umbra's Kerr reference;
 * 320 rays at spins 0.5, 0.9, 0.998, 0.9999, -0.9 and a 48 x 27 scene at a = 0.9):
 *   - every row present (all spins together and each spin; tolerances 1e-4 .. 1e-13, the
 *     closed form; the fallback counts; the scene; the reference checks), with finite numbers;
 *   - the reference is the closed form: its row has zero error, no drift and a few crossing
 *     evaluations a ray, and costs less than dopri5 at 1e-13; dopri5 at 1e-13 is measured
 *     against it (a nonzero error, equal to the closed form's check against it), and the
 *     closed form refuses at most 1% of the rays (their numerical fallback counted);
 *   - the error falls with the tolerance: r_hit max at 1e-12 at least 1e3 times below 1e-6, for
 *     the whole set and for each spin, and g and dir fall too;
 *   - no wrong class at 1e-10 and tighter, no unresolved ray anywhere;
 *   - the closed form agrees with independent solutions: with umb_kerr_trace at 1e-13 on every
 *     ray and with the Boyer-Lindquist RK4 integrator on a subset, at every spin (r_hit to
 *     1e-9 M, g to 1e-11, dir to 1e-10 rad, same class), and at a = 0 with the Schwarzschild
 *     closed form (r_hit to 1e-10 M, g to 1e-12, dir to 1e-11 rad, same class);
 *   - the scene at 1e-10 matches its 1e-13 render pixel for pixel in class.
 * The program's own output goes to the build tree, not to validation/results.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

typedef struct {
    char set[32], method[32];
    double param, rays, seconds, us, steps, unresolved, wrong;
    double rhit_max, rhit_med, g_max, g_med, dir_max, dir_med, drift_max;
} row;

static int read_rows(const char *path, row *rows, int cap)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    char line[1024];
    int n = 0;
    if (!fgets(line, sizeof line, f)) { /* header */
        fclose(f);
        return -1;
    }
    while (n < cap && fgets(line, sizeof line, f)) {
        row *r = &rows[n];
        char *tok = strtok(line, ",");
        if (!tok)
            continue;
        snprintf(r->set, sizeof r->set, "%s", tok);
        tok = strtok(NULL, ",");
        if (!tok)
            continue;
        snprintf(r->method, sizeof r->method, "%s", tok);
        double *v[] = {&r->param, &r->rays, &r->seconds, &r->us, &r->steps, &r->unresolved,
                       &r->wrong, &r->rhit_max, &r->rhit_med, &r->g_max, &r->g_med,
                       &r->dir_max, &r->dir_med, &r->drift_max};
        int ok = 1;
        for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
            tok = strtok(NULL, ",\n");
            if (!tok) {
                ok = 0;
                break;
            }
            *v[k] = strtod(tok, NULL);
        }
        n += ok;
    }
    fclose(f);
    return n;
}

static const row *find(const row *rows, int n, const char *set, const char *method, double p)
{
    for (int i = 0; i < n; i++)
        if (!strcmp(rows[i].set, set) && !strcmp(rows[i].method, method) &&
            fabs(rows[i].param - p) <= 1e-9 * fabs(p))
            return &rows[i];
    return NULL;
}

int main(void)
{
    const char *out = UMBRA_BINARY_DIR "/validate-quick";
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "\"%s/umbra-validate\" --quick --out \"%s\" > \"%s.log\" 2>&1",
             UMBRA_BINARY_DIR, out, out);
    const int rc = system(cmd);
    CHECK(rc == 0);
    if (rc != 0) {
        fprintf(stderr, "umbra-validate failed; see %s.log\n", out);
        CHECK_DONE();
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/work-precision.csv", out);
    row rows[160];
    const int n = read_rows(path, rows, 160);
    /* 18 methods, rays and scene; Kerr: 10 tolerances and the closed form for all spins and
     * each of 5; 6 fallback counts; 1 + 2 x 6 reference checks; 7 scene renders */
    CHECK(n == 2 * 18 + 11 * 6 + 6 + 13 + 7);

    for (int i = 0; i < n; i++) {
        const row *r = &rows[i];
        CHECK(isfinite(r->seconds) && r->seconds >= 0.0);
        CHECK(isfinite(r->rhit_max) && isfinite(r->g_max) && isfinite(r->dir_max));
        CHECK(isfinite(r->drift_max));
    }

    const row *d_def = find(rows, n, "rays", "dopri5", 1e-11); /* the default tolerance */
    const row *d12 = find(rows, n, "rays", "dopri5", 1e-12);
    const row *an = find(rows, n, "rays", "analytic", 0.0);
    const row *seed = find(rows, n, "rays", "seed", 0.0);
    CHECK(d_def && d12 && an && seed);
    if (d_def) {
        CHECK(d_def->rhit_max < 1e-6);
        CHECK(d_def->wrong == 0 && d_def->unresolved == 0);
    }
    if (d12) {
        CHECK(d12->rhit_max < 1e-8);
        CHECK(d12->g_max < 1e-9);
        CHECK(d12->dir_max < 1e-8);
        CHECK(d12->wrong == 0);
        CHECK(d12->drift_max < 1e-9);
    }
    if (an) {
        CHECK(an->rhit_max == 0.0 && an->wrong == 0 && an->unresolved == 0);
        CHECK(an->drift_max < 1e-13);
        CHECK(an->steps < 6.0); /* a few special-function evaluations per ray */
    }
    if (seed) /* the baseline: 125 steps, plus a dopri5 tail for escapes */
        CHECK(seed->steps > 0.0 && seed->unresolved >= 0.0);

    /* rk4: monotone-ish convergence in the step */
    const double steps[6] = {0.2, 0.1, 0.05, 0.02, 0.01, 0.005};
    double prev = INFINITY, prev_dir = INFINITY, first = 0.0, last = 0.0;
    for (int k = 0; k < 6; k++) {
        const row *r = find(rows, n, "rays", "rk4", steps[k]);
        CHECK(r != NULL);
        if (!r)
            continue;
        CHECK(r->wrong == 0);
        CHECK(r->rhit_max <= 2.0 * prev);
        CHECK(r->dir_max <= 2.0 * prev_dir);
        prev = r->rhit_max;
        prev_dir = r->dir_max;
        if (k == 0)
            first = r->rhit_max;
        last = r->rhit_max;
    }
    CHECK(last * 1e4 <= first);

    /* dopri5: tightening the tolerance from 1e-6 to 1e-12 shrinks the error by 1e4 or more */
    const row *d6 = find(rows, n, "rays", "dopri5", 1e-6);
    CHECK(d6 && d12 && d12->rhit_max * 1e4 <= d6->rhit_max);

    /* the scene: dopri5 at its default matches the analytic render pixel for pixel */
    const row *s_def = find(rows, n, "scene", "dopri5", 1e-11);
    CHECK(s_def && s_def->wrong == 0 && s_def->unresolved == 0 && s_def->rhit_max < 1e-4);

    /* ---- Kerr ---- */
    const char *ksets[6] = {"kerr",        "kerr-a0.5",    "kerr-a0.9",
                            "kerr-a0.998", "kerr-a0.9999", "kerr-a-0.9"};
    const char *fsets[6] = {"kerr-fallback",        "kerr-fallback-a0.5",
                            "kerr-fallback-a0.9",   "kerr-fallback-a0.998",
                            "kerr-fallback-a0.9999", "kerr-fallback-a-0.9"};
    const char *csets[6] = {"kerr-check",        "kerr-check-a0.5",    "kerr-check-a0.9",
                            "kerr-check-a0.998", "kerr-check-a0.9999", "kerr-check-a-0.9"};
    const double ktols[10] = {1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13};
    for (int s = 0; s < 6; s++) {
        for (int t = 0; t < 10; t++) {
            const row *r = find(rows, n, ksets[s], "dopri5", ktols[t]);
            CHECK(r != NULL);
            if (!r)
                continue;
            CHECK(r->unresolved == 0);
            if (ktols[t] <= 1e-10)
                CHECK(r->wrong == 0);
            CHECK(r->steps > 0.0);
        }
        const row *k6 = find(rows, n, ksets[s], "dopri5", 1e-6);
        const row *k12 = find(rows, n, ksets[s], "dopri5", 1e-12);
        const row *k13 = find(rows, n, ksets[s], "dopri5", 1e-13);
        const row *kx = find(rows, n, ksets[s], "analytic", 0.0);
        const row *fb = find(rows, n, fsets[s], "dopri5", 1e-13);
        const row *c13 = find(rows, n, csets[s], "dopri5", 1e-13);
        CHECK(k6 && k12 && k13 && kx && fb && c13);
        if (k6 && k12) {
            CHECK(k12->rhit_max * 1e3 <= k6->rhit_max);
            CHECK(k12->g_max * 1e3 <= k6->g_max);
            CHECK(k12->dir_max * 1e3 <= k6->dir_max);
            CHECK(k12->drift_max < k6->drift_max);
            CHECK(k12->rhit_max < 1e-8); /* ~2e-10 M now */
        }
        /* the reference is the closed form: zero error against itself, no drift, a few
         * crossing evaluations a ray; the numerical tracer at 1e-13 is measured against it
         * (a self-referenced 1e-13 row would be exactly 0), as the closed form's check against
         * that tracer says; the numerical fallback is the exception */
        if (kx) {
            CHECK(kx->rhit_max == 0.0 && kx->g_max == 0.0 && kx->dir_max == 0.0);
            CHECK(kx->wrong == 0 && kx->unresolved == 0 && kx->drift_max == 0.0);
            CHECK(kx->steps >= 1.0 && kx->steps < 20.0);
        }
        if (fb && kx)
            CHECK(fb->rays <= 0.01 * kx->rays);
        if (k13) {
            CHECK(k13->rhit_max > 0.0 && k13->dir_max > 0.0);
            CHECK(k13->rhit_max < 1e-9 && k13->wrong == 0 && k13->drift_max < 1e-11);
        }
        if (k13 && c13 && fb && fb->rays == 0) {
            CHECK(c13->rays == k13->rays);
            CHECK(c13->rhit_max == k13->rhit_max && c13->dir_max == k13->dir_max);
        }
        if (c13) { /* the closed form against umb_kerr_trace at 1e-13 on every ray it covers */
            CHECK(c13->wrong == 0 && c13->unresolved == 0);
            CHECK(c13->rhit_max < 1e-9);
            CHECK(c13->g_max < 1e-11);
            CHECK(c13->dir_max < 1e-10);
        }
        if (s == 0 && kx && k13) /* the closed form is the cheaper reference (~20x) */
            CHECK(kx->us < k13->us);
    }
    /* the closed form against independent solutions */
    const row *c0 = find(rows, n, "kerr-check", "analytic", 0.0);
    CHECK(c0 && c0->rays >= 100);
    if (c0) { /* a = 0: the Schwarzschild closed form */
        CHECK(c0->wrong == 0 && c0->unresolved == 0);
        CHECK(c0->rhit_max < 1e-10);
        CHECK(c0->g_max < 1e-12);
        CHECK(c0->dir_max < 1e-11);
    }
    for (int s = 0; s < 6; s++) {
        const row *c = find(rows, n, csets[s], "bl-rk4", 1e-13);
        CHECK(c && c->rays >= (s ? 5 : 20));
        if (!c)
            continue;
        CHECK(c->wrong == 0 && c->unresolved == 0);
        CHECK(c->rhit_max < 1e-9);
        CHECK(c->g_max < 1e-11);
        CHECK(c->dir_max < 1e-10);
    }
    /* the scene */
    const double stols[7] = {1e-4, 1e-6, 1e-8, 1e-10, 1e-11, 1e-12, 1e-13};
    for (int t = 0; t < 7; t++) {
        const row *r = find(rows, n, "kerr-scene", "dopri5", stols[t]);
        CHECK(r != NULL);
        if (r && stols[t] <= 1e-10)
            CHECK(r->wrong == 0 && r->unresolved == 0 && r->rhit_max < 1e-5);
    }
    CHECK_DONE();
}
