/* test_spacetime.c - the spacetime interface (spacetime.h): the ray's tag, its camera-measured
 * constants, and that the one trace call is exactly the variant's own tracer. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "physics/disk.h"
#include "physics/spacetime.h"
#include "render/camera.h"
#include "scene/scene.h"

static int load(umb_scene *sc, const char *spin)
{
    char set0[64], err[256];
    snprintf(set0, sizeof set0, "spacetime.spin=%s", spin);
    const char *sets[] = {set0, "image.width=32", "image.height=18", "camera.distance=30"};
    if (umb_scene_load(NULL, sets, 4, sc, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return -1;
    }
    return 0;
}

static void opts_for(umb_trace_opts *o, umb_integrator m)
{
    memset(o, 0, sizeof *o);
    o->method = m;
    o->tolerance = 1e-10;
    o->step = 0.02;
    o->max_steps = 100000;
    o->disk = 1;
    o->r_in = 6.0;
    o->r_out = 20.0;
    o->need_escape = 1;
}

static int same_result(const umb_trace_result *a, const umb_trace_result *b)
{
    return a->hit == b->hit && a->order == b->order && a->steps == b->steps &&
           memcmp(&a->r_hit, &b->r_hit, sizeof a->r_hit) == 0 &&
           memcmp(&a->phi_end, &b->phi_end, sizeof a->phi_end) == 0 &&
           memcmp(a->dir, b->dir, sizeof a->dir) == 0 &&
           memcmp(&a->hit_azimuth, &b->hit_azimuth, sizeof a->hit_azimuth) == 0;
}

/* Spin 0: Schwarzschild rays, e_obs = nu_inf = the static camera's blueshift; the interface's
 * trace is umb_trace for every method. Spin: Kerr rays with the camera's energy 1 and
 * nu_inf = 1/E; analytic is the closed form (or its counted dopri5 fallback), dopri5 the
 * Mino-time tracer. */
static void test_dispatch_is_the_variants_tracer(void)
{
    umb_scene sc;
    CHECK(load(&sc, "0") == 0);
    umb_camera cam;
    umb_camera_init(&cam, &sc);
    CHECK(cam.st.kind == UMB_SPACETIME_SCHWARZSCHILD && cam.st.geometry_closed_form);
    CHECK(umb_spacetime_disk_inner(&cam.st, 2.0) == 2.0);
    const umb_integrator ms[] = {UMB_INTEGRATOR_ANALYTIC, UMB_INTEGRATOR_DOPRI5,
                                 UMB_INTEGRATOR_RK4, UMB_INTEGRATOR_SEED};
    for (int y = 0; y < 18; y += 3)
        for (int x = 0; x < 32; x += 3) {
            umb_camera_ray cr;
            umb_camera_generate(&cam, x + 0.5, y + 0.5, &cr);
            CHECK(cr.geo.kind == UMB_SPACETIME_SCHWARZSCHILD);
            CHECK(cr.geo.e_obs == cam.nu_obs && cr.geo.nu_inf == cam.nu_obs);
            for (int m = 0; m < 4; m++) {
                umb_trace_opts o;
                opts_for(&o, ms[m]);
                umb_trace_result a, b;
                CHECK(umb_spacetime_trace(&cr.geo, &o, &a) == 0);
                umb_trace(&cr.geo.schw, &o, &b);
                CHECK(same_result(&a, &b));
            }
        }
    umb_scene_free(&sc);

    CHECK(load(&sc, "0.9") == 0);
    umb_camera_init(&cam, &sc);
    CHECK(cam.st.kind == UMB_SPACETIME_KERR && !cam.st.geometry_closed_form);
    CHECK(umb_spacetime_disk_inner(&cam.st, 0.0) > umb_kerr_horizon(0.9));
    for (int y = 0; y < 18; y += 3)
        for (int x = 0; x < 32; x += 3) {
            umb_camera_ray cr;
            umb_camera_generate(&cam, x + 0.5, y + 0.5, &cr);
            CHECK(cr.geo.kind == UMB_SPACETIME_KERR && cr.geo.e_obs == 1.0);
            CHECK(cr.geo.nu_inf == cr.geo.kerr.nu_obs && cr.geo.lambda == cr.geo.kerr.lambda);
            umb_trace_opts o;
            umb_trace_result a, b;
            opts_for(&o, UMB_INTEGRATOR_DOPRI5);
            CHECK(umb_spacetime_trace(&cr.geo, &o, &a) == 0);
            umb_kerr_trace(&cr.geo.kerr, &o, &b, NULL);
            CHECK(same_result(&a, &b));
            opts_for(&o, UMB_INTEGRATOR_ANALYTIC);
            const int fell_back = umb_spacetime_trace(&cr.geo, &o, &a);
            if (fell_back)
                umb_kerr_trace(&cr.geo.kerr, &o, &b, NULL);
            else
                CHECK(umb_kx_trace(&cr.geo.kerr, &o, &b, NULL) == 0);
            CHECK(same_result(&a, &b));
        }
    umb_scene_free(&sc);
}

