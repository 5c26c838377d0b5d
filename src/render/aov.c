/* aov.c - the AOV table (see aov.h). Definitions here are the ones docs/aovs.md explains. */
#include "render/aov.h"

#include <string.h>

const umb_aov_info umb_aov_table[UMB_CH_COUNT] = {
    {"rmin", UMB_AOV_RMIN, "physics.rmin", "M",
     "smallest Boyer-Lindquist r along the ray (the horizon radius for captured rays)"},
    {"redshift", UMB_AOV_REDSHIFT, "physics.redshift", "1",
     "g = nu_obs / nu_emit at the disk hit, observer = the camera (0 where no disk hit)"},
    {"doppler", UMB_AOV_DOPPLER, "physics.doppler", "1",
     "delta = nu seen by the local static observer (ZAMO with spin) / nu in the gas frame, at the "
     "hit (0 if none)"},
    {"hit", UMB_AOV_HIT, "physics.hit", "-",
     "how the ray ended: 0 escaped to the sky, 1 disk, 2 horizon, 3 unresolved (step cap)"},
    {"order", UMB_AOV_ORDER, "physics.order", "-",
     "equatorial-plane crossings of the backward ray before it ended (0 = direct image)"},
    {"rhit", UMB_AOV_RHIT, "physics.rhit", "M",
     "Boyer-Lindquist r of the disk hit (0 where no disk hit)"},
    {"impact", UMB_AOV_IMPACT, "impact.X", "M",
     "Bardeen screen coordinate alpha = -lambda / sin(theta_o), + to the right"},
    {"impact", UMB_AOV_IMPACT, "impact.Y", "M",
     "Bardeen screen coordinate beta = +-sqrt(Theta(theta_o)), + up (projected +z)"},
    {"stmap", UMB_AOV_STMAP, "stmap.R", "1",
     "u of the escaping ray's asymptotic direction on a lat-long plate centred on the view"},
    {"stmap", UMB_AOV_STMAP, "stmap.G", "1",
     "v of the escaping ray's asymptotic direction on a lat-long plate centred on the view"},
    {"time", UMB_AOV_TIME, "physics.time", "M",
     "coordinate time of emission at the disk hit relative to reception (every method; 0 "
     "where no disk hit)"},
};

const char *const umb_aov_group_names[UMB_AOV_GROUP_COUNT] = {
    "rmin", "redshift", "doppler", "hit", "order", "rhit", "impact", "stmap", "time"};

unsigned umb_aov_bit_from_name(const char *name)
{
    for (int i = 0; i < UMB_CH_COUNT; i++)
        if (strcmp(umb_aov_table[i].group, name) == 0)
            return umb_aov_table[i].bit;
    return 0;
}
