/* camera.c - pixel -> initial ray (see camera.h). */
#include "render/camera.h"

#include <math.h>

#include "physics/constants.h"
#include "physics/schwarzschild.h"
#include "physics/spacetime.h"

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

void umb_camera_init(umb_camera *cam, const umb_scene *sc)
{
    const double th = sc->camera.inclination * UMB_PI / 180.0;
    cam->theta_o = th;
    cam->spin = sc->spacetime.spin;
    umb_spacetime_init(&cam->st, cam->spin);
    const double st = sin(th), ct = cos(th);
    /* Spherical frame at the camera's azimuth; at the poles it is the limit theta -> 0 (or pi)
     * along that azimuth, so it stays defined. "+ 0.0" keeps every zero positive, so azimuth 0
     * gives exactly the frame (st, 0, ct), (ct, 0, -st), (0, 1, 0) of a camera in the x-z plane. */
    const double phi = sc->camera.azimuth * UMB_PI / 180.0;
    cam->phi_o = phi;
    cam->cphi = cos(phi), cam->sphi = sin(phi);
    const double cp = cam->cphi, sp = cam->sphi;
    cam->er[0] = st * cp + 0.0, cam->er[1] = st * sp + 0.0, cam->er[2] = ct;
    cam->eth[0] = ct * cp + 0.0, cam->eth[1] = ct * sp + 0.0, cam->eth[2] = -st;
    cam->eph[0] = 0.0 - sp, cam->eph[1] = cp + 0.0, cam->eph[2] = 0.0;
    /* View frame before roll: toward the hole (-e_r), screen-right e_phi, screen-up -e_theta,
     * then turned by yaw about screen-up (positive: toward screen-right) and by pitch about the
     * turned screen-right (positive: up), as an aircraft's heading and pitch. */
    double f0[3], r0[3], u0[3];
    for (int i = 0; i < 3; i++)
        f0[i] = -cam->er[i], r0[i] = cam->eph[i], u0[i] = -cam->eth[i];
    const double yaw = sc->camera.yaw * UMB_PI / 180.0, pitch = sc->camera.pitch * UMB_PI / 180.0;
    if (yaw != 0.0 || pitch != 0.0) { /* skipped at 0: the default frame stays bit-exact */
        const double cy = cos(yaw), sy = sin(yaw), cq = cos(pitch), sq = sin(pitch);
        for (int i = 0; i < 3; i++) {
            const double f1 = cy * f0[i] + sy * r0[i], r1 = cy * r0[i] - sy * f0[i];
            f0[i] = cq * f1 + sq * u0[i];
            u0[i] = cq * u0[i] - sq * f1;
            r0[i] = r1;
        }
    }
    const double roll = sc->camera.roll * UMB_PI / 180.0;
    const double cr = cos(roll), sr = sin(roll);
    for (int i = 0; i < 3; i++) {
        cam->fwd[i] = f0[i];
        /* Positive roll turns the camera counter-clockwise about its view axis. */
        cam->right[i] = cr * r0[i] + sr * u0[i];
        cam->up[i] = -sr * r0[i] + cr * u0[i];
    }
    cam->width = sc->image.width;
    cam->height = sc->image.height;
    const double aspect = (double)sc->image.height / sc->image.width;
    cam->distant = sc->camera.model == UMB_CAMERA_DISTANT;
    if (cam->distant) {
        cam->r = INFINITY;
        cam->half_w = 0.5 * sc->camera.screen;
        cam->nu_obs = 1.0;
    } else {
        cam->r = sc->camera.distance;
        cam->half_w = tan(0.5 * sc->camera.fov * UMB_PI / 180.0);
        /* A static observer sees photons blueshifted by 1/sqrt(1 - 2/r). */
        cam->nu_obs = 1.0 / sqrt(1.0 - 2.0 / cam->r);
    }
    cam->half_h = cam->half_w * aspect;
}

/* Fills the ray's plane basis from its start direction ex and tangential vector t. */
static void set_plane(umb_camera_ray *out, const double t[3], double tn)
{
    for (int i = 0; i < 3; i++)
        out->geo.schw.ey[i] = t[i] / tn;
}

/* Kerr: the distant screen point or the ZAMO's local direction go to kerr.h, which also gives
 * the photon's constants and Bardeen's alpha, beta. */
