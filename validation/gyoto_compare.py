#!/usr/bin/env python3
"""gyoto_compare.py - compares umbra's and Gyoto's shadow masks and redshift maps.

Used by validation/gyoto_crosscheck.sh; Python 3 standard library only (no numpy, no astropy).

  gyoto_compare.py SHADOW.fits DISK.fits UMBRA_SHADOW.txt UMBRA_DISK.txt N \
                   PIXEL_SHADOW PIXEL_DISK T_GYOTO T_UMBRA T_UMBRA_DOPRI5 \
                   LOOP_UMBRA LOOP_UMBRA_DOPRI5 REPORT.md

SHADOW.fits: Gyoto, an opaque sphere of radius 2.5 M at the centre, quantity Intensity: a ray
hits it exactly when it is captured (an escaping ray from outside r = 3 never goes below r = 3, a
captured one crosses every r < 3), so Intensity > 0 is the shadow.
DISK.fits: Gyoto ThinDisk, quantity Redshift (0 where the disk is missed).
UMBRA_*.txt: `umbra-exrcheck --pixel X Y ...` output for every pixel, row by row from the top.

  gyoto_compare.py kerr KERR.fits UMBRA_ANALYTIC.txt UMBRA_DOPRI5.txt N TIMES REPORT.md

The Kerr case (gyoto_crosscheck.sh kerr): KERR.fits is Gyoto's PageThorneDisk Redshift map; both
umbra maps are compared with it (disk-mask mismatches, NMSE of g over the whole map, 0 off the
disk). TIMES has one line a timed run, 'CODE THREADS RAYS USER_S SYS_S'; the report gives the
whole-process CPU per ray, (user + sys) / rays, and its ratio to Gyoto's at the same threads.

Gyoto's screen orientation (PALN, Argument, the direction of its axes) is not umbra's, so the
umbra images are matched to Gyoto's under the 8 symmetries of the square pixel grid, choosing
the one with the fewest disagreeing mask pixels; the report names it.
"""
import math
import struct
import sys


def read_fits(path):
    """Primary HDU of a Gyoto output: a (N, N, nq) cube of big-endian doubles, QUANT_k names."""
    data = open(path, "rb").read()
    pos, cards = 0, []
    while True:
        block = data[pos:pos + 2880]
        pos += 2880
        cs = [block[k:k + 80].decode("ascii", "replace") for k in range(0, 2880, 80)]
        cards += cs
        if any(c.rstrip() == "END" for c in cs):
            break
    kv = {}
    for c in cards:
        if c[8:10] == "= ":
            kv[c[:8].strip()] = c[10:].split("/")[0].strip().strip("'").strip()
    dims = [int(kv["NAXIS%d" % (a + 1)]) for a in range(int(kv["NAXIS"]))]
    n = 1
    for d in dims:
        n *= d
    vals = struct.unpack(">%dd" % n, data[pos:pos + 8 * n])
    nx, ny = dims[0], dims[1]
    nq = dims[2] if len(dims) > 2 else 1
    planes = {}
    for q in range(nq):
        name = kv.get("QUANT_%d" % (q + 1), "q%d" % q)
        planes[name] = [[vals[q * nx * ny + j * nx + i] for i in range(nx)] for j in range(ny)]
    return planes


def read_umbra(path, n, channel):
    """Values of one channel from exrcheck's --pixel output, as rows (top row first)."""
    vals = []
    for line in open(path):
        if line.startswith(channel + "="):
            vals.append(float(line.split("=", 1)[1]))
    if len(vals) != n * n:
        sys.exit("gyoto_compare: %s has %d values of %s, want %d" % (path, len(vals), channel, n * n))
    return [vals[j * n:(j + 1) * n] for j in range(n)]


def transforms(n):
    """The 8 symmetries of the grid, as (name, f(i, j) -> (i', j'))."""
    return [
        ("identity", lambda i, j: (i, j)),
        ("flip x", lambda i, j: (n - 1 - i, j)),
        ("flip y", lambda i, j: (i, n - 1 - j)),
        ("rotate 180", lambda i, j: (n - 1 - i, n - 1 - j)),
        ("transpose", lambda i, j: (j, i)),
        ("transpose + flip x", lambda i, j: (n - 1 - j, i)),
        ("transpose + flip y", lambda i, j: (j, n - 1 - i)),
        ("anti-transpose", lambda i, j: (n - 1 - j, n - 1 - i)),
    ]


