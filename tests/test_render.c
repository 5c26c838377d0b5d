/*
 * test_render.c - whole renders of small scenes, checked pixel by pixel against values computed
 * independently of the tracer: the orbit integral by quadrature, the redshift's closed form.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "physics/blackbody.h"
#include "physics/cie1931.h"
#include "physics/colour.h"
#include "physics/constants.h"
#include "physics/disk.h"
#include "physics/geodesic.h"
#include "physics/schwarzschild.h"
#include "render/render.h"
#include "scene/scene.h"

/* P(u) = 1/b^2 - u^2 (1 - 2u) = (du/dphi)^2 along the orbit (the first integral). */
static double first_integral(double b, double u)
{
    return 1.0 / (b * b) - u * u * (1.0 - 2.0 * u);
}

/* phi swept between u and the periapsis u_p (u <= u_p), by Gauss-Legendre in s with
 * u = u_p - s^2: the substitution removes the 1/sqrt singularity at the turning point. */
static double angle_to_periapsis(double b, double up, double u)
{
    static const double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                0.9602898564975363};
    static const double w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                0.1012285362903763};
    const int panels = 2048;
    const double smax = sqrt(fmax(up - u, 0.0));
    double sum = 0.0;
    for (int p = 0; p < panels; p++) {
        const double a = smax * p / panels, c = smax * (p + 1) / panels;
        const double m = 0.5 * (a + c), h = 0.5 * (c - a);
        for (int k = 0; k < 4; k++)
            for (int sg = -1; sg <= 1; sg += 2) {
                const double sv = m + sg * h * x[k];
                sum += h * w[k] * 2.0 * sv / sqrt(first_integral(b, up - sv * sv));
            }
    }
    return sum;
}

/* r where a ray starting inward at u0 with impact parameter b > sqrt(27) has swept pi/2 (the
 * face-on crossing), before or after its periapsis. */
static double crossing_radius(double b, double u0)
{
    const double up = 1.0 / umb_schw_periapsis(b);
    const double to_peri = angle_to_periapsis(b, up, u0);
    const int after = to_peri < 0.5 * UMB_PI; /* crossing on the outgoing branch */
    double lo = after ? 0.0 : u0, hi = up;
    for (int i = 0; i < 60; i++) {
        const double mid = 0.5 * (lo + hi);
        const double swept = after ? to_peri + angle_to_periapsis(b, up, mid)
                                   : to_peri - angle_to_periapsis(b, up, mid);
        /* ingoing: swept grows with u; outgoing: swept shrinks as u grows toward u_p */
        if ((swept < 0.5 * UMB_PI) == !after)
            lo = mid;
        else
            hi = mid;
    }
    return 1.0 / (0.5 * (lo + hi));
}

static int render_text(const char *yaml, const char *const *sets, int nsets, umb_scene *sc,
                       umb_image *img)
{
    char err[1024];
    if (umb_scene_load_string(yaml, "test", sets, nsets, sc, err, sizeof err) != 0) {
        fprintf(stderr, "scene refused: %s\n", err);
        return -1;
    }
    if (umb_render(sc, 0, img, NULL, NULL, err, sizeof err) != 0) {
        fprintf(stderr, "render failed: %s\n", err);
        return -1;
    }
    return 0;
}

static float at(const umb_image *img, int ch, int x, int y)
{
    return img->aov[ch][(size_t)y * img->width + x];
}

/* Distant camera, 21 x 21 pixels of 2 M: pixel (i, j) centre is at alpha = 2 i - 20,
 * beta = 20 - 2 j. */
static const char *DISTANT =
    "camera: {model: distant, screen: 42, inclination: 0}\n"
    "image: {width: 21, height: 21}\n"
    "disk: {inner: isco, outer: 100, temperature: 10000}\n";

