/*
 * channel_style.c - the false-colour defaults of umbra's data channels (see channel_style.h).
 * The styles are the STYLE column of the channel table (src/aov/aov_table.h), expanded here in
 * its order, so every channel has one; definitions: the header's umbra:ch:<name> attributes.
 */
#include "tonemap/channel_style.h"

#include <stddef.h>

#include "aov/aov_table.h"

/* physics.hit classes: 0 sky, 1 disk, 2 horizon, 3 unresolved; ANY: every pixel has a value. */
#define VALID_ANY -1
#define VALID_SKY 0
#define VALID_DISK 1

#define STYLE_(cmap, rule, a, b, valid, zero_is_none) \
    cmap, UMB_RANGE_##rule, a, b, VALID_##valid, zero_is_none
static const umb_channel_style styles[] = {
#define ROW_(id, group, channel, unit, err, style, definition) \
    [UMB_CH_##id] = {channel, STYLE_ style},
    UMB_AOV_CHANNELS(ROW_)
#undef ROW_
};
#undef STYLE_
_Static_assert(sizeof styles / sizeof styles[0] == UMB_CH_COUNT, "one style per channel");

static const umb_channel_style fallback = {NULL, "viridis", UMB_RANGE_AUTO, 0, 0, -1, 0};

const umb_channel_style *umb_channel_style_for(const char *channel)
{
    const int i = umb_aov_channel_index(channel);
    return i >= 0 ? &styles[i] : &fallback;
}

const char *const *umb_channel_classes(const char *channel)
{
    /* as the channel table's definition of physics.hit names its codes */
    static const char *const hit[] = {"sky", "disk", "horizon", "unresolved", NULL};
    return channel && umb_aov_channel_index(channel) == UMB_CH_HIT ? hit : NULL;
}

const char *const *umb_channel_style_order(int *n)
{
    static const char *const order[UMB_CH_COUNT] = {
#define NAME_(id, group, channel, unit, err, style, definition) [UMB_CH_##id] = channel,
        UMB_AOV_CHANNELS(NAME_)
#undef NAME_
    };
    *n = UMB_CH_COUNT;
    return order;
}
