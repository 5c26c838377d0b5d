/* colour.c - spectral integration against the CIE functions, and XYZ -> ACEScg (colour.h). */
#include "physics/colour.h"

#include <math.h>

#include "physics/blackbody.h"
#include "physics/cie1931.h"
#include "physics/constants.h"

/* Trapezoid weight of sample i on the 5 nm grid, nm. */
static double trapezoid_weight(int i)
{
    return (i == 0 || i == UMB_CIE_COUNT - 1) ? 0.5 * UMB_CIE_STEP_NM : UMB_CIE_STEP_NM;
}

void umb_xyz_table_init(umb_xyz_table *t)
{
    for (int i = 0; i < UMB_CIE_COUNT; i++) {
        const double lambda = UMB_CIE_FIRST_NM + UMB_CIE_STEP_NM * i;
        /* ln B = ln_a - ln(e^x - 1) with x = c2 / T (blackbody.c), split so the ln is done once */
        const double x1 = UMB_SI_H * UMB_SI_C / (lambda * 1e-9 * UMB_SI_K); /* x at T = 1 K */
        t->c2[i] = x1;
        t->ln_a[i] = log(2.0 * UMB_SI_H * UMB_SI_C * UMB_SI_C * 1e-9) - 5.0 * log(lambda * 1e-9) +
                     log(trapezoid_weight(i));
    }
}

void umb_blackbody_xyz_table(const umb_xyz_table *t, double T, double ln_scale, double xyz[3])
{
    xyz[0] = xyz[1] = xyz[2] = 0.0;
    if (!(T > 0.0))
        return;
    for (int i = 0; i < UMB_CIE_COUNT; i++) {
        const double x = t->c2[i] / T;
        /* B w = exp(ln_a + s - x) / (1 - e^-x): no overflow for any exposure that keeps the
         * result finite, exact underflow to 0 for cold bodies. */
        /* e^100 is beyond float32 already: capping the exponent keeps the sums and the AP1
         * matrix finite (no Inf - Inf), and the caller saturates what exceeds its range. */
        const double b = exp(fmin(t->ln_a[i] + ln_scale - x, 100.0)) / -expm1(-x);
        xyz[0] += b * umb_cie1931_x[i];
        xyz[1] += b * umb_cie1931_y[i];
        xyz[2] += b * umb_cie1931_z[i];
    }
}

void umb_xyz_lut_init(umb_xyz_lut *lut)
{
    umb_xyz_table_init(&lut->exact);
    const umb_xyz_table *t = &lut->exact;
    const double *cmf[3] = {umb_cie1931_x, umb_cie1931_y, umb_cie1931_z};
    const double step = (UMB_XYZ_LUT_LN_T_MAX - UMB_XYZ_LUT_LN_T_MIN) / (UMB_XYZ_LUT_N - 1);
    for (int j = 0; j < UMB_XYZ_LUT_N; j++) {
        const double T = exp(UMB_XYZ_LUT_LN_T_MIN + step * j);
        /* ln(B w) per wavelength and d ln B / d ln T = x / (1 - e^-x); then, per channel, the
         * log-sum-exp of ln(B w cmf) (the ln of the sum umb_blackbody_xyz_table forms, finite
         * where that sum underflows) and its derivative, the weighted mean of x / (1 - e^-x) */
        double lb[UMB_CIE_COUNT], db[UMB_CIE_COUNT];
        for (int i = 0; i < UMB_CIE_COUNT; i++) {
            const double x = t->c2[i] / T, em = -expm1(-x);
            lb[i] = t->ln_a[i] - x - log(em);
            db[i] = x / em;
        }
        for (int c = 0; c < 3; c++) {
            double top = -INFINITY;
            for (int i = 0; i < UMB_CIE_COUNT; i++)
                if (cmf[c][i] > 0.0)
                    top = fmax(top, lb[i] + log(cmf[c][i]));
            double sum = 0.0, dsum = 0.0;
            for (int i = 0; i < UMB_CIE_COUNT; i++) {
                if (!(cmf[c][i] > 0.0))
                    continue;
                const double e = exp(lb[i] + log(cmf[c][i]) - top);
                sum += e;
                dsum += e * db[i];
            }
            lut->ln_xyz[j][c] = top + log(sum);
            lut->dln_xyz[j][c] = dsum / sum;
        }
    }
}