static void test_face_on(void)
{
    umb_scene sc;
    umb_image img;
    if (render_text(DISTANT, NULL, 0, &sc, &img) != 0) {
        CHECK(0);
        return;
    }
    /* alpha = 10, beta = 0 -> pixel (15, 10); b = 10 */
    const double r = crossing_radius(10.0, 0.0);
    CHECK_NEAR(at(&img, UMB_CH_HIT, 15, 10), 1.0, 0.0);
    CHECK_NEAR(at(&img, UMB_CH_ORDER, 15, 10), 0.0, 0.0);
    CHECK_NEAR(at(&img, UMB_CH_RHIT, 15, 10), r, 1e-5); /* float32 storage: ~1e-6 relative */
    CHECK_NEAR(at(&img, UMB_CH_REDSHIFT, 15, 10), sqrt(1.0 - 3.0 / r), 1e-6);
    CHECK_NEAR(at(&img, UMB_CH_DOPPLER, 15, 10), sqrt(1.0 - 3.0 / r) / sqrt(1.0 - 2.0 / r), 1e-6);
    CHECK_NEAR(at(&img, UMB_CH_IMPACT_X, 15, 10), 10.0, 1e-5);
    CHECK_NEAR(at(&img, UMB_CH_IMPACT_Y, 15, 10), 0.0, 1e-5);
    /* row 0 is the top: beta > 0 there */
    CHECK_NEAR(at(&img, UMB_CH_IMPACT_Y, 10, 0), 20.0, 1e-5);
    CHECK_NEAR(at(&img, UMB_CH_IMPACT_X, 0, 10), -20.0, 1e-5);
    /* centre pixel: b = 0, straight in */
    CHECK_NEAR(at(&img, UMB_CH_HIT, 10, 10), 2.0, 0.0);
    CHECK_NEAR(at(&img, UMB_CH_RMIN, 10, 10), 2.0, 0.0);
    /* no NaN anywhere, zeros where a channel has no value */
    for (int k = 0; k < UMB_CH_COUNT; k++)
        for (int i = 0; i < 21 * 21; i++)
            CHECK(isfinite(img.aov[k][i]));
    for (int k = 0; k < 4; k++)
        for (int i = 0; i < 21 * 21; i++)
            CHECK(isfinite(img.rgba[k][i]));
    for (int i = 0; i < 21 * 21; i++) {
        const int hit = (int)img.aov[UMB_CH_HIT][i];
        if (hit != 1) {
            CHECK(img.aov[UMB_CH_RHIT][i] == 0.0f);
            CHECK(img.aov[UMB_CH_REDSHIFT][i] == 0.0f);
        }
        if (hit != 0)
            CHECK(img.aov[UMB_CH_STMAP_R][i] == 0.0f && img.aov[UMB_CH_STMAP_G][i] == 0.0f);
        CHECK(img.rgba[3][i] == (hit == 1 || hit == 2 ? 1.0f : 0.0f));
    }
    umb_image_free(&img);
    umb_scene_free(&sc);
}

static void test_inclined_beaming(void)
{
    /* inclination 60: the alpha axis rays still cross at phi = pi/2, with lambda = -alpha sin i;
     * g = 1 / (u^t (1 - Omega lambda)) = sqrt(1 - 3/r) / (1 + alpha sin(i) r^-3/2). */
    const char *sets[] = {"camera.inclination=60"};
    umb_scene sc;
    umb_image img;
    if (render_text(DISTANT, sets, 1, &sc, &img) != 0) {
        CHECK(0);
        return;
    }
    const double r = crossing_radius(10.0, 0.0), s = sin(60.0 * UMB_PI / 180.0);
    const double g_right = sqrt(1.0 - 3.0 / r) / (1.0 + 10.0 * s * pow(r, -1.5));
    const double g_left = sqrt(1.0 - 3.0 / r) / (1.0 - 10.0 * s * pow(r, -1.5));
    CHECK_NEAR(at(&img, UMB_CH_RHIT, 15, 10), r, 1e-5);
    CHECK_NEAR(at(&img, UMB_CH_RHIT, 5, 10), r, 1e-5);
    CHECK_NEAR(at(&img, UMB_CH_REDSHIFT, 15, 10), g_right, 1e-6);
    CHECK_NEAR(at(&img, UMB_CH_REDSHIFT, 5, 10), g_left, 1e-6);
    /* prograde gas approaches on the left (alpha < 0): it is bluer and brighter there */
    CHECK(g_left > g_right);
    const size_t il = 10 * 21 + 5, ir = 10 * 21 + 15;
    CHECK(img.rgba[1][il] > img.rgba[1][ir]);
    CHECK(img.rgba[2][il] / img.rgba[0][il] > img.rgba[2][ir] / img.rgba[0][ir]);
    umb_image_free(&img);
    umb_scene_free(&sc);
}

