/*
 * footprint.h - the lensed beam of a camera ray, from neighbouring rays: the image-to-sky
 * Jacobian that the sky draws a star or filters a map over (sky.h, umb_sky_beam; docs/sky.md).
 *
 * The lens maps an image point x = (px, py) (pixels, umb_camera_generate's convention) to the
 * asymptotic direction d(x) of the backward ray (unit, the hole's frame). Its Jacobian is a
 * pair of tangent vectors across d, jx = dd/dpx and jy = dd/dpy (rad per pixel). A sample
 * that stands for `share` of a pixel (1/samples) stands for the sky patch of covariance
 * J J^T share / pi: a disc of radius sqrt(share / pi) pixels, the unlensed footprint's
 * definition, carried through the lens to first order. Where the camera's rays are parallel
 * (the distant camera) J is the lens alone and still nonzero.
 *
 * Two estimates, both pure functions of their inputs (no allocation, any thread):
 *   umb_footprint_fit:  a least-squares fit of d against x over rays already traced (a
 *                       pixel's own samples), free of extra rays;
 *   umb_footprint_diff: one-sided finite differences with two extra rays a small step away.
 * render.c uses the fit where a pixel's samples allow it and differences elsewhere.
 */
#ifndef UMBRA_FOOTPRINT_H
#define UMBRA_FOOTPRINT_H

#include "render/sky.h"

#define UMB_FOOTPRINT_FIT_MAX 64      /* rays one fit takes (the caller's stack buffer) */
#define UMB_FOOTPRINT_STEP 0.125      /* pixels: the finite-difference step render.c uses */

typedef enum {
    UMB_FOOTPRINT_OK = 0,
    UMB_FOOTPRINT_FEW,        /* fewer than 3 rays */
    UMB_FOOTPRINT_FLAT,       /* the offsets do not span two dimensions (rms < 1/16 pixel
                                 across their narrowest direction) */
    UMB_FOOTPRINT_WIDE,       /* a direction more than 0.5 rad from their mean: no tangent
                                 plane holds them (the photon ring, a caustic) */
    UMB_FOOTPRINT_NONLINEAR   /* more than 3 rays and no linear map fits them: the rms residual
                                 exceeds 0.1 of the directions' rms spread */
} umb_footprint_status;

/* Least-squares Jacobian of n rays at image points x[i] (pixels) with unit directions d[i]:
 * d is taken to the tangent plane at the rays' mean direction by the logarithmic map (the
 * azimuthal equidistant projection: exact angles from the mean) and fitted as
 * y = y0 + J (x - mean x). With 3 rays the fit is exact and nothing is tested beyond FLAT and
 * WIDE. jx, jy are tangent at the mean direction; set only on UMB_FOOTPRINT_OK. */
umb_footprint_status umb_footprint_fit(int n, const double (*x)[2], const double (*d)[3],
                                       double jx[3], double jy[3]);

/* Traces the ray through image point (px, py); returns 1 and its asymptotic direction (unit)
 * if it escaped, 0 otherwise. */
typedef int (*umb_footprint_trace_fn)(void *ctx, double px, double py, double dir[3]);

/* Jacobian at image point (px, py) by one-sided differences: with d0 the direction of the
 * ray at (px, py) (traced here too, so that the differences see one tracer's error only),
 * jx = log_d0(d(px + h, py)) / h (the tangent vector at d0 of length the angle to the
 * neighbour), or -log_d0(d(px - h, py)) / h where the + neighbour did not escape; the same in
 * y. Error: this is J at a point h/2 away, i.e. J' h / 2 off J at (px, py), plus the tracer's
 * direction error / (h |J|). Returns 0, or -1 where the ray itself or both neighbours of an
 * axis did not escape (the shadow's edge within h); *rays += the rays traced (3 to 5). */
int umb_footprint_diff(umb_footprint_trace_fn trace, void *ctx, double px, double py, double h,
                       double jx[3], double jy[3], long long *rays);

/* The renderer's samples: sample s of N at (s + 1/2)/N, frac((s + 1/2) PHI) in the pixel (a
 * rank-1 Kronecker lattice; render.c). */
#define UMB_FOOTPRINT_PHI 0.6180339887498949
#define UMB_FOOTPRINT_RIPPLE 0.01     /* the flicker bound umb_footprint_share keeps */

/* The part of a pixel a sample's beam stands for, with N samples per pixel: 1/N, raised
 * where the pattern would let a point star drawn that small flicker by more than
 * UMB_FOOTPRINT_RIPPLE as it moves across pixels (the Kronecker points tile the image
 * unevenly for some N: their low harmonics; see footprint.c). At most 1 (one pixel). Costs
 * up to ~10 ms for N = 4096: call once per render. */
double umb_footprint_share(int N);

/* The beam of a sample that stands for `share` of a pixel: u = jx sqrt(share / pi),
 * v = jy sqrt(share / pi). */
void umb_footprint_beam(const double jx[3], const double jy[3], double share,
                        umb_sky_beam *beam);

#endif
