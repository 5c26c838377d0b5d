/*
 * ray_cost.c - the cost of one ray by spin, method and image order (a benchmark, not a test).
 *
 * Usage: umbra-ray-cost SCENE [--set key=value ...] [--size WxH] [--seconds S]
 *
 * The scene's camera and disk, at each spin of a fixed list, traced pixel-centre ray by ray on a
 * W x H grid (default 160 x 90), single-threaded: every ray is first traced once to sort it
 * into its class (disk image of order 0, 1, 2, 3+; captured; escaped), then each class is traced
 * again and again for at least S seconds (default 0.2) of CPU time, for the closed form and for
 * dopri5 at the scene's tolerance, without and with the emission time. The table gives
 * microseconds a ray. Only the tracer is timed: no shading, no output.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "physics/spacetime.h"
#include "render/camera.h"
#include "render/render.h"
#include "scene/scene.h"

enum { CLS_ORDER0, CLS_ORDER1, CLS_ORDER2, CLS_ORDER3, CLS_CAPTURED, CLS_ESCAPED, CLS_N };
static const char *const cls_name[CLS_N] = {"disk n=0", "disk n=1", "disk n=2", "disk n=3+",
                                            "captured", "escaped"};

static double cpu_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int classify(const umb_trace_result *r)
{
    if (r->hit == UMB_HIT_DISK)
        return r->order >= 3 ? CLS_ORDER3 : r->order;
    return r->hit == UMB_HIT_HORIZON ? CLS_CAPTURED : CLS_ESCAPED;
}

/* The renderer's options for a pixel-centre ray of the scene (escape direction wanted, as
 * for the sky and stmap), with the given method and time. */
static umb_trace_opts opts_for(const umb_scene *sc, umb_integrator m, int need_time)
{
    umb_trace_opts o;
    umb_render_trace_opts(&o, sc, 1);
    o.method = m;
    o.need_time = need_time;
    return o;
}

/* Microseconds of CPU a ray over the n rays, traced for at least `seconds` in all. */
static double time_rays(const umb_geo_ray *rays, int n, const umb_trace_opts *o, double seconds)
{
    if (n == 0)
        return 0.0;
    long traced = 0;
    double sink = 0.0;
    const double t0 = cpu_seconds();
    double t = t0;
    do {
        for (int i = 0; i < n; i++) {
            umb_trace_result res;
            umb_spacetime_trace(&rays[i], o, &res);
            sink += res.r_hit + res.t_emit; /* keeps the work observable */
        }
        traced += n;
        t = cpu_seconds();
    } while (t - t0 < seconds);
    if (sink == 1.2345e300)
        fputc(' ', stderr);
    return 1e6 * (t - t0) / (double)traced;
}

int main(int argc, char **argv)
{
    if (argc < 2 || !strcmp(argv[1], "--help")) {
        fprintf(stderr, "usage: umbra-ray-cost SCENE [--set key=value ...] [--size WxH] "
                        "[--seconds S]\n");
        return argc < 2 ? 2 : 0;
    }
    const char *sets[64];
    int nsets = 0, W = 160, H = 90;
    double seconds = 0.2;
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--set") && i + 1 < argc && nsets < 60)
            sets[nsets++] = argv[++i];
        else if (!strcmp(argv[i], "--size") && i + 1 < argc &&
                 sscanf(argv[++i], "%dx%d", &W, &H) == 2 && W > 0 && H > 0 && W <= 4096 &&
                 H <= 4096)
            continue;
        else if (!strcmp(argv[i], "--seconds") && i + 1 < argc &&
                 (seconds = atof(argv[++i])) > 0.0 && seconds <= 60.0)
            continue;
        else {
            fprintf(stderr, "umbra-ray-cost: bad argument '%s' (allowed: --set key=value, "
                            "--size WxH up to 4096x4096, --seconds 0-60)\n", argv[i]);
            return 2;
        }
    }
    static const double spins[] = {0.0, 0.5, 0.9, 0.998, -0.9};
    const int nspin = (int)(sizeof spins / sizeof spins[0]);
    umb_geo_ray *rays = malloc((size_t)W * H * sizeof *rays);
    umb_geo_ray *sorted = malloc((size_t)W * H * sizeof *sorted);
    if (!rays || !sorted) {
        fprintf(stderr, "umbra-ray-cost: out of memory\n");
        return 1;
    }
    printf("%-7s %-10s %7s %9s %9s %9s %9s\n", "spin", "class", "rays", "analytic",
           "+time", "dopri5", "+time");
    for (int s = 0; s < nspin; s++) {
        char spin_set[64], err[1024];
        snprintf(spin_set, sizeof spin_set, "spacetime.spin=%.17g", spins[s]);
        sets[nsets] = spin_set;
        sets[nsets + 1] = "image.samples=1";
        umb_scene sc;
        if (umb_scene_load(argv[1], sets, nsets + 2, &sc, err, sizeof err) != 0) {
            fprintf(stderr, "umbra-ray-cost: %s\n", err);
            return 1;
        }
        sc.image.width = W;
        sc.image.height = H;
        umb_camera cam;
        umb_camera_init(&cam, &sc);
        const umb_trace_opts cls_o = opts_for(&sc, UMB_INTEGRATOR_ANALYTIC, 0);
        int count[CLS_N] = {0}, start[CLS_N + 1];
        int *cls = malloc((size_t)W * H * sizeof *cls);
        if (!cls) {
            fprintf(stderr, "umbra-ray-cost: out of memory\n");
            return 1;
        }
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                umb_camera_ray cr;
                umb_trace_result res;
                umb_camera_generate(&cam, x + 0.5, y + 0.5, &cr);
                const int i = y * W + x;
                rays[i] = cr.geo;
                umb_spacetime_trace(&cr.geo, &cls_o, &res);
                cls[i] = classify(&res);
                count[cls[i]]++;
            }
        start[0] = 0;
        for (int k = 0; k < CLS_N; k++)
            start[k + 1] = start[k] + count[k];
        int fill[CLS_N];
        memcpy(fill, start, sizeof fill);
        for (int i = 0; i < W * H; i++)
            sorted[fill[cls[i]]++] = rays[i];
        free(cls);
        const umb_integrator ms[2] = {UMB_INTEGRATOR_ANALYTIC, UMB_INTEGRATOR_DOPRI5};
        double all[4] = {0, 0, 0, 0};
        for (int k = 0; k <= CLS_N; k++) {
            const int whole = k == CLS_N;
            const int n = whole ? W * H : count[k];
            const umb_geo_ray *set = whole ? sorted : sorted + start[k];
            double us[4];
            for (int m = 0; m < 2; m++)
                for (int t = 0; t < 2; t++) {
                    const umb_trace_opts o = opts_for(&sc, ms[m], t);
                    us[2 * m + t] = whole ? all[2 * m + t] / (W * H)
                                          : time_rays(set, n, &o, seconds * n / (W * H) + 0.02);
                    if (!whole)
                        all[2 * m + t] += us[2 * m + t] * n;
                }
            if (n)
                printf("%-7.4g %-10s %7d %9.2f %9.2f %9.2f %9.2f\n", spins[s],
                       whole ? "all" : cls_name[k], n, us[0], us[1], us[2], us[3]);
        }
        umb_scene_free(&sc);
    }
    free(rays);
    free(sorted);
    return 0;
}