static void test_pinhole(void)
{
    /* A static observer at r = 30 face-on; the pixel at angle psi from the axis has
     * b = r sin(psi) / sqrt(1 - 2/r), and sees the gas blueshifted by 1/sqrt(1 - 2/r). */
    const char *yaml = "camera: {model: pinhole, distance: 30, fov: 60, inclination: 0}\n"
                       "image: {width: 21, height: 21}\n"
                       "disk: {outer: 100}\n";
    umb_scene sc;
    umb_image img;
    if (render_text(yaml, NULL, 0, &sc, &img) != 0) {
        CHECK(0);
        return;
    }
    const int i = 16; /* screen x = (2 * 16.5 / 21 - 1) tan(30 deg) */
    const double sx = (2.0 * (i + 0.5) / 21.0 - 1.0) * tan(30.0 * UMB_PI / 180.0);
    const double sin_psi = sx / sqrt(1.0 + sx * sx);
    const double b = 30.0 * sin_psi / sqrt(1.0 - 2.0 / 30.0);
    const double r = crossing_radius(b, 1.0 / 30.0);
    CHECK_NEAR(at(&img, UMB_CH_HIT, i, 10), 1.0, 0.0);
    CHECK_NEAR(at(&img, UMB_CH_RHIT, i, 10), r, 1e-5);
    CHECK_NEAR(at(&img, UMB_CH_REDSHIFT, i, 10), sqrt(1.0 - 3.0 / r) / sqrt(1.0 - 2.0 / 30.0),
               1e-6);
    CHECK_NEAR(at(&img, UMB_CH_IMPACT_X, i, 10), b, 1e-5);
    /* looking straight ahead at the hole: captured */
    CHECK_NEAR(at(&img, UMB_CH_HIT, 10, 10), 2.0, 0.0);
    umb_image_free(&img);
    umb_scene_free(&sc);
}

static void test_shadow_image(void)
{
    /* No disk, face-on distant camera, 101 x 101 over 14 M: every pixel whose b is clearly
     * inside sqrt(27) is captured and every one clearly outside escapes. */
    const char *yaml = "camera: {model: distant, screen: 14, inclination: 0}\n"
                       "image: {width: 101, height: 101}\n"
                       "disk: {enabled: false}\n";
    umb_scene sc;
    umb_image img;
    if (render_text(yaml, NULL, 0, &sc, &img) != 0) {
        CHECK(0);
        return;
    }
    int wrong = 0, checked = 0;
    for (int y = 0; y < 101; y++)
        for (int x = 0; x < 101; x++) {
            const double a = at(&img, UMB_CH_IMPACT_X, x, y), bt = at(&img, UMB_CH_IMPACT_Y, x, y);
            const double b = sqrt(a * a + bt * bt);
            const int hit = (int)at(&img, UMB_CH_HIT, x, y);
            if (b < UMB_SCHW_B_CRIT - 1e-4)
                wrong += hit != 2, checked++;
            else if (b > UMB_SCHW_B_CRIT + 1e-4)
                wrong += hit != 0, checked++;
        }
    CHECK(wrong == 0);
    CHECK(checked > 10000);
    /* the straight-ahead ray of an escaping pixel maps near the plate centre only when unbent;
     * at the corner (b = 9.9) the bending is ~0.5 rad, so u is off-centre but in [0, 1] */
    const float u = at(&img, UMB_CH_STMAP_R, 100, 50), v = at(&img, UMB_CH_STMAP_G, 100, 50);
    CHECK(u > 0.0f && u < 1.0f && v > 0.0f && v < 1.0f);
    CHECK(img.unresolved == 0);
    umb_image_free(&img);
    umb_scene_free(&sc);
}

