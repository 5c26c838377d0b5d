/*
 * test_camera_view.c - the camera's azimuth and view direction (camera.h, docs/camera.md).
 *
 * yaw / pitch: a turned camera's pixel is the unturned camera's ray through the same world
 * direction (found by projecting that direction on the unturned screen, an independent
 * inverse), to rounding, in its constants and in where both tracers take it.
 * azimuth: a camera at azimuth phi_o gives the azimuth-0 ray turned about z: its constants are
 * the same, its disk hit lies phi_o further round, and, at spin 0 and with spin, the picture of
 * an axisymmetric scene is the same to float rounding (turbulence moves with the disk).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "physics/constants.h"
#include "physics/spacetime.h"
#include "render/camera.h"
#include "render/render.h"
#include "scene/scene.h"

static int scene(const char *text, umb_scene *s)
{
    char err[1024];
    if (umb_scene_load_string(text, "t.yaml", NULL, 0, s, err, sizeof err)) {
        fprintf(stderr, "scene refused: %s\n", err);
        check_failures++;
        return -1;
    }
    return 0;
}

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static umb_trace_opts opts(void)
{
    umb_trace_opts o = {.method = UMB_INTEGRATOR_ANALYTIC, .tolerance = 1e-12, .step = 0.01,
                        .max_steps = 100000, .disk = 1, .r_in = 6.0, .r_out = 30.0,
                        .need_escape = 1, .need_time = 0};
    return o;
}

static void same_trace(const umb_camera_ray *a, const umb_camera_ray *b, umb_integrator m,
                       double phi_shift, const char *what)
{
    umb_trace_opts o = opts();
    o.method = m;
    umb_trace_result ra, rb;
    umb_spacetime_trace(&a->geo, &o, &ra);
    umb_spacetime_trace(&b->geo, &o, &rb);
    CHECK(ra.hit == rb.hit);
    if (ra.hit != rb.hit) {
        fprintf(stderr, "  (%s)\n", what);
        return;
    }
    if (ra.hit == UMB_HIT_DISK) {
        CHECK_NEAR(ra.r_hit, rb.r_hit, 1e-8 * ra.r_hit);
        CHECK_NEAR(remainder(rb.hit_azimuth - ra.hit_azimuth - phi_shift, 2 * UMB_PI), 0.0, 1e-8);
    } else if (ra.hit == UMB_HIT_SKY) {
        const double c = cos(phi_shift), s = sin(phi_shift);
        const double rot[3] = {c * ra.dir[0] - s * ra.dir[1], s * ra.dir[0] + c * ra.dir[1],
                               ra.dir[2]};
        for (int i = 0; i < 3; i++)
            CHECK_NEAR(rb.dir[i], rot[i], 1e-8);
    }
}

/* Constants of two rays of the same photon: Schwarzschild b and plane, Kerr E, L_z, Q. */
static void same_constants(const umb_camera_ray *a, const umb_camera_ray *b, double tol)
{
    CHECK(a->geo.kind == b->geo.kind);
    CHECK_NEAR(a->geo.lambda, b->geo.lambda, tol);
    CHECK_NEAR(a->alpha, b->alpha, tol);
    CHECK_NEAR(a->beta, b->beta, tol);
    if (a->geo.kind == UMB_SPACETIME_SCHWARZSCHILD) {
        CHECK_NEAR(a->geo.schw.b, b->geo.schw.b, tol);
        CHECK_NEAR(a->geo.schw.w0, b->geo.schw.w0, tol);
    } else {
        CHECK_NEAR(a->geo.kerr.e, b->geo.kerr.e, tol);
        CHECK_NEAR(a->geo.kerr.lz, b->geo.kerr.lz, tol);
        CHECK_NEAR(a->geo.kerr.q, b->geo.kerr.q, tol);
    }
}

