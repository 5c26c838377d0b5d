/*
 * colour.h - from a spectrum to CIE XYZ and ACEScg.
 *
 * XYZ = integral over 360-830 nm of B_lambda(lambda, T) * {x,y,z}bar(lambda) d lambda with the
 * tabulated CIE 1931 2-degree functions (trapezoid rule on their 5 nm grid); units
 * W m^-2 sr^-1 (radiance weighted by the dimensionless matching functions).
 * ACEScg = M XYZ with M the XYZ -> AP1 matrix (SMPTE ST 2065-1 / Academy S-2014-004 primaries,
 * white 0.32168, 0.33767), no chromatic adaptation.
 */
#ifndef UMBRA_COLOUR_H
#define UMBRA_COLOUR_H

#include "physics/cie1931.h"

/* Per-wavelength constants of the spectral integral, computed once (umb_xyz_table_init) so the
 * per-ray work is one exp and one expm1 per wavelength. */
typedef struct {
    double ln_a[UMB_CIE_COUNT]; /* ln(2 h c^2 / lambda^5 per nm * trapezoid weight in nm) */
    double c2[UMB_CIE_COUNT];   /* h c / (lambda k), K */
} umb_xyz_table;

void umb_xyz_table_init(umb_xyz_table *t);

/* XYZ of a blackbody at temperature T, multiplied by exp(ln_scale). ln_scale carries the
 * exposure (ln 2 * stops) so that no intermediate overflows. T <= 0 gives 0. */
void umb_blackbody_xyz_table(const umb_xyz_table *t, double T, double ln_scale, double xyz[3]);

/* The same without a prepared table (builds one: for one-off use, not per ray). */
void umb_blackbody_xyz(double T, double ln_scale, double xyz[3]);

/* The same XYZ as a table in ln T, for work that needs many colours per ray (the soft disk):
 * ln X, ln Y, ln Z tabulated by log-sum-exp (finite where the values underflow) on a uniform
 * grid of ln T with their exact derivatives, read by cubic Hermite interpolation: ~30 ns
 * instead of ~10 us.
 * Measured agreement with umb_blackbody_xyz_table (test_physics): 5e-8 relative at worst, at
 * the cold end (the error grows as 1/T, so colder bodies use the direct sum). */
#define UMB_XYZ_LUT_N 4096
#define UMB_XYZ_LUT_LN_T_MIN 1.0     /* T = 2.7 K (colder: the direct sum) */
#define UMB_XYZ_LUT_LN_T_MAX 32.0    /* T = 7.9e13 K */
typedef struct {
    umb_xyz_table exact;             /* for temperatures outside the grid */
    double ln_xyz[UMB_XYZ_LUT_N][3];
    double dln_xyz[UMB_XYZ_LUT_N][3]; /* d ln XYZ / d ln T, exact */
} umb_xyz_lut;

void umb_xyz_lut_init(umb_xyz_lut *lut);

/* As umb_blackbody_xyz_table (T <= 0 gives 0; each component capped at e^700). */
void umb_blackbody_xyz_lut(const umb_xyz_lut *lut, double T, double ln_scale, double xyz[3]);

/* ln Y of an unscaled blackbody at T (finite for any T > 0, even when Y underflows). */
double umb_blackbody_ln_y(double T);

/* XYZ -> ACEScg (AP1) linear RGB. */
void umb_xyz_to_acescg(const double xyz[3], double rgb[3]);

/* ACEScg (AP1) chromaticities: red xy, green xy, blue xy, white xy. */
extern const float umb_acescg_chromaticities[8];

#endif
