#!/usr/bin/env bash
# validation/plot.sh - the work-precision plot from the CSV that umbra-validate writes.
#
#   bash validation/plot.sh [CSV] [PNG]
#
# Defaults: out/validation/work-precision.csv (umbra-validate's default output, under the
# working directory) -> out/validation/work-precision.png. The committed plot is regenerated
# only when both are named:
#   bash validation/plot.sh validation/results/work-precision.csv docs/work-precision.png
#
# Four log-log panels, error against the time per ray (microseconds, one thread): disk-hit
# radius, redshift g, escape direction and the conserved-quantity drift; one curve per method
# (max solid, median dashed), seed as one point, the analytic solution (the reference, error 0)
# as a vertical line at its run time. Kerr (umbra-validate's "kerr" rows: umb_kerr_trace, dopri5,
# spins 0.5, 0.9, 0.998, 0.9999, -0.9) is one more curve on the same axes, its errors measured
# against the Kerr closed form (umb_kx_trace), drawn as a second vertical line at its run time.
# The x axis is per ray because the Schwarzschild and Kerr ray sets need not have the same size.
#
# Needs gnuplot with the pngcairo terminal (Debian 12: apt-get install gnuplot-nox). It is a
# documentation tool only: nothing in the build or the tests calls it. gnuplot because it is one
# Debian package with no runtime of its own to set up (no Python stack), reads the CSV directly
# and writes an antialiased PNG headless.
set -euo pipefail
csv=${1:-out/validation/work-precision.csv}
png=${2:-$(dirname "$csv")/work-precision.png}
command -v gnuplot >/dev/null || {
  echo "plot.sh: gnuplot not found (Debian: apt-get install gnuplot-nox)" >&2
  exit 1
}
[ -f "$csv" ] || { echo "plot.sh: no $csv (run umbra-validate first)" >&2; exit 1; }
# The analytic row's time and the ray count, for the reference line and the axis label.
t_an=$(awk -F, '$1=="rays" && $2=="analytic" {print $6}' "$csv")
nrays=$(awk -F, '$1=="rays" && $2=="analytic" {print $4}' "$csv")
[ -n "$t_an" ] || { echo "plot.sh: no analytic row in $csv" >&2; exit 1; }
# Kerr rows are optional (umbra-validate --no-kerr writes none).
nkerr=$(awk -F, '$1=="kerr" && $2=="dopri5" {n=$4} END {print n}' "$csv")
t_kx=$(awk -F, '$1=="kerr" && $2=="analytic" {print $6}' "$csv")
if [ -n "$nkerr" ]; then
  xlab="microseconds per ray (one thread; $nrays Schwarzschild rays, $nkerr Kerr rays)"
else
  xlab="microseconds per ray (one thread; $nrays rays)"
fi
mkdir -p "$(dirname "$png")"

gnuplot <<EOF
set terminal pngcairo size 1400,1000 enhanced font 'DejaVu Sans,11'
set output '$png'
set datafile separator ','
set logscale xy
set format y '10^{%L}'
set grid xtics ytics mxtics mytics lc rgb '#dddddd'
set key bottom left font ',9' box opaque
set xlabel '$xlab'
is(set, m) = (strcol(1) eq set && strcol(2) eq m)
pos(v) = v > 0 ? v : NaN
set style line 1 lc rgb '#1f77b4' lw 2 pt 7 ps 1.1
set style line 2 lc rgb '#d62728' lw 2 pt 5 ps 1.1
set style line 3 lc rgb '#2ca02c' lw 2 pt 9 ps 2.0
set style line 4 lc rgb '#555555' lw 2 dt 2
set style line 5 lc rgb '#9467bd' lw 2 pt 11 ps 1.1
set multiplot layout 2,2 title "umbra work-precision. Schwarzschild: error against the closed form (rk4 steps 0.2 .. 0.005 rad, dopri5 tolerances 1e-3 .. 1e-12).\\nKerr, spins 0.5, 0.9, 0.998, 0.9999, -0.9: the Kerr tracer (dopri5, tolerances 1e-4 .. 1e-13) against the Kerr closed form" font ',13'
set arrow 1 from $t_an, graph 0 to $t_an, graph 1 nohead ls 4
set label 1 'analytic (reference)' at $t_an, graph 0.95 offset 0.5,0 font ',9' tc rgb '#555555'
$( [ -n "$t_kx" ] && printf "set arrow 2 from %s, graph 0 to %s, graph 1 nohead lc rgb '#9467bd' lw 2 dt 2\nset label 2 'Kerr closed form (reference)' at %s, graph 0.89 offset 0.5,0 font ',9' tc rgb '#9467bd'" "$t_kx" "$t_kx" "$t_kx")