void umb_blackbody_xyz_lut(const umb_xyz_lut *lut, double T, double ln_scale, double xyz[3])
{
    xyz[0] = xyz[1] = xyz[2] = 0.0;
    if (!(T > 0.0))
        return;
    const double step = (UMB_XYZ_LUT_LN_T_MAX - UMB_XYZ_LUT_LN_T_MIN) / (UMB_XYZ_LUT_N - 1);
    const double f = (log(T) - UMB_XYZ_LUT_LN_T_MIN) / step;
    if (!(f >= 0.0 && f < UMB_XYZ_LUT_N - 1)) {
        umb_blackbody_xyz_table(&lut->exact, T, ln_scale, xyz);
        return;
    }
    const int j = (int)f;
    const double s = f - j, s2 = s * s, s3 = s2 * s;
    /* cubic Hermite with the exact derivatives: error <= step^4 / 384 max of the fourth one */
    const double h00 = 2.0 * s3 - 3.0 * s2 + 1.0, h10 = s3 - 2.0 * s2 + s,
                 h01 = -2.0 * s3 + 3.0 * s2, h11 = s3 - s2;
    for (int c = 0; c < 3; c++) {
        const double v = h00 * lut->ln_xyz[j][c] + h10 * step * lut->dln_xyz[j][c] +
                         h01 * lut->ln_xyz[j + 1][c] + h11 * step * lut->dln_xyz[j + 1][c];
        xyz[c] = exp(fmin(v + ln_scale, 700.0));
    }
}

void umb_blackbody_xyz(double T, double ln_scale, double xyz[3])
{
    umb_xyz_table t;
    umb_xyz_table_init(&t);
    umb_blackbody_xyz_table(&t, T, ln_scale, xyz);
}

double umb_blackbody_ln_y(double T)
{
    if (!(T > 0.0))
        return -INFINITY;
    /* log-sum-exp: Y of a 10 K body is ~1e-1250, far below the smallest double. */
    double terms[UMB_CIE_COUNT], top = -INFINITY;
    for (int i = 0; i < UMB_CIE_COUNT; i++) {
        const double lambda = UMB_CIE_FIRST_NM + UMB_CIE_STEP_NM * i;
        terms[i] = umb_planck_log(lambda, T) + log(trapezoid_weight(i) * umb_cie1931_y[i]);
        if (terms[i] > top)
            top = terms[i];
    }
    double sum = 0.0;
    for (int i = 0; i < UMB_CIE_COUNT; i++)
        sum += exp(terms[i] - top);
    return top + log(sum);
}

/* XYZ -> AP1, from the AP1 primaries and white above; agrees with OpenColorIO to ~1e-8. */
static const double XYZ_TO_AP1[3][3] = {
    {1.6410233797, -0.3248032942, -0.2364246952},
    {-0.6636628587, 1.6153315917, 0.0167563477},
    {0.0117218943, -0.0082844420, 0.9883948585},
};

void umb_xyz_to_acescg(const double xyz[3], double rgb[3])
{
    for (int r = 0; r < 3; r++)
        rgb[r] = XYZ_TO_AP1[r][0] * xyz[0] + XYZ_TO_AP1[r][1] * xyz[1] + XYZ_TO_AP1[r][2] * xyz[2];
}

const float umb_acescg_chromaticities[8] = {0.713f, 0.293f, 0.165f, 0.830f,
                                            0.128f, 0.044f, 0.32168f, 0.33767f};
