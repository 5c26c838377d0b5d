/*
 * test_aov_table.c - the channel table (src/aov/aov_table.h): every row complete, names unique,
 * groups consistent with output.aovs, and the channel list (names, units, order, groups) that
 * the EXR files and their readers rely on, frozen here.
 */
#include "aov/aov_table.h"

#include <string.h>

#include "check.h"

/* The EXR contract: the channels in buffer order, their units and groups. */
static const struct {
    const char *channel, *unit, *group;
} frozen[] = {
    {"physics.rmin", "M", "rmin"},         {"physics.redshift", "1", "redshift"},
    {"physics.doppler", "1", "doppler"},   {"physics.hit", "-", "hit"},
    {"physics.order", "-", "order"},       {"physics.rhit", "M", "rhit"},
    {"impact.X", "M", "impact"},           {"impact.Y", "M", "impact"},
    {"stmap.R", "1", "stmap"},             {"stmap.G", "1", "stmap"},
    {"physics.time", "M", "time"},
};

static int filled(const char *s)
{
    return s && s[0] != '\0';
}

static void test_rows_complete_and_unique(void)
{
    unsigned all = 0;
    for (int i = 0; i < UMB_CH_COUNT; i++) {
        const umb_aov_info *a = &umb_aov_table[i];
        CHECK(filled(a->group) && filled(a->channel) && filled(a->unit) && filled(a->definition));
        /* one line for the EXR header's umbra:ch:* attribute and the --channels table */
        CHECK(!strchr(a->definition, '\n') && !strchr(a->definition, '|'));
        CHECK(a->error_reported == 0 || a->error_reported == 1);
        CHECK(a->bit != 0 && (a->bit & (a->bit - 1)) == 0 && (a->bit & ~UMB_AOV_ALL) == 0);
        CHECK(umb_aov_bit_from_name(a->group) == a->bit);
        CHECK(umb_aov_channel_index(a->channel) == i);
        all |= a->bit;
        for (int j = 0; j < i; j++) {
            CHECK(strcmp(umb_aov_table[j].channel, a->channel) != 0);
            /* a group's channels are adjacent, so that its bit selects one run of rows */
            if (umb_aov_table[j].bit == a->bit)
                CHECK(umb_aov_table[i - 1].bit == a->bit);
        }
    }
    CHECK(all == UMB_AOV_ALL); /* every group owns at least one channel */
}

static void test_groups(void)
{
    /* The names in table order, each once, each the name of its own bit. */
    int next = 0;
    for (int i = 0; i < UMB_CH_COUNT; i++)
        if (i == 0 || umb_aov_table[i].bit != umb_aov_table[i - 1].bit) {
            CHECK(next < UMB_AOV_GROUP_COUNT &&
                  strcmp(umb_aov_group_names[next], umb_aov_table[i].group) == 0);
            CHECK(umb_aov_table[i].bit == 1u << next);
            next++;
        }
    CHECK(next == UMB_AOV_GROUP_COUNT);
    CHECK(umb_aov_bit_from_name("colour") == 0 && umb_aov_bit_from_name("") == 0);
    CHECK(umb_aov_bit_from_name("physics.rmin") == 0); /* a channel is not a group */
    CHECK(umb_aov_channel_index("rmin") == -1 && umb_aov_channel_index(NULL) == -1);
    CHECK(UMB_AOV_TIME == 1u << 8 && UMB_AOV_ALL == 0x1FFu);
}

static void test_frozen_list(void)
{
    CHECK(sizeof frozen / sizeof frozen[0] == UMB_CH_COUNT);
    for (int i = 0; i < UMB_CH_COUNT; i++) {
        const umb_aov_info *a = &umb_aov_table[i];
        if (strcmp(a->channel, frozen[i].channel) || strcmp(a->unit, frozen[i].unit) ||
            strcmp(a->group, frozen[i].group)) {
            fprintf(stderr, "row %d: %s [%s] in %s, want %s [%s] in %s\n", i, a->channel, a->unit,
                    a->group, frozen[i].channel, frozen[i].unit, frozen[i].group);
            check_failures++;
        }
    }
    CHECK(UMB_CH_RMIN == 0 && UMB_CH_HIT == 3 && UMB_CH_IMPACT_X == 6 && UMB_CH_TIME == 10);
    /* hit is a class and impact comes from the camera: not in the error estimate's report */
    for (int i = 0; i < UMB_CH_COUNT; i++)
        CHECK(umb_aov_table[i].error_reported ==
              (i != UMB_CH_HIT && i != UMB_CH_IMPACT_X && i != UMB_CH_IMPACT_Y));
}

int main(void)
{
    test_rows_complete_and_unique();
    test_groups();
    test_frozen_list();
    CHECK_DONE();
}
