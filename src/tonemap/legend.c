/* legend.c - colour bar with its range (see legend.h). */
#include "tonemap/legend.h"

#include <stdio.h>

#include "tonemap/bridge.h"
#include "tonemap/label.h"

const float UMB_SHEET_BACKGROUND[3] = {0.07f, 0.07f, 0.07f};
const float UMB_SHEET_TEXT[3] = {0.92f, 0.92f, 0.92f};

#define BAR_MARGIN 6
#define BAR_TOP 4
#define BAR_HEIGHT 10
#define TEXT_SIZE 12

void umb_legend_number(char *buf, size_t len, double v)
{
    snprintf(buf, len, "%.4g", v == 0.0 ? 0.0 : v); /* no "-0" */
}

/* One swatch per class code k (the colour of value k), its "k name" centred under it, or just
 * k where the names do not fit. */
static int draw_classes(umb_picture *p, int bx, int y, int bw, const umb_false_colour_info *info,
                        char *err, size_t errlen)
{
    int n = 0;
    while (info->classes[n])
        n++;
    const int gap = 2, sw = (bw - (n - 1) * gap) / n;
    if (sw < 1)
        return 0;
    char text[64], why[256];
    int names = 1, tw = 0, dummy = 0;
    for (int k = 0; k < n && names; k++) {
        snprintf(text, sizeof text, "%d %s", k, info->classes[k]);
        if (umb_oiio_text_size(text, TEXT_SIZE, umb_label_font(), &tw, &dummy, why, sizeof why))
            tw = sw; /* umb_label reports a missing font below */
        names = tw <= sw - 2;
    }
    const int ty = y + BAR_TOP + BAR_HEIGHT + 4;
    for (int k = 0; k < n; k++) {
        float rgb[3];
        umb_false_colour_of(info, (double)k, rgb);
        const int sx = bx + k * (sw + gap);
        umb_picture_fill(p, sx, y + BAR_TOP, sw, BAR_HEIGHT, rgb);
        if (names)
            snprintf(text, sizeof text, "%d %s", k, info->classes[k]);
        else
            snprintf(text, sizeof text, "%d", k);
        if (umb_label(p, sx + sw / 2, ty, TEXT_SIZE, UMB_ALIGN_CENTRE, text, UMB_SHEET_TEXT, err,
                      errlen))
            return -1;
    }
    return 0;
}

int umb_legend_draw(umb_picture *p, int x, int y, int w, const umb_false_colour_info *info,
                    const char *title, char *err, size_t errlen)
{
    umb_picture_fill(p, x, y, w, UMB_LEGEND_HEIGHT, UMB_SHEET_BACKGROUND);
    int bx = x + BAR_MARGIN, bw = w - 2 * BAR_MARGIN;
    if (bw < 2)
        return 0;
    if (info->classes)
        return draw_classes(p, bx, y, bw, info, err, errlen);
    for (int i = 0; i < bw; i++) {
        /* pixel centres: the bar's ends are the range's ends to within half a pixel */
        double v = info->lo + (info->hi - info->lo) * ((double)i + 0.5) / (double)bw;
        float rgb[3];
        umb_false_colour_of(info, v, rgb);
        umb_picture_fill(p, bx + i, y + BAR_TOP, 1, BAR_HEIGHT, rgb);
    }
    char lo[32], hi[32];
    umb_legend_number(lo, sizeof lo, info->lo);
    umb_legend_number(hi, sizeof hi, info->hi);
    int ty = y + BAR_TOP + BAR_HEIGHT + 4;
    if (umb_label(p, bx, ty, TEXT_SIZE, UMB_ALIGN_LEFT, lo, UMB_SHEET_TEXT, err, errlen) ||
        umb_label(p, bx + bw, ty, TEXT_SIZE, UMB_ALIGN_RIGHT, hi, UMB_SHEET_TEXT, err, errlen))
        return -1;
    if (title && umb_label(p, bx + bw / 2, ty, TEXT_SIZE, UMB_ALIGN_CENTRE, title,
                           UMB_SHEET_TEXT, err, errlen))
        return -1;
    return 0;
}
