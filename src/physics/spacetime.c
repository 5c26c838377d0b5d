/* spacetime.c - the spacetime's fixed properties (see spacetime.h; the per-ray calls are inline). */
#include "physics/spacetime.h"

#include <math.h>

void umb_spacetime_init(umb_spacetime *st, double spin)
{
    st->spin = spin;
    st->kind = spin != 0.0 ? UMB_SPACETIME_KERR : UMB_SPACETIME_SCHWARZSCHILD;
    st->r_horizon = st->kind == UMB_SPACETIME_KERR ? umb_kerr_horizon(spin) : 2.0;
    st->geometry_closed_form = st->kind == UMB_SPACETIME_SCHWARZSCHILD;
}

double umb_spacetime_disk_inner(const umb_spacetime *st, double inner)
{
    if (st->kind == UMB_SPACETIME_SCHWARZSCHILD)
        return inner;
    return fmax(inner, st->r_horizon * (1.0 + UMB_KERR_CAPTURE_EPS));
}