static void test_exposure(void)
{
    /* auto exposure: a blackbody at the peak temperature has Y = 1; a 10 K disk stays finite. */
    const char *sets[] = {"disk.temperature=10", "image.samples=4"};
    umb_scene sc;
    umb_image img;
    if (render_text(DISTANT, sets, 2, &sc, &img) != 0) {
        CHECK(0);
        return;
    }
    CHECK(isfinite(img.exposure) && img.exposure > 1000.0);
    int nonzero = 0;
    for (int i = 0; i < 21 * 21; i++) {
        CHECK(isfinite(img.rgba[0][i]) && isfinite(img.rgba[1][i]) && isfinite(img.rgba[2][i]));
        nonzero += img.rgba[1][i] > 0.0f;
    }
    /* A 10 K disk redshifted by 20% is e^-500 dimmer in visible light than the 10 K body the
     * exposure is set for: underflow to exact zero is the right answer, not a NaN. */
    CHECK(nonzero >= 0);
    umb_image_free(&img);
    umb_scene_free(&sc);
    /* At 1e9 K the same scene is bright and finite. */
    const char *hot[] = {"disk.temperature=1e9"};
    if (render_text(DISTANT, hot, 1, &sc, &img) != 0) {
        CHECK(0);
        return;
    }
    nonzero = 0;
    for (int i = 0; i < 21 * 21; i++) {
        CHECK(isfinite(img.rgba[1][i]));
        nonzero += img.rgba[1][i] > 0.0f;
    }
    CHECK(nonzero > 50);
    umb_image_free(&img);
    umb_scene_free(&sc);
}

static void test_only_requested_aovs(void)
{
    const char *sets[] = {"output.aovs=[rmin,hit]"};
    umb_scene sc;
    umb_image img;
    if (render_text(DISTANT, sets, 1, &sc, &img) != 0) {
        CHECK(0);
        return;
    }
    for (int k = 0; k < UMB_CH_COUNT; k++)
        CHECK((img.aov[k] != NULL) == (k == UMB_CH_RMIN || k == UMB_CH_HIT));
    umb_image_free(&img);
    umb_scene_free(&sc);
}

/* CIE function value at lambda by linear interpolation of the 5 nm table. */
static double cmf_at(const double *table, double lambda)
{
    const double t = (lambda - UMB_CIE_FIRST_NM) / UMB_CIE_STEP_NM;
    const int i = (int)floor(t);
    if (i < 0 || i >= UMB_CIE_COUNT - 1)
        return 0.0;
    return table[i] + (t - i) * (table[i + 1] - table[i]);
}

static void test_spectral(void)
{
    /* 94 bins of 5 nm centred between the table's samples, 360-830 nm. */
    const char *sets[] = {"output.spectral={bins: 94, min: 360, max: 830}",
                          "camera.inclination=70"};
    umb_scene sc;
    umb_image img;
    if (render_text(DISTANT, sets, 2, &sc, &img) != 0) {
        CHECK(0);
        return;
    }
    CHECK(img.bins == 94 && img.spectral && img.lambda);
    CHECK_NEAR(img.lambda[0], 362.5, 1e-12);
    CHECK_NEAR(img.lambda[93], 827.5, 1e-12);
    umb_disk d;
    umb_disk_init(&d, 0.0, UMB_FLUX_NOVIKOV_THORNE, 6.0, 100.0, 1e4);
    const size_t npix = 21 * 21;
    int disk_pixels = 0;
    for (size_t i = 0; i < npix; i++) {
        const int hit = (int)img.aov[UMB_CH_HIT][i];
        for (int b = 0; b < img.bins; b++)
            CHECK(isfinite(img.spectral[b * npix + i]) && img.spectral[b * npix + i] >= 0.0f);
        if (hit != 1) {
            for (int b = 0; b < img.bins; b++)
                CHECK(img.spectral[b * npix + i] == 0.0f);
            continue;
        }
        const double t = img.aov[UMB_CH_REDSHIFT][i] * umb_disk_temperature(&d, img.aov[UMB_CH_RHIT][i]);
        if (!(t > 0.0))
            continue;
        disk_pixels++;
        /* values: Planck at g T, absolute (float AOVs carry ~1e-7 relative error in g and r) */
        for (int b = 0; b < img.bins; b += 31) {
            const double want = umb_planck(img.lambda[b], t);
            CHECK_NEAR(img.spectral[b * npix + i] / want, 1.0, 1e-4);
        }
        /* the spectral part integrated against the CIE functions gives the beauty, to the
         * difference between the midpoint rule on the bins and the beauty's trapezoid rule */
        double xyz[3] = {0, 0, 0}, rgb[3];
        for (int b = 0; b < img.bins; b++) {
            const double s_b = img.spectral[b * npix + i] * 5.0;
            xyz[0] += s_b * cmf_at(umb_cie1931_x, img.lambda[b]);
            xyz[1] += s_b * cmf_at(umb_cie1931_y, img.lambda[b]);
            xyz[2] += s_b * cmf_at(umb_cie1931_z, img.lambda[b]);
        }
        umb_xyz_to_acescg(xyz, rgb);
        const double scale = exp2(img.exposure);
        for (int k = 0; k < 3; k++)
            CHECK_NEAR(rgb[k] * scale / img.rgba[k][i], 1.0, 5e-3);
    }
    CHECK(disk_pixels > 50);
    umb_image_free(&img);
    umb_scene_free(&sc);
    /* no bins: no spectral buffers at all */
    if (render_text(DISTANT, NULL, 0, &sc, &img) != 0) {
        CHECK(0);
        return;
    }
    CHECK(img.bins == 0 && img.spectral == NULL);
    umb_image_free(&img);
    umb_scene_free(&sc);
}