set title 'disk-hit radius |r_{hit} - exact| (M)'
set ylabel 'error (M)'
plot '$csv' using (is("rays","rk4") ? \$6 : NaN):(pos(\$10)) with linespoints ls 1 title 'rk4 max', \
     '' using (is("rays","rk4") ? \$6 : NaN):(pos(\$11)) with linespoints ls 1 dt 2 title 'rk4 median', \
     '' using (is("rays","dopri5") ? \$6 : NaN):(pos(\$10)) with linespoints ls 2 title 'dopri5 max', \
     '' using (is("rays","dopri5") ? \$6 : NaN):(pos(\$11)) with linespoints ls 2 dt 2 title 'dopri5 median', \
     '' using (is("rays","seed") ? \$6 : NaN):(pos(\$10)) with points ls 3 title 'seed (125 steps) max', \
     '' using (is("rays","seed") ? \$6 : NaN):(pos(\$11)) with points ls 3 pt 8 title 'seed median', \
     '' using (is("kerr","dopri5") ? \$6 : NaN):(pos(\$10)) with linespoints ls 5 title 'Kerr dopri5 max (vs closed form)', \
     '' using (is("kerr","dopri5") ? \$6 : NaN):(pos(\$11)) with linespoints ls 5 dt 2 title 'Kerr dopri5 median (vs closed form)'

set title 'redshift |g - exact|'
set ylabel 'error'
plot '$csv' using (is("rays","rk4") ? \$6 : NaN):(pos(\$12)) with linespoints ls 1 title 'rk4 max', \
     '' using (is("rays","rk4") ? \$6 : NaN):(pos(\$13)) with linespoints ls 1 dt 2 title 'rk4 median', \
     '' using (is("rays","dopri5") ? \$6 : NaN):(pos(\$12)) with linespoints ls 2 title 'dopri5 max', \
     '' using (is("rays","dopri5") ? \$6 : NaN):(pos(\$13)) with linespoints ls 2 dt 2 title 'dopri5 median', \
     '' using (is("rays","seed") ? \$6 : NaN):(pos(\$12)) with points ls 3 title 'seed max', \
     '' using (is("rays","seed") ? \$6 : NaN):(pos(\$13)) with points ls 3 pt 8 title 'seed median', \
     '' using (is("kerr","dopri5") ? \$6 : NaN):(pos(\$12)) with linespoints ls 5 title 'Kerr dopri5 max (vs closed form)', \
     '' using (is("kerr","dopri5") ? \$6 : NaN):(pos(\$13)) with linespoints ls 5 dt 2 title 'Kerr dopri5 median (vs closed form)'

set title 'escape direction (rad)'
set ylabel 'error (rad)'
plot '$csv' using (is("rays","rk4") ? \$6 : NaN):(pos(\$14)) with linespoints ls 1 title 'rk4 max', \
     '' using (is("rays","rk4") ? \$6 : NaN):(pos(\$15)) with linespoints ls 1 dt 2 title 'rk4 median', \
     '' using (is("rays","dopri5") ? \$6 : NaN):(pos(\$14)) with linespoints ls 2 title 'dopri5 max', \
     '' using (is("rays","dopri5") ? \$6 : NaN):(pos(\$15)) with linespoints ls 2 dt 2 title 'dopri5 median', \
     '' using (is("rays","seed") ? \$6 : NaN):(pos(\$14)) with points ls 3 title 'seed max', \
     '' using (is("rays","seed") ? \$6 : NaN):(pos(\$15)) with points ls 3 pt 8 title 'seed median', \
     '' using (is("kerr","dopri5") ? \$6 : NaN):(pos(\$14)) with linespoints ls 5 title 'Kerr dopri5 max (vs closed form)', \
     '' using (is("kerr","dopri5") ? \$6 : NaN):(pos(\$15)) with linespoints ls 5 dt 2 title 'Kerr dopri5 median (vs closed form)'

set title 'conserved-quantity drift, max: |b^2(u''^2 + u^2(1-2u)) - 1|; Kerr: relative residual'
set ylabel 'drift'
plot '$csv' using (is("rays","rk4") ? \$6 : NaN):(pos(\$16)) with linespoints ls 1 title 'rk4', \
     '' using (is("rays","dopri5") ? \$6 : NaN):(pos(\$16)) with linespoints ls 2 title 'dopri5', \
     '' using (is("rays","seed") ? \$6 : NaN):(pos(\$16)) with points ls 3 title 'seed', \
     '' using (is("rays","analytic") ? \$6 : NaN):(pos(\$16)) with points lc rgb '#555555' pt 13 ps 2 title 'analytic', \
     '' using (is("kerr","dopri5") ? \$6 : NaN):(pos(\$16)) with linespoints ls 5 title 'Kerr dopri5 (1e-4 .. 1e-13)'
unset multiplot
EOF
echo "wrote $png"
