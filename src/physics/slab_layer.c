/* slab_layer.c - the soft disk's slab along a traced ray (see slab_layer.h). */
#include "physics/slab_layer.h"

int umb_slab_report(const umb_layer *layer, const umb_layer_segment *seg, umb_trace_result *res)
{
    if (!layer->segment(layer->ctx, seg))
        return 0;
    res->hit = UMB_HIT_DISK;
    res->r_hit = seg->r;
    res->outgoing_at_hit = seg->outgoing;
    res->hit_azimuth = seg->azimuth;
    res->t_emit = seg->time_valid ? seg->t_emit : 0.0;
    res->time_valid = seg->time_valid;
    return 1;
}