static void test_yaw_pitch(double spin)
{
    char text[512];
    const char *fmt = "spacetime: {spin: %g}\ncamera: {distance: 30, fov: 50, inclination: 70, "
                      "azimuth: 25, yaw: %g, pitch: %g, roll: %g}\nimage: {width: 64, height: 36}\n";
    umb_scene s0, s1;
    snprintf(text, sizeof text, fmt, spin, 0.0, 0.0, 0.0);
    if (scene(text, &s0))
        return;
    snprintf(text, sizeof text, fmt, spin, 12.0, -7.0, 20.0);
    if (scene(text, &s1)) {
        umb_scene_free(&s0);
        return;
    }
    umb_camera c0, c1;
    umb_camera_init(&c0, &s0);
    umb_camera_init(&c1, &s1);
    int compared = 0;
    for (int py = 1; py < 36; py += 5)
        for (int px = 1; px < 64; px += 7) {
            /* the turned camera's pixel direction, in the world */
            const double sx = (2.0 * (px + 0.5) / 64 - 1.0) * c1.half_w;
            const double sy = (1.0 - 2.0 * (py + 0.5) / 36) * c1.half_h;
            double n[3];
            for (int i = 0; i < 3; i++)
                n[i] = c1.fwd[i] + sx * c1.right[i] + sy * c1.up[i];
            /* where the unturned camera sees that direction */
            const double f = dot(n, c0.fwd);
            if (!(f > 0.0))
                continue;
            const double qx = dot(n, c0.right) / f / c0.half_w, qy = dot(n, c0.up) / f / c0.half_h;
            const double px0 = 0.5 * (qx + 1.0) * 64, py0 = 0.5 * (1.0 - qy) * 36;
            umb_camera_ray r0, r1;
            umb_camera_generate(&c1, px + 0.5, py + 0.5, &r1);
            umb_camera_generate(&c0, px0, py0, &r0);
            same_constants(&r0, &r1, 1e-11);
            same_trace(&r0, &r1, UMB_INTEGRATOR_ANALYTIC, 0.0, "yaw analytic");
            same_trace(&r0, &r1, UMB_INTEGRATOR_DOPRI5, 0.0, "yaw dopri5");
            compared++;
        }
    CHECK(compared > 40);
    umb_scene_free(&s0);
    umb_scene_free(&s1);
}

/* The azimuth-phi camera's ray is the azimuth-0 ray turned about z: same constants, and both
 * tracers put its disk hit phi further round (the Kerr closed form measures phi from the start
 * and adds the camera's azimuth). */
static void test_azimuth_rays(double spin, int distant)
{
    char text[512];
    const char *fmt = "spacetime: {spin: %g}\ncamera: {model: %s, distance: 30, fov: 50, "
                      "screen: 40, inclination: 70, azimuth: %g}\nimage: {width: 64, height: 36}\n";
    umb_scene s0, s1;
    const double phi = 77.0;
    snprintf(text, sizeof text, fmt, spin, distant ? "distant" : "pinhole", 0.0);
    if (scene(text, &s0))
        return;
    snprintf(text, sizeof text, fmt, spin, distant ? "distant" : "pinhole", phi);
    if (scene(text, &s1)) {
        umb_scene_free(&s0);
        return;
    }
    umb_camera c0, c1;
    umb_camera_init(&c0, &s0);
    umb_camera_init(&c1, &s1);
    for (int py = 2; py < 36; py += 6)
        for (int px = 3; px < 64; px += 9) {
            umb_camera_ray r0, r1;
            umb_camera_generate(&c0, px + 0.5, py + 0.5, &r0);
            umb_camera_generate(&c1, px + 0.5, py + 0.5, &r1);
            same_constants(&r0, &r1, 1e-11);
            same_trace(&r0, &r1, UMB_INTEGRATOR_ANALYTIC, phi * UMB_PI / 180, "azimuth analytic");
            same_trace(&r0, &r1, UMB_INTEGRATOR_DOPRI5, phi * UMB_PI / 180, "azimuth dopri5");
        }
    umb_scene_free(&s0);
    umb_scene_free(&s1);
}

