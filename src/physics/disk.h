/*
 * disk.h - the geometrically thin, optically thick accretion disk in the equatorial plane of a
 * Kerr hole of spin a in [-1, 1] (a = 0: Schwarzschild). The gas orbits in the +phi sense, so
 * a > 0 is a prograde disk and a < 0 a retrograde one. One implementation serves every spin:
 * the Kerr formulas below, evaluated at a = 0 in their Schwarzschild reduction (Delta = r^2 f,
 * f = 1 - 2/r, no frame dragging), which is the same math in fewer operations.
 *
 * Kinematics (Bardeen, Press and Teukolsky 1972, "BPT"): Keplerian circular orbits outside the
 * ISCO (isco.h, BPT eq. 2.21), with
 *   Omega = 1 / (r^1.5 + a)                                          (BPT eq. 2.16)
 *   E = (r^1.5 - 2 r^0.5 + a) / D,  L = (r^2 - 2a r^0.5 + a^2) / D   (BPT eq. 2.12, 2.13)
 *   u^t = (r^1.5 + a) / D,  D = r^0.75 sqrt(r^1.5 - 3 r^0.5 + 2a);
 * inside it the gas plunges on the geodesic with the ISCO's E and L (Cunningham 1975).
 * Emission: a blackbody at T(r) = T_peak (F(r) / F_max)^(1/4), F the chosen flux profile and
 * F_max its largest value on [r_zero, r_out]. Only the shape of F matters, so the accretion rate
 * drops out and T_peak is the one free scale.
 * Redshift: g = (-p.u_obs) / (-p.u_gas) for the photon's constants (umb_disk_photon); for a
 * distant camera (E = 1) and circular gas it is 1 / (u^t (1 - Omega lambda)) (Cunningham 1975).
 * Doppler factor: delta = (-p.u_zamo) / (-p.u_gas) at the emitter (the static observer at
 * a = 0), so that g = delta e^nu / (1 - omega lambda) for a distant camera, e^nu the ZAMO lapse
 * and omega the frame-dragging rate there (BPT eq. 3.2, 3.3).
 */
#ifndef UMBRA_DISK_H
#define UMBRA_DISK_H

typedef enum { UMB_FLUX_NOVIKOV_THORNE, UMB_FLUX_SHAKURA_SUNYAEV } umb_flux_profile;

typedef struct {
    double a;              /* spin */
    umb_flux_profile profile;
    double r_in, r_out;    /* edges, M */
    double r_horizon;      /* r+ */
    double r_inner;        /* r-, for Delta = (r - r+)(r - r-) at every hit */
    double r_isco;         /* innermost stable circular orbit (isco.h), M */
    double r_zero;         /* zero-torque radius of the flux profile, M */
    double t_peak;         /* K */
    double ln_f_max;       /* ln of the profile's largest value on [r_zero, r_out] */
    double e_isco, l_isco; /* specific energy and angular momentum of the plunging gas */
} umb_disk;

/* A photon's constants of motion, in whatever normalisation its tracer uses (p_t = -e). */
typedef struct {
    double e;      /* -p_t */
    double lz;     /* p_phi */
    double k;      /* Carter's K = Q + (L_z - a E)^2 >= 0 (umb_disk_carter_k); at a = 0 the
                      squared total angular momentum, b^2 E^2 */
    double e_obs;  /* -p.u of the camera in the same units (1 for rays normalised there) */
} umb_disk_photon;

/* K = Q + (L_z - a E)^2 from Carter's constant Q. */
double umb_disk_carter_k(double a, double e, double lz, double q);

/* Sets up the disk. Returns 0, or -1 if the edges are unusable (r_in below the horizon r+,
 * r_out <= r_in), |a| > 1 or t_peak <= 0. An edge at r+ itself is accepted: the gas there has no
 * orbit and gives g = 0. */
int umb_disk_init(umb_disk *d, double a, umb_flux_profile profile, double r_in, double r_out,
                  double t_peak);

/* Novikov-Thorne flux for spin a with zero torque at r0, in the closed form of Page and Thorne
 * (1974, eq. 15n), units of the accretion rate over M^2; 0 for r <= r0. At large r it tends to
 * the Newtonian 3/(8 pi r^3) (1 - sqrt(r0/r)). */
double umb_flux_novikov_thorne(double a, double r0, double r);

/* Flux profile shape at r (units of the accretion rate over M^2; 0 inside r_zero). */
double umb_disk_flux(const umb_disk *d, double r);

/* Emitted temperature at r, K (0 where the profile gives no flux). */
double umb_disk_temperature(const umb_disk *d, double r);

/* The gas 4-velocity at radius r in the plane, Boyer-Lindquist components u^t, u^r, u^phi
 * (u^theta = 0). Returns 0, or -1 (u set to NAN) where the gas has no timelike orbit: a circular
 * orbit at or inside the photon orbit (r_in set there), or the horizon itself. */
int umb_disk_gas_velocity(const umb_disk *d, double r, double u[3]);

/* Redshift g = nu_obs / nu_emit of photon p emitted at radius r in the plane, moving outward
 * (dr > 0) from the emitter when outgoing != 0 (for a backward-traced ray: !outgoing_at_hit).
 * delta (may be NULL): the Doppler factor of the gas seen from the ZAMO (static observer at
 * a = 0) at r. Both 0 where the gas has no timelike orbit (umb_disk_gas_velocity). */
double umb_disk_redshift(const umb_disk *d, double r, const umb_disk_photon *p, int outgoing,
                         double *delta);

/* Circular equatorial geodesics at r (BPT eq. 2.12, 2.13, 2.16): u^t, the specific energy
 * E = -u_t and angular momentum L = u_phi. NAN where no timelike circular orbit exists
 * (r^1.5 - 3 r^0.5 + 2a <= 0). */
double umb_circular_ut(double a, double r);
double umb_circular_energy(double a, double r);
double umb_circular_angmom(double a, double r);

#endif
