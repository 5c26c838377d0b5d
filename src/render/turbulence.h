/*
 * turbulence.h - a procedural, baked turbulence texture for the thin disk, advected with the gas.
 *
 * What it is. A multiplicative factor f on the EMITTED (gas-frame) temperature of the disk:
 *   T_emit(r, phi, t) = T(r) * f(r, phi, t),
 * T(r) the smooth profile of disk.h. f models a local temperature fluctuation of
 * the gas (hot and cool patches of a turbulent flow), so the local blackbody changes colour and
 * brightness together, consistently (B_nu(T f)); it never moves the emitting surface, changes the
 * velocity field or the redshift. It is procedural - noise shaped to look like sheared turbulence
 * (filaments swept back into a trailing spiral, as the correlation functions of MRI turbulence
 * show: Guan, Gammie, Simon & Johnson 2009, ApJ 694, 1010) - not a solution of the MHD equations.
 * Inhomogeneous-disk models with lognormal zone temperatures are in Dexter & Agol 2011, ApJL 727,
 * L24; the form of f here is the same lognormal, ln f Gaussian-like with RMS `strength`.
 *
 * The texture. Baked once by umb_turbulence_init(): width x height texels in (phi, ln r), two
 * float channels per texel, [m, d]:
 *   m  the log-temperature fluctuation, zero mean and unit variance over the texture: multi-octave
 *      gradient noise (Perlin 2002) plus fine ridged filaments, on a lattice tiled with the
 *      azimuthal period (seamless at phi = 0) and sheared along the logarithmic spiral
 *      phi + cot(pitch) ln r = const (trailing for gas orbiting in +phi);
 *   d  the dust-lane depth in [0, 1]: thin sparse ridged lanes along the same spiral.
 * Columns: phi = 2 pi (i + 0.5) / width. Rows: ln r = ln r_in + (j + 0.5)/height * ln(r_out/r_in)
 * (equal resolution per decade, and conformal: a round blob in (phi, ln r) is round on the disk).
 *
 * Sampling. Two bilinear fetches per call (one per crossfade phase k = 0, 1), REPEAT in azimuth,
 * CLAMP in radius (r is clamped to [r_in, r_out] first, so outside the range f is the edge value,
 * advection rate included). With C = cycle, x = time / C and p = 1 (or 4 with conserve_flux):
 *   phase k:  s_k = frac(x + k/2)  (the fraction of its cycle, reset to 0 at its zero weight),
 *             n_k = floor(x + k/2) (which cycle),
 *             phi_k = phi - Omega(r) * time_scale * C * s_k + theta(2 n_k - k),
 *   w_0 = sin^2(pi s_0),  w_1 = 1 - w_0 = sin^2(pi s_1)  (zero at the phase's own reset);
 *   Omega(r) = 1 / (r^1.5 + a)  (Keplerian, Bardeen, Press & Teukolsky 1972; rad per M; inside
 *             the ISCO the plunging gas turns a little slower, not modelled);
 *   theta(j) = 2 pi frac(j g + seed offset), g = (3 - sqrt 5)/2: each new phase starts at an
 *             azimuth a golden angle (2.4 rad) from the one it overlaps, so the two phases differ
 *             and the animation never repeats;
 *   g_k = exp(lambda m(phi_k)) (1 - dust d(phi_k))^p / J(lambda),  J(lambda) its texture mean,
 *   f = (w_0 g_0 + w_1 g_1)^(1/p),
 * so the texture mean of f^p (over phi and ln r in [r_in, r_out], i.e. per unit dA / r^2) is
 * exactly 1 at every moment, and lambda = lambda(w_0) (= p strength
 * when one phase is alone, up to sqrt 2 times that at mid-crossfade) keeps the contrast constant
 * instead of dipping where the two phases average. Within a phase the pattern at radius r turns
 * rigidly at Omega(r): the inner disk outruns the outer one and the spiral winds tighter; each
 * phase is reset while invisible, so the structure reorganises instead of winding forever.
 * f is continuous in time (w_k -> 0 at each reset, smoothly) and in phi (periodic), f >= 0.
 *
 * Units. `time` is the emission time in seconds of scene time; time_scale converts it to
 * coordinate time (M per second). With the ray's coordinate-time delay Delta t (M, camera minus
 * emission), t_emit = t_scene - Delta t / time_scale. The default 1 M/s is Sgr A* (1 M = 21 s)
 * sped up about 21 times: the ISCO of a = 0 (6 M) turns once in 92 s.
 *
 * Threads. umb_turbulence_factor() and umb_turbulence_sample() only read the texture and the
 * constants: pure, allocation-free, safe from any number of threads on one umb_turbulence.
 */
#ifndef UMBRA_TURBULENCE_H
#define UMBRA_TURBULENCE_H

#include <stddef.h>