def apply(img, f, n):
    out = [[0.0] * n for _ in range(n)]
    for j in range(n):
        for i in range(n):
            a, b = f(i, j)
            out[b][a] = img[j][i]
    return out


def kerr_main(argv):
    """The Kerr case: one Gyoto redshift map against umbra's analytic and dopri5 maps, and the
    whole-process CPU per ray of every timed run (TIMES: lines 'code threads rays user sys')."""
    if len(argv) != 7:
        sys.exit(__doc__)
    g_fits, u_analytic, u_dopri, times, report = argv[1], argv[2], argv[3], argv[5], argv[6]
    n = int(argv[4])
    g_red = read_fits(g_fits)["Redshift"]
    g_disk = [[1.0 if v > 0 else 0.0 for v in row] for row in g_red]

    def umbra_maps(path):
        hit = read_umbra(path, n, "physics.hit")
        red = read_umbra(path, n, "physics.redshift")
        m = [[1.0 if v == 1 else 0.0 for v in row] for row in hit]
        return m, [[red[j][i] if m[j][i] else 0.0 for i in range(n)] for j in range(n)]

    lines = ["| quantity | value |", "|---|---|", "| image | %d x %d pixels |" % (n, n)]
    for label, path in (("analytic", u_analytic), ("dopri5", u_dopri)):
        um, ur = umbra_maps(path)
        best = None
        for name, f in transforms(n):
            d = apply(um, f, n)
            score = sum(1 for j in range(n) for i in range(n) if d[j][i] != g_disk[j][i])
            if best is None or score < best[0]:
                best = (score, name, f)
        miss, tname, f = best
        um, ur = apply(um, f, n), apply(ur, f, n)
        num = den = 0.0
        diffs = []
        for j in range(n):
            for i in range(n):
                num += (ur[j][i] - g_red[j][i]) ** 2
                den += g_red[j][i] ** 2
                if um[j][i] and g_disk[j][i]:
                    diffs.append(abs(ur[j][i] - g_red[j][i]))
        diffs.sort()
        med = diffs[len(diffs) // 2] if diffs else float("nan")
        big = diffs[-1] if diffs else float("nan")
        lines += [
            "| umbra %s: orientation match | umbra image under `%s` |" % (label, tname),
            "| umbra %s: disk pixels that differ (hit in one map only) | %d of %d (%d on the disk in both) |"
            % (label, miss, n * n, len(diffs)),
            "| umbra %s: redshift g NMSE, whole map (0 off the disk) | %.3g |" % (label, num / den),
            "| umbra %s: redshift g median and largest difference on the disk | %.3g, %.3g |"
            % (label, med, big),
        ]
    runs = [ln.split() for ln in open(times) if ln.strip()]
    gyoto = {}
    for code, thr, rays, user, sys_ in runs:
        if code == "gyoto":
            gyoto[thr] = (float(user) + float(sys_)) / float(rays)
    for code, thr, rays, user, sys_ in runs:
        per = (float(user) + float(sys_)) / float(rays)
        ratio = " (Gyoto / this: %.0f x)" % (gyoto[thr] / per) if code != "gyoto" and thr in gyoto else ""
        lines.append("| CPU per ray, %s, %s thread%s (%s rays; user %s s, sys %s s) | %.4g us%s |"
                     % (code, thr, "" if thr == "1" else "s", rays, user, sys_, per * 1e6, ratio))
    text = "\n".join(lines) + "\n"
    open(report, "w").write(text)
    sys.stdout.write(text)


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "kerr":
        return kerr_main(sys.argv[1:])
    if len(sys.argv) != 14:
        sys.exit(__doc__)
    shadow_fits, disk_fits, u_shadow, u_disk = sys.argv[1:5]
    n = int(sys.argv[5])
    pix_s, pix_d = float(sys.argv[6]), float(sys.argv[7])
    t_gyoto, t_umbra, t_dopri, l_umbra, l_dopri = (float(x) for x in sys.argv[8:13])
    report = sys.argv[13]

    g_shadow = [[1.0 if v > 0 else 0.0 for v in row] for row in read_fits(shadow_fits)["Intensity"]]
    g_red = read_fits(disk_fits)["Redshift"]
    g_disk = [[1.0 if v > 0 else 0.0 for v in row] for row in g_red]
    u_hit_s = read_umbra(u_shadow, n, "physics.hit")
    u_hit_d = read_umbra(u_disk, n, "physics.hit")
    u_red = read_umbra(u_disk, n, "physics.redshift")
    u_shadow_m = [[1.0 if v == 2 else 0.0 for v in row] for row in u_hit_s]
    u_disk_m = [[1.0 if v == 1 else 0.0 for v in row] for row in u_hit_d]
    u_red = [[u_red[j][i] if u_disk_m[j][i] else 0.0 for i in range(n)] for j in range(n)]

    def mismatch(a, b):
        return sum(1 for j in range(n) for i in range(n) if a[j][i] != b[j][i])

    best = None
    for name, f in transforms(n):
        s = apply(u_shadow_m, f, n)
        d = apply(u_disk_m, f, n)
        score = mismatch(s, g_shadow) + mismatch(d, g_disk)
        if best is None or score < best[0]:
            best = (score, name, f)
    _, tname, f = best
    us, ud, ur = apply(u_shadow_m, f, n), apply(u_disk_m, f, n), apply(u_red, f, n)

    def nmse(a, b, mask=None):
        num = den = 0.0
        for j in range(n):
            for i in range(n):
                if mask is None or mask[j][i]:
                    num += (a[j][i] - b[j][i]) ** 2
                    den += b[j][i] ** 2
        return num / den if den > 0 else float("nan")

    shadow_diff = mismatch(us, g_shadow)
    shadow_nmse = nmse(us, g_shadow)
    area_u = sum(map(sum, us)) * pix_s ** 2
    area_g = sum(map(sum, g_shadow)) * pix_s ** 2
    both = [[1 if ud[j][i] and g_disk[j][i] else 0 for i in range(n)] for j in range(n)]
    nboth = sum(map(sum, both))
    disk_diff = mismatch(ud, g_disk)
    red_nmse_both = nmse(ur, g_red, both)
    red_nmse_all = nmse(ur, g_red)
    red_max = max((abs(ur[j][i] - g_red[j][i]) for j in range(n) for i in range(n) if both[j][i]),
                  default=float("nan"))
    red_max_all = max(abs(ur[j][i] - g_red[j][i]) for j in range(n) for i in range(n))
    common = sorted(abs(ur[j][i] - g_red[j][i]) for j in range(n) for i in range(n) if both[j][i])
    red_median = common[len(common) // 2] if common else float("nan")
    red_p99 = common[min(len(common) - 1, int(0.99 * len(common)))] if common else float("nan")

    lines = [
        "| quantity | value |",
        "|---|---|",
        "| image | %d x %d pixels; shadow %.4g M/pixel, disk %.4g M/pixel |" % (n, n, pix_s, pix_d),
        "| orientation match | umbra image under `%s` |" % tname,
        "| shadow mask: pixels that differ | %d of %d |" % (shadow_diff, n * n),
        "| shadow mask: NMSE | %.3g |" % shadow_nmse,
        "| shadow area-equivalent radius (umbra, Gyoto, exact sqrt 27) | %.4f, %.4f, %.4f M |"
        % (math.sqrt(area_u / math.pi), math.sqrt(area_g / math.pi), math.sqrt(27.0)),
        "| disk mask: pixels that differ | %d of %d |" % (disk_diff, n * n),
        "| redshift g, pixels on the disk in both | %d |" % nboth,
        "| redshift g: NMSE over those pixels | %.3g |" % red_nmse_both,
        "| redshift g: largest difference over those pixels | %.3g |" % red_max,
        "| redshift g: median and 99th-percentile difference over those pixels | %.3g, %.3g |"
        % (red_median, red_p99),
        "| redshift g: NMSE, whole map (0 off the disk) | %.3g |" % red_nmse_all,
        "| redshift g: largest difference, whole map | %.3g |" % red_max_all,
        "| run time, wall clock: Gyoto / umbra analytic | %.4g s / %.4g s = %.0f x |"
        % (t_gyoto, t_umbra, t_gyoto / t_umbra),
        "| run time, wall clock: Gyoto / umbra dopri5 (scene default tolerance) | %.4g s / %.4g s = %.0f x |"
        % (t_gyoto, t_dopri, t_gyoto / t_dopri),
        "| run time, Gyoto wall clock / umbra render loops, analytic | %.4g s / %.4g s = %.0f x |"
        % (t_gyoto, l_umbra, t_gyoto / l_umbra),
        "| run time, Gyoto wall clock / umbra render loops, dopri5 (scene default tolerance) | %.4g s / %.4g s = %.0f x |"
        % (t_gyoto, l_dopri, t_gyoto / l_dopri),
    ]
    text = "\n".join(lines) + "\n"
    open(report, "w").write(text)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