static void generate_kerr(const umb_camera *cam, double sx, double sy, umb_camera_ray *out)
{
    if (cam->distant) {
        double t[3];
        for (int i = 0; i < 3; i++)
            t[i] = sx * cam->right[i] + sy * cam->up[i];
        umb_kerr_ray_distant(cam->spin, cam->theta_o, dot3(t, cam->eph), -dot3(t, cam->eth),
                             &out->geo.kerr);
    } else {
        double n[3];
        for (int i = 0; i < 3; i++)
            n[i] = cam->fwd[i] + sx * cam->right[i] + sy * cam->up[i];
        const double nn = sqrt(dot3(n, n));
        const double local[3] = {dot3(n, cam->er) / nn, dot3(n, cam->eth) / nn,
                                 dot3(n, cam->eph) / nn};
        umb_kerr_ray_zamo(cam->spin, cam->r, cam->theta_o, local, &out->geo.kerr);
    }
    umb_kerr_ray_screen(&out->geo.kerr, &out->alpha, &out->beta);
    /* kerr.h starts every ray at azimuth 0; Kerr is axisymmetric, so the camera's ray is that
     * ray turned about z by the camera's azimuth (after alpha, beta: they are frame-relative). */
    if (cam->phi_o != 0.0) {
        umb_kerr_ray *k = &out->geo.kerr;
        const double c = cam->cphi, s = cam->sphi;
        const double x = k->n0[0], y = k->n0[1], dx = k->dn0[0], dy = k->dn0[1];
        k->n0[0] = c * x - s * y, k->n0[1] = s * x + c * y;
        k->dn0[0] = c * dx - s * dy, k->dn0[1] = s * dx + c * dy;
    }
    out->geo.e_obs = 1.0;
    out->geo.nu_inf = out->geo.kerr.nu_obs;
    out->geo.lambda = out->geo.kerr.lambda;
}

void umb_camera_generate(const umb_camera *cam, double px, double py, umb_camera_ray *out)
{
    const double sx = (2.0 * px / cam->width - 1.0) * cam->half_w;
    const double sy = (1.0 - 2.0 * py / cam->height) * cam->half_h;
    out->geo.kind = cam->st.kind;
    if (cam->st.kind == UMB_SPACETIME_KERR) {
        generate_kerr(cam, sx, sy, out);
        return;
    }
    out->geo.e_obs = out->geo.nu_inf = cam->nu_obs;
    umb_ray *ray = &out->geo.schw;
    for (int i = 0; i < 3; i++)
        ray->ex[i] = cam->er[i];
    ray->radial = 0;
    double t[3], tn;
    if (cam->distant) {
        /* Offset from the line of sight: the ray comes in parallel to -e_r at o. */
        for (int i = 0; i < 3; i++)
            t[i] = sx * cam->right[i] + sy * cam->up[i];
        tn = sqrt(dot3(t, t));
        ray->b = tn;
        ray->u0 = 0.0;
        ray->w0 = tn > 0.0 ? 1.0 / tn : 1.0;
    } else {
        double n[3];
        for (int i = 0; i < 3; i++)
            n[i] = cam->fwd[i] + sx * cam->right[i] + sy * cam->up[i];
        const double nn = sqrt(dot3(n, n));
        for (int i = 0; i < 3; i++)
            n[i] /= nn;
        const double cos_out = dot3(n, cam->er); /* cosine of the angle from outward radial */
        for (int i = 0; i < 3; i++)
            t[i] = n[i] - cos_out * cam->er[i];
        tn = sqrt(dot3(t, t)); /* sine of that angle */
        const double lapse = sqrt(1.0 - 2.0 / cam->r);
        ray->u0 = 1.0 / cam->r;
        ray->b = umb_schw_impact_static(cam->r, tn);
        /* Local frame: dr_hat = dr/lapse, ds_hat = r dphi, so du/dphi = -u lapse cot(angle). */
        ray->w0 = tn > 0.0 ? -ray->u0 * lapse * cos_out / tn : (cos_out < 0.0 ? 1.0 : -1.0);
    }
    if (!(tn > 1e-300)) {
        ray->radial = 1;
        for (int i = 0; i < 3; i++)
            ray->ey[i] = cam->eph[i];
        ray->b = 0.0;
        out->alpha = out->beta = out->geo.lambda = 0.0;
        return;
    }
    set_plane(out, t, tn);
    out->alpha = ray->b * dot3(ray->ey, cam->eph);
    out->beta = -ray->b * dot3(ray->ey, cam->eth);
    /* Backward path's angular momentum is b (ex cross ey); the photon's is its negative. */
    double nrm[3];
    cross3(ray->ex, ray->ey, nrm);
    out->geo.lambda = -ray->b * nrm[2];
}

void umb_camera_stmap(const umb_camera *cam, const double d[3], double *u, double *v)
{
    double s = -dot3(d, cam->eth);
    s = s > 1.0 ? 1.0 : (s < -1.0 ? -1.0 : s);
    *u = 0.5 + atan2(dot3(d, cam->eph), -dot3(d, cam->er)) / (2.0 * UMB_PI);
    *v = 0.5 + asin(s) / UMB_PI;
}

void umb_camera_stmap_dir(const umb_camera *cam, double u, double v, double d[3])
{
    const double lon = 2.0 * UMB_PI * (u - 0.5), lat = UMB_PI * (v - 0.5);
    const double a = cos(lat) * cos(lon), b = cos(lat) * sin(lon), c = sin(lat);
    for (int i = 0; i < 3; i++)
        d[i] = -a * cam->er[i] + b * cam->eph[i] - c * cam->eth[i];
}