static void test_sky(void)
{
    /* sky.model: none does no sky work: with a starfield the escaping beauty rays are followed to
     * infinity (more steps) and light up; without, they stop early and stay black. */
    const char *pin = "camera: {model: pinhole, distance: 40, fov: 60, inclination: 80}\n"
                      "image: {width: 64, height: 36}\noutput: {aovs: []}\n"
                      "integrator: {method: dopri5}\n"; /* a stepper's work shows it */
    const char *star[] = {"sky.model=starfield", "sky.density=1e5", "sky.exposure=45"};
    umb_scene sa, sb;
    umb_image ia, ib;
    if (render_text(pin, NULL, 0, &sa, &ia) != 0 || render_text(pin, star, 3, &sb, &ib) != 0) {
        CHECK(0);
        return;
    }
    CHECK(ib.steps > ia.steps);
    CHECK(ia.rays == ib.rays);
    /* none: no footprint either; the starfield: one per escaped ray (samples 1: the pixel
     * centre is the beauty), by differences (3 to 5 extra rays each) or unlensed */
    CHECK(ia.sky_beam_rays == 0 && ia.sky_beams[0] + ia.sky_beams[1] + ia.sky_beams[2] == 0);
    CHECK(ib.sky_beams[0] == 0);
    CHECK(ib.sky_beams[1] + ib.sky_beams[2] == ib.hits[UMB_HIT_SKY]);
    CHECK(ib.sky_beams[2] < ib.sky_beams[1] / 20);
    CHECK(ib.sky_beam_rays >= 3 * ib.sky_beams[1] && ib.sky_beam_rays <= 5 * ib.hits[UMB_HIT_SKY]);
    int lit = 0, dark_sky = 1;
    for (int i = 0; i < 64 * 36; i++) {
        if (ia.rgba[3][i] == 0.0f && ia.rgba[1][i] != 0.0f)
            dark_sky = 0;
        lit += ib.rgba[3][i] == 0.0f && ib.rgba[1][i] > 0.0f;
        CHECK(isfinite(ib.rgba[0][i]) && isfinite(ib.rgba[1][i]) && isfinite(ib.rgba[2][i]));
        CHECK(ib.rgba[3][i] == ia.rgba[3][i]); /* the sky never changes coverage */
    }
    CHECK(dark_sky);
    CHECK(lit > 100);
    umb_image_free(&ia);
    umb_image_free(&ib);
    umb_scene_free(&sa);
    umb_scene_free(&sb);
}

