/* false_colour.c - data channel -> colormap picture (see false_colour.h). */
#include "tonemap/false_colour.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

const float UMB_NO_VALUE_RGB[3] = {0.12f, 0.12f, 0.12f};

static int has_value(const float *data, const float *hit, size_t i,
                     const umb_channel_style *style)
{
    if (!isfinite(data[i]))
        return 0;
    if (style->valid_hit >= 0 && hit)
        return hit[i] == (float)style->valid_hit;
    if (style->valid_hit >= 0 && style->zero_is_none)
        return data[i] != 0.0f;
    return 1;
}

int umb_false_colour_plan(const float *data, const float *hit, size_t n,
                          const umb_channel_style *style, const char *colormap,
                          const double *range, umb_false_colour_info *info, char *err,
                          size_t errlen)
{
    memset(info, 0, sizeof *info);
    const char *name = colormap ? colormap : style->colormap;
    info->cmap = umb_colormap_find(name, &info->reversed);
    if (!info->cmap) {
        char known[256] = "";
        for (int i = 0; i < umb_colormap_count(); i++) {
            size_t k = strlen(known);
            snprintf(known + k, sizeof known - k, "%s%s", i ? ", " : "",
                     umb_colormap_at(i)->name);
        }
        snprintf(err, errlen, "unknown colormap \"%s\" (known: %s; \"_r\" reverses)", name,
                 known);
        return -1;
    }
    info->classes = umb_channel_classes(style->channel);
    snprintf(info->cmap_name, sizeof info->cmap_name, "%s%s", info->cmap->name,
             info->reversed ? "_r" : "");
    if (style->valid_hit >= 0 && hit)
        snprintf(info->no_value, sizeof info->no_value, "physics.hit != %d", style->valid_hit);
    else if (style->valid_hit >= 0 && style->zero_is_none)
        snprintf(info->no_value, sizeof info->no_value, "value == 0");

    double lo = INFINITY, hi = -INFINITY, far = 0.0;
    for (size_t i = 0; i < n; i++) {
        if (!has_value(data, hit, i, style))
            continue;
        info->valid++;
        double v = data[i];
        lo = v < lo ? v : lo;
        hi = v > hi ? v : hi;
        double d = fabs(v - style->a);
        far = d > far ? d : far;
    }
    if (range) {
        info->lo = range[0];
        info->hi = range[1];
    } else if (style->rule == UMB_RANGE_FIXED) {
        info->lo = style->a;
        info->hi = style->b;
    } else if (!info->valid) {
        info->lo = style->rule == UMB_RANGE_SYMMETRIC ? style->a - 1.0 : 0.0;
        info->hi = style->rule == UMB_RANGE_SYMMETRIC ? style->a + 1.0 : 1.0;
    } else if (style->rule == UMB_RANGE_SYMMETRIC) {
        /* Symmetric so that the centre value gets the map's neutral middle colour. */
        if (!(far > 0.0))
            far = 1e-6 * (fabs(style->a) > 0.0 ? fabs(style->a) : 1.0);
        info->lo = style->a - far;
        info->hi = style->a + far;
    } else {
        info->lo = lo;
        info->hi = hi;
        if (!(hi > lo)) { /* a constant channel: put its value in the middle */
            double w = fabs(lo) > 0.0 ? 0.5 * fabs(lo) : 0.5;
            info->lo = lo - w;
            info->hi = lo + w;
        }
    }
    return 0;
}

void umb_false_colour_of(const umb_false_colour_info *info, double v, float rgb[3])
{
    double t = (v - info->lo) / (info->hi - info->lo);
    if (info->reversed)
        t = 1.0 - t;
    umb_colormap_eval(info->cmap, t, rgb);
}

int umb_false_colour_draw(const float *data, const float *hit, int width, int height,
                          const umb_channel_style *style, const umb_false_colour_info *info,
                          umb_picture *out)
{
    if (umb_picture_alloc(out, width, height, NULL) != 0)
        return -1;
    size_t n = (size_t)width * (size_t)height;
    for (size_t i = 0; i < n; i++) {
        float *p = out->px + 3 * i;
        if (has_value(data, hit, i, style))
            umb_false_colour_of(info, data[i], p);
        else
            memcpy(p, UMB_NO_VALUE_RGB, sizeof UMB_NO_VALUE_RGB);
    }
    return 0;
}