typedef struct {
    int width;          /* azimuth texels, [8, 8192], default 512 */
    int height;         /* radius texels, [8, 8192], default 256 */
    unsigned seed;      /* any value; the same seed gives the same bits */
    double strength;    /* RMS of ln f from the m channel (exact where one phase is alone),
                         * [0, 2], default 0.35 (Dexter & Agol's sigma_T = 0.35-0.5 dex is
                         * 0.8-1.15 in these units) */
    double dust;        /* depth of the dust lanes, [0, 1]: f is multiplied by (1 - dust d) before
                         * normalisation; 0 = no lanes; default 0.5 */
    double cycle;       /* crossfade period C, seconds of `time`, > 0, default 36 */
    double time_scale;  /* M of coordinate time per second of `time`, > 0, default 1 */
    double pitch;       /* degrees, pitch angle of the sheared spiral, (0, 90], default 12 */
    int conserve_flux;  /* 0 (default): texture mean of f is 1 (mean temperature kept);
                         * 1: texture mean of f^4 is 1 (mean bolometric flux sigma T^4 kept) */
    double r_in, r_out; /* M, radial range of the texture, 0 < r_in < r_out; default 6, 20 */
    double spin;        /* a/M in [-1, 1] for Omega; r_in^1.5 + a > 0; default 0 */
} umb_turbulence_params;

#define UMB_TURBULENCE_KTAB 65

typedef struct {
    umb_turbulence_params p;
    float *tex;               /* width * height * 2 floats: tex[2 (j width + i) + c], c: 0 m, 1 d */
    int octaves;              /* fBm octaves kept below the texture's Nyquist limit */
    double ln_r_in, rows_per_ln, cols_per_rad, inv_width;
    double inv_cycle, advect; /* 1 / C; time_scale * C (advection angle = Omega advect s_k) */
    double theta0;            /* seed's azimuth offset of the phase sequence, in turns */
    double power;             /* 1, or 4 with conserve_flux */
    double lam_max;           /* lambda at mid-crossfade, the largest; the range of lnj */
    /* lnj[i] = ln E[exp(lambda m) (1 - dust d)^power] over the sampled texture at
     * lambda = lam_max i / (N - 1); lamw[i] = lambda(w) at w = i / (N - 1). */
    double lnj[UMB_TURBULENCE_KTAB];
    double lamw[UMB_TURBULENCE_KTAB];
    double m_min, m_max;      /* extremes of the m channel */
    double d_mean;            /* texture mean of d */
    double bound;             /* f <= bound everywhere, at all times */
} umb_turbulence;

/* The defaults above (r_in 6, r_out 20, spin 0: set those to the disk's). */
void umb_turbulence_default_params(umb_turbulence_params *p);

/* Checks the parameters and bakes the texture (one allocation, freed by umb_turbulence_free).
 * Returns 0, or -1 with one line in err (may be NULL) naming the bad value or the failure. */
int umb_turbulence_init(umb_turbulence *t, const umb_turbulence_params *p, char *err,
                        size_t errlen);

/* Frees the texture; t may be zeroed or already freed. */
void umb_turbulence_free(umb_turbulence *t);

/* Keplerian angular velocity of the pattern at r (clamped to [r_in, r_out]), radians per second
 * of `time`: time_scale / (r^1.5 + a). */
double umb_turbulence_omega(const umb_turbulence *t, double r);

/* The factor on the emitted temperature at Boyer-Lindquist radius r (M), azimuth phi (radians,
 * any value) and emission time `time` (s). >= 0, <= t->bound; texture mean of f (or of f^4)
 * exactly 1 at every time (see above). */
double umb_turbulence_factor(const umb_turbulence *t, double r, double phi, double time);

/* What the factor takes from the radius alone (its texture row and advection rate): for a
 * caller that reads one point at many times (a sequence's frames, render/trace_cache.h).
 * umb_turbulence_factor(t, r, phi, time) is umb_turbulence_factor_at(t, &p, phi, time) with p
 * from umb_turbulence_point_of(t, r, &p), to the bit. */
typedef struct {
    double fy, adv;     /* row fraction; Omega(r) time_scale C */
    int j0;             /* texture row */
} umb_turbulence_point;

void umb_turbulence_point_of(const umb_turbulence *t, double r, umb_turbulence_point *p);
double umb_turbulence_factor_at(const umb_turbulence *t, const umb_turbulence_point *p,
                                double phi, double time);

/* The two phases' channels, weighted w_0 and w_1 like the factor's phases, for callers that use
 * them otherwise (an absorption coefficient from the lanes, say): *m the log-temperature
 * fluctuation (zero mean; unit variance where one phase is alone), *d the lane depth in [0, 1].
 * Either pointer may be NULL. */
void umb_turbulence_sample(const umb_turbulence *t, double r, double phi, double time, double *m,
                           double *d);

#endif