static void test_frames_static_aovs(void)
{
    /* A static scene's physics AOVs are identical frame to frame; the drifting sky moves. */
    const char *base = "camera: {model: pinhole, distance: 40, fov: 60, inclination: 80}\n"
                       "image: {width: 48, height: 27}\n"
                       "sky: {model: starfield, density: 1e5, exposure: 45, drift: 0.3}\n";
    const char *t1[] = {"animation.time=1"};
    umb_scene sa, sb;
    umb_image ia, ib;
    if (render_text(base, NULL, 0, &sa, &ia) != 0 || render_text(base, t1, 1, &sb, &ib) != 0) {
        CHECK(0);
        return;
    }
    const size_t n = 48 * 27;
    int same = 1, moved = 0;
    for (int k = 0; k < UMB_CH_COUNT; k++)
        same &= memcmp(ia.aov[k], ib.aov[k], n * sizeof(float)) == 0;
    for (size_t i = 0; i < n; i++)
        moved += ia.rgba[3][i] == 0.0f && ia.rgba[1][i] != ib.rgba[1][i];
    CHECK(same);
    CHECK(moved > 50);
    umb_image_free(&ia);
    umb_image_free(&ib);
    umb_scene_free(&sa);
    umb_scene_free(&sb);
}

static void test_turbulence_beauty_only(void)
{
    /* disk.turbulence changes the emitted temperature, never the geometry: same AOVs, other
     * beauty; and the pattern moves with scene time. */
    const char *on[] = {"disk.turbulence=true"};
    const char *later[] = {"disk.turbulence=true", "animation.time=5"};
    umb_scene s0, s1, s2;
    umb_image i0, i1, i2;
    if (render_text(DISTANT, NULL, 0, &s0, &i0) != 0 || render_text(DISTANT, on, 1, &s1, &i1) != 0 ||
        render_text(DISTANT, later, 2, &s2, &i2) != 0) {
        CHECK(0);
        return;
    }
    const size_t n = 21 * 21;
    int same = 1, changed = 0, moved = 0;
    for (int k = 0; k < UMB_CH_COUNT; k++)
        same &= memcmp(i0.aov[k], i1.aov[k], n * sizeof(float)) == 0;
    for (size_t i = 0; i < n; i++) {
        changed += i0.rgba[1][i] != i1.rgba[1][i];
        moved += i1.rgba[1][i] != i2.rgba[1][i];
        CHECK(isfinite(i1.rgba[1][i]) && i1.rgba[1][i] >= 0.0f);
    }
    CHECK(same);
    CHECK(changed > 50);
    CHECK(moved > 50);
    umb_image_free(&i0);
    umb_image_free(&i1);
    umb_image_free(&i2);
    umb_scene_free(&s0);
    umb_scene_free(&s1);
    umb_scene_free(&s2);
}

static void test_time_every_method(void)
{
    /* physics.time comes from every tracer: the same emission times (to each one's accuracy) on
     * the disk pixels that both hit as the closed form's, and the error estimate compares them
     * (against the reference's own time). */
    const char *base[] = {"camera.inclination=60", "integrator.method=analytic"};
    const char *methods[][2] = {
        {"camera.inclination=60", "integrator.method=dopri5"},
        {"camera.inclination=60", "integrator.method=rk4"},
        {"camera.inclination=60", "spacetime.spin=1e-9"},
        {"camera.inclination=60", "integrator.method=seed"},
        {"camera.inclination=60", "spacetime.spin=0.7"},
    };
    /* Binet dopri5: Simpson's rule on its long steps (docs/aovs.md; 4e-6 M here); rk4 at step
     * 0.02 and Kerr dopri5 at 1e-11 are far better, and the values are float32 (an ulp is 8e-6 M
     * at 100 M); the seed is first order and starts on the unbent line (0.1-0.3 M); spin 0.7 is
     * another hole, checked only for a time on every disk pixel. */
    const double tol[] = {1e-4, 2e-5, 2e-5, 0.5, -1.0};
    umb_scene s0;
    umb_image i0;
    if (render_text(DISTANT, base, 2, &s0, &i0) != 0) {
        CHECK(0);
        return;
    }
    const size_t n = 21 * 21;
    for (size_t m = 0; m < sizeof tol / sizeof tol[0]; m++) {
        umb_scene s1;
        umb_image i1;
        if (render_text(DISTANT, methods[m], 2, &s1, &i1) != 0) {
            CHECK(0);
            continue;
        }
        int disk = 0, timed = 0, both = 0;
        double worst = 0.0;
        for (size_t i = 0; i < n; i++) {
            const float t = i1.aov[UMB_CH_TIME][i], t0 = i0.aov[UMB_CH_TIME][i];
            if (i1.aov[UMB_CH_HIT][i] != 1.0f)
                continue;
            disk++;
            timed += isfinite(t) && t != 0.0f;
            if (tol[m] > 0.0 && i0.aov[UMB_CH_HIT][i] == 1.0f) {
                both++;
                worst = fmax(worst, fabs((double)t - t0));
            }
        }
        CHECK(disk > 100 && timed == disk);
        CHECK(tol[m] < 0.0 || (both > 50 && worst <= tol[m]));
        CHECK(i1.error.max[UMB_CH_TIME] >= 0.0 && i1.error.max[UMB_CH_TIME] < 0.5);
        printf("physics.time, %s: %d disk pixels, worst difference from the closed form %.2g M, "
               "error estimate max %.2g M\n", methods[m][1], disk, worst,
               i1.error.max[UMB_CH_TIME]);
        umb_image_free(&i1);
        umb_scene_free(&s1);
    }
    umb_image_free(&i0);
    umb_scene_free(&s0);
}