/* Whole pictures: every channel but the turbulent beauty agrees to float rounding. */
static void test_azimuth_picture(double spin, int turbulence)
{
    char text[512];
    const char *fmt = "spacetime: {spin: %g}\ncamera: {distance: 40, fov: 40, inclination: 75, "
                      "azimuth: %g}\nimage: {width: 32, height: 18}\ndisk: {outer: 20, "
                      "turbulence: %s}\nintegrator: {method: analytic}\noutput: {aovs: all}\n";
    umb_scene s0, s1;
    snprintf(text, sizeof text, fmt, spin, 0.0, turbulence ? "true" : "false");
    if (scene(text, &s0))
        return;
    snprintf(text, sizeof text, fmt, spin, 140.0, turbulence ? "true" : "false");
    if (scene(text, &s1)) {
        umb_scene_free(&s0);
        return;
    }
    umb_image a, b;
    char err[1024];
    CHECK(umb_render(&s0, 1, &a, NULL, NULL, err, sizeof err) == 0);
    CHECK(umb_render(&s1, 1, &b, NULL, NULL, err, sizeof err) == 0);
    const size_t n = (size_t)a.width * a.height;
    long off_geom = 0, off_beauty = 0;
    for (int ch = 0; ch < UMB_CH_COUNT; ch++)
        for (size_t i = 0; a.aov[ch] && i < n; i++)
            off_geom += !(fabsf(a.aov[ch][i] - b.aov[ch][i]) <=
                          1e-5f * fmaxf(1.0f, fabsf(a.aov[ch][i])));
    for (int k = 0; k < 4; k++)
        for (size_t i = 0; i < n; i++)
            off_beauty += !(fabsf(a.rgba[k][i] - b.rgba[k][i]) <= 1e-5f * fabsf(a.rgba[k][i]) +
                                                                    1e-30f);
    CHECK(off_geom == 0);
    if (turbulence)
        CHECK(off_beauty > (long)n / 10); /* the texture turned with the camera's orbit */
    else
        CHECK(off_beauty == 0);
    if (off_geom || (!turbulence && off_beauty))
        fprintf(stderr, "  spin %g turbulence %d: %ld channel values, %ld beauty values differ\n",
                spin, turbulence, off_geom, off_beauty);
    umb_image_free(&a);
    umb_image_free(&b);
    umb_scene_free(&s0);
    umb_scene_free(&s1);
}

/* Azimuth 0 and yaw = pitch = 0 keep the frame every earlier render used, bit for bit (zeros
 * positive: a -0 would flip atan2 on the seam), so existing scenes render as before. */
static void test_default_frame_exact(void)
{
    const double incl[] = {0.0, 37.0, 90.0, 151.0, 180.0};
    for (int k = 0; k < 5; k++) {
        char text[256];
        snprintf(text, sizeof text, "camera: {inclination: %g, roll: 15}\n", incl[k]);
        umb_scene s;
        if (scene(text, &s))
            continue;
        umb_camera c;
        umb_camera_init(&c, &s);
        const double th = incl[k] * UMB_PI / 180.0, st = sin(th), ct = cos(th);
        const double er[3] = {st, 0.0, ct}, eth[3] = {ct, 0.0, -st}, eph[3] = {0.0, 1.0, 0.0};
        const double roll = 15.0 * UMB_PI / 180.0, cr = cos(roll), sr = sin(roll);
        for (int i = 0; i < 3; i++) {
            CHECK(memcmp(&c.er[i], &er[i], sizeof(double)) == 0);
            CHECK(memcmp(&c.eth[i], &eth[i], sizeof(double)) == 0);
            CHECK(memcmp(&c.eph[i], &eph[i], sizeof(double)) == 0);
            const double fwd = -er[i], right = cr * eph[i] + sr * -eth[i];
            const double up = -sr * eph[i] + cr * -eth[i];
            CHECK(memcmp(&c.fwd[i], &fwd, sizeof(double)) == 0);
            CHECK(memcmp(&c.right[i], &right, sizeof(double)) == 0);
            CHECK(memcmp(&c.up[i], &up, sizeof(double)) == 0);
        }
        umb_scene_free(&s);
    }
}

int main(void)
{
    test_default_frame_exact();
    test_yaw_pitch(0.0);
    test_yaw_pitch(0.9);
    test_azimuth_rays(0.0, 0);
    test_azimuth_rays(0.9, 0);
    test_azimuth_rays(0.9, 1);
    test_azimuth_rays(0.0, 1);
    test_azimuth_picture(0.0, 0);
    test_azimuth_picture(0.9, 0);
    test_azimuth_picture(0.0, 1);
    CHECK_DONE();
}