/* One normalisation: the two variants' rays state the same physics through e_obs. As the spin
 * goes to 0 the ZAMO becomes the static camera, so a Kerr ray's nu_inf and the redshift of its
 * disk hit must join the Schwarzschild ray's (whose units differ by the factor nu_obs). */
static void test_energy_normalisation_joins_at_zero_spin(void)
{
    umb_scene s0, s1;
    CHECK(load(&s0, "0") == 0 && load(&s1, "1e-9") == 0);
    umb_camera c0, c1;
    umb_camera_init(&c0, &s0);
    umb_camera_init(&c1, &s1);
    CHECK(c1.st.kind == UMB_SPACETIME_KERR);
    umb_disk d0, d1;
    CHECK(umb_disk_init(&d0, 0.0, UMB_FLUX_NOVIKOV_THORNE, 6.0, 20.0, 8000.0) == 0);
    CHECK(umb_disk_init(&d1, 1e-9, UMB_FLUX_NOVIKOV_THORNE, 6.0, 20.0, 8000.0) == 0);
    int hits = 0;
    for (int y = 0; y < 18; y += 2)
        for (int x = 0; x < 32; x += 2) {
            umb_camera_ray r0, r1;
            umb_camera_generate(&c0, x + 0.5, y + 0.5, &r0);
            umb_camera_generate(&c1, x + 0.5, y + 0.5, &r1);
            CHECK(fabs(r1.geo.nu_inf - r0.geo.nu_inf) < 1e-7 * r0.geo.nu_inf);
            umb_trace_opts o;
            opts_for(&o, UMB_INTEGRATOR_DOPRI5);
            umb_trace_result a, b;
            umb_spacetime_trace(&r0.geo, &o, &a);
            umb_spacetime_trace(&r1.geo, &o, &b);
            if (a.hit != UMB_HIT_DISK || b.hit != UMB_HIT_DISK)
                continue;
            hits++;
            const umb_disk_photon p0 = umb_geo_photon(&c0.st, &r0.geo);
            const umb_disk_photon p1 = umb_geo_photon(&c1.st, &r1.geo);
            const double g0 = umb_disk_redshift(&d0, a.r_hit, &p0, !a.outgoing_at_hit, NULL);
            const double g1 = umb_disk_redshift(&d1, b.r_hit, &p1, !b.outgoing_at_hit, NULL);
            CHECK(fabs(g1 - g0) < 1e-6 * g0);
            /* the gas-frame energy over the ray's own camera energy is 1/g in both */
            CHECK(fabs((p1.e_obs / g1) / p1.e_obs - (p0.e_obs / g0) / p0.e_obs) < 1e-6 / g0);
        }
    CHECK(hits > 20);
    umb_scene_free(&s0);
    umb_scene_free(&s1);
}

int main(void)
{
    test_dispatch_is_the_variants_tracer();
    test_energy_normalisation_joins_at_zero_spin();
    if (check_failures)
        fprintf(stderr, "%d check(s) failed\n", check_failures);
    return check_failures != 0;
}