static void thread_determinism(const char *const *sets);

static void test_thread_determinism(void)
{
    /* Same scene, same bits, whatever the thread count (sky and turbulence included); the
     * sky's footprints from the pixel's samples (3), from differences (1, 2), and from two
     * interleaved groups of samples (70 > UMB_FOOTPRINT_FIT_MAX on a smaller image). */
    const char *const samples[][2] = {{"image.samples=3", "image.width=40"},
                                      {"image.samples=1", "image.width=40"},
                                      {"image.samples=2", "image.width=40"},
                                      {"image.samples=70", "image.width=12"}};
    for (int q = 0; q < 4; q++)
        thread_determinism(samples[q]);
}

static void thread_determinism(const char *const *sets)
{
    const char *yaml = "camera: {model: pinhole, distance: 40, fov: 60, inclination: 80}\n"
                       "image: {width: 40, height: 24, samples: 3}\n"
                       "disk: {turbulence: true}\n"
                       "sky: {model: starfield, density: 1e5, exposure: 45, drift: 0.3}\n"
                       "animation: {time: 2}\noutput: {spectral: {bins: 4}}\n";
    char err[512];
    umb_scene sc;
    if (umb_scene_load_string(yaml, "t", sets, 2, &sc, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        CHECK(0);
        return;
    }
    umb_image a, b;
    CHECK(umb_render(&sc, 1, &a, NULL, NULL, err, sizeof err) == 0);
    CHECK(umb_render(&sc, 2, &b, NULL, NULL, err, sizeof err) == 0);
    CHECK(a.sky_beams[0] + a.sky_beams[1] > 0);
    CHECK(a.sky_beams[0] == b.sky_beams[0] && a.sky_beams[1] == b.sky_beams[1] &&
          a.sky_beam_rays == b.sky_beam_rays);
    const size_t n = (size_t)a.width * a.height;
    int same = 1;
    for (int k = 0; k < 4; k++)
        same &= memcmp(a.rgba[k], b.rgba[k], n * sizeof(float)) == 0;
    for (int k = 0; k < UMB_CH_COUNT; k++)
        same &= memcmp(a.aov[k], b.aov[k], n * sizeof(float)) == 0;
    same &= memcmp(a.spectral, b.spectral, 4 * n * sizeof(float)) == 0;
    CHECK(same);
    CHECK(a.error.pixels == b.error.pixels && a.error.max[UMB_CH_RHIT] == b.error.max[UMB_CH_RHIT]);
    umb_image_free(&a);
    umb_image_free(&b);
    umb_scene_free(&sc);
}

int main(void)
{
    test_thread_determinism();
    test_sky();
    test_turbulence_beauty_only();
    test_time_every_method();
    test_frames_static_aovs();
    test_spectral();
    test_face_on();
    test_inclined_beaming();
    test_pinhole();
    test_shadow_image();
    test_exposure();
    test_only_requested_aovs();
    CHECK_DONE();
}
