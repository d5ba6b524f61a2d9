#!/bin/sh
# Pareto plot: frame time against the receiver rel_rmse (the headline error: over the pixels a
# light can reach, alvis_receiver_mask) for every configuration of the demo (video) and dynamic
# scenes, log axes, labelled points (sizes PLOT_A, PLOT_B; default 320x180, 640x360).
# Usage: plot.sh PARETO.DAT OUT.png [SUBTITLE]
# PARETO.DAT lines: scene size config median_ms recv_rel_rmse on_front recv_bias rel_rmse
# (tests/bench/bench.c; the last two are not plotted).
set -e
dat=$1
png=$2
sub=${3:-}
dir=$(dirname "$png")
tmp=$(mktemp "$dir/.pareto.XXXXXX")
sel() { awk -v s="$1" -v z="$2" '$1 == s && $2 == z' "$dat"; }
a=${PLOT_A:-320x180}
b=${PLOT_B:-640x360}
sel demo "$a" > "$tmp.a"
sel demo "$b" > "$tmp.b"
sel dynamic "$b" > "$tmp.c"
gnuplot <<GP
set terminal pngcairo size 1100,750 font ",10"
set output "$tmp"
set logscale xy
set xlabel "median frame time (ms)" noenhanced
set ylabel "receiver rel_rmse against the Embree reference (background and lights left out)" noenhanced
set title "alvis: frame time vs error (filled = on the Pareto front of its series)\n$sub" noenhanced
set key top right noenhanced
set grid
plot "$tmp.a" using 4:5 with points pt 6 ps 1.5 lc rgb "#1f77b4" title "demo $a", \
     "$tmp.a" using (\$6 > 0 ? \$4 : 1/0):5 with points pt 7 ps 1.5 lc rgb "#1f77b4" notitle, \
     "$tmp.a" using 4:5:3 with labels offset 0.8,0.6 left font ",8" tc rgb "#1f77b4" noenhanced notitle, \
     "$tmp.b" using 4:5 with points pt 4 ps 1.5 lc rgb "#d62728" title "demo $b", \
     "$tmp.b" using (\$6 > 0 ? \$4 : 1/0):5 with points pt 5 ps 1.5 lc rgb "#d62728" notitle, \
     "$tmp.b" using 4:5:3 with labels offset 0.8,-0.6 left font ",8" tc rgb "#d62728" noenhanced notitle, \
     "$tmp.c" using 4:5 with points pt 8 ps 1.5 lc rgb "#2ca02c" title "dynamic $b", \
     "$tmp.c" using (\$6 > 0 ? \$4 : 1/0):5 with points pt 9 ps 1.5 lc rgb "#2ca02c" notitle, \
     "$tmp.c" using 4:5:3 with labels offset -0.8,0.6 right font ",8" tc rgb "#2ca02c" noenhanced notitle
GP
rm -f "$tmp.a" "$tmp.b" "$tmp.c"
mv "$tmp" "$png"
