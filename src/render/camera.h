/*
 * camera.h - from a pixel to a backward ray's initial data.
 *
 * The camera sits at polar angle theta_o = camera.inclination from +z and Boyer-Lindquist azimuth
 * phi_o = camera.azimuth, with the local orthonormal frame e_r (outward), e_theta (toward larger
 * theta, i.e. screen-down), e_phi (screen-right). With yaw, pitch and roll 0 the view axis is
 * -e_r, screen-right is e_phi and screen-up -e_theta; yaw then pitch turn the view axis in that
 * frame (pinhole only), roll turns the screen about it. A pixel's direction is built in the
 * turned frame and only then becomes the ray's constants, so both tracers see an ordinary
 * camera ray: Schwarzschild's orbit plane is any plane through the hole, and a Kerr ray (kerr.h,
 * made at azimuth 0) is turned about z by phi_o.
 *   pinhole: a static observer at r = camera.distance; a pixel's direction n in its local frame
 *            has angle psi from the inward radial and b = r sin(psi)/sqrt(1 - 2/r).
 *   distant: an image plane at infinity; the pixel's screen point (alpha, beta) is the ray's
 *            offset from the line of sight, so b = sqrt(alpha^2 + beta^2).
 * With spin the pinhole is the zero-angular-momentum observer (ZAMO) at r instead of the static
 * one (which does not exist inside the ergoregion), and the ray is a Kerr ray (kerr.h). Either
 * way it is one umb_geo_ray of the camera's spacetime (spacetime.h).
 * Bardeen's alpha, beta (impact.X, impact.Y) are the offset's components on e_phi and -e_theta:
 * alpha = -lambda/sin(theta_o), beta = +-sqrt(Theta(theta_o)) (Bardeen 1973), defined at the
 * pole too through the frame's limit along phi_o. They are the ray's constants seen from the
 * camera's position, so yaw, pitch and roll do not change their axes (docs/camera.md).
 */
#ifndef UMBRA_CAMERA_H
#define UMBRA_CAMERA_H

#include "physics/spacetime.h"
#include "scene/scene.h"

typedef struct {
    int distant;
    umb_spacetime st;         /* the metric; Kerr: the pinhole is the ZAMO */
    double spin, theta_o;     /* a/M; camera polar angle, radians */
    double phi_o, cphi, sphi; /* camera azimuth, radians, and its cosine and sine */
    double r;                 /* pinhole radius, M (INFINITY for distant) */
    double er[3], eth[3], eph[3];
    double fwd[3], right[3], up[3]; /* view frame with roll applied */
    double half_w, half_h;    /* pinhole: tangent of half the field; distant: half extents, M */
    int width, height;
    double nu_obs;            /* -p.u of the static camera per unit photon energy at infinity
                                 (spin 0: each ray's e_obs and nu_inf, spacetime.h) */
} umb_camera;

typedef struct {
    umb_geo_ray geo;          /* the ray, tagged with the camera's spacetime (geo.lambda: L_z/E) */
    double alpha, beta;       /* Bardeen screen coordinates, M */
} umb_camera_ray;

void umb_camera_init(umb_camera *cam, const umb_scene *sc);

/* Ray through image point (px, py) in pixel units: (0,0) is the top-left corner of the image,
 * (width, height) the bottom-right. */
void umb_camera_generate(const umb_camera *cam, double px, double py, umb_camera_ray *out);

/* Lat-long plate coordinates of an asymptotic direction d, centred on the direction of the hole
 * (-e_r; not turned by yaw, pitch or roll, so a plate stays put on the sky as the view pans):
 * u = 0.5 + atan2(d.e_phi, -d.e_r)/(2 pi), v = 0.5 + asin(-d.e_theta)/pi. */
void umb_camera_stmap(const umb_camera *cam, const double d[3], double *u, double *v);

/* Its inverse, the direction a plate point (u, v) stands for: with lon = 2 pi (u - 0.5) and
 * lat = pi (v - 0.5), d = cos lat cos lon (-e_r) + cos lat sin lon e_phi + sin lat (-e_theta)
 * (unit). What a view-centred plate's texel shows (docs/sky.md). */
void umb_camera_stmap_dir(const umb_camera *cam, double u, double v, double d[3]);

#endif
