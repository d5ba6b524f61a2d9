#!/bin/sh
# The benchmark on a machine with an NVIDIA GPU (EGL device platform, ALVIS_CONTEXT_EGL_DEVICE):
# a smaller configuration set, 1280x720 included, in under 5 minutes (the references run on the
# CPU cores through Embree; 4 passes of 16 x 16 strata). Writes tests/bench/results-gpu.md and
# tests/bench/pareto-gpu.png. Usage, from the repository root: sh tests/bench/gpu.sh [BUILD]
# (builds what it needs first; the Debian packages of the Makefile must be installed).
set -e
build=${1:-build}
jobs=$(nproc 2>/dev/null || echo 4)
make -j"$jobs" BUILD="$build" _all "$build/tests/bench/bench" >/dev/null
if command -v nvidia-smi >/dev/null 2>&1; then
  gpu=$(nvidia-smi --query-gpu=name,driver_version --format=csv,noheader | head -1)
  echo "gpu.sh: $gpu"
fi
mkdir -p "$build/bench-gpu/scenes"
for s in 28 58 116; do
  [ -f "$build/bench-gpu/scenes/highpoly_$s.gltf" ] ||
    "$build/data/mkscene" --highpoly "$build/bench-gpu/scenes" "$s" >/dev/null
done
timeout 290 "$build/tests/bench/bench" --context device --cache "$build/bench-gpu" \
  --highpoly-dir "$build/bench-gpu/scenes" --title "alvis benchmark (NVIDIA, EGL device)" \
  --sizes 640x360,1280x720 --configs brute,paper,fast,default,high,unshadowed \
  --scenes demo,dynamic,highpoly,box_shadow --ref-strata 16 --ref-passes 4 \
  --warmup 3 --frames 9 --out tests/bench/results-gpu.md
PLOT_A=640x360 PLOT_B=1280x720 sh tests/bench/plot.sh "$build/bench-gpu/pareto.dat" tests/bench/pareto-gpu.png \
  "$(sed -n 's/^- Driver: //p' tests/bench/results-gpu.md)"
echo "gpu.sh: wrote tests/bench/results-gpu.md and tests/bench/pareto-gpu.png"
