#!/bin/sh
# make bench: run time against error of the GLES renderer's configurations (this machine's
# driver, EGL surfaceless on llvmpipe here), against the Embree reference, in one process.
# Writes tests/bench/results.md and tests/bench/pareto.png; references are cached in
# BUILD/bench/ref_*.pfm (delete them to re-render). Usage: run.sh BUILD [extra bench options]
# BENCH_OUT overrides the report path, BENCH_PNG the plot's.
set -e
build=${1:-build}
[ $# -gt 0 ] && shift
out=${BENCH_OUT:-tests/bench/results.md}
png=${BENCH_PNG:-tests/bench/pareto.png}
mkdir -p "$build/bench/scenes"
# the high-polygon scenes (over 5 MB at 116 slices: generated here, not committed)
for s in 28 58 116; do
  [ -f "$build/bench/scenes/highpoly_$s.gltf" ] ||
    "$build/data/mkscene" --highpoly "$build/bench/scenes" "$s" >/dev/null
done
echo "make bench: this takes about 35 minutes on 2 cores (references cached; over an hour without); progress on stderr"
"$build/tests/bench/bench" --cache "$build/bench" --highpoly-dir "$build/bench/scenes" \
  --ref-strata 32 --ref-passes 8 --warmup 1 --frames 3 --out "$out" "$@"
# (the later bench runs write their own pareto.dat into the cache: the plot's is this one's)
cp "$build/bench/pareto.dat" "$build/bench/pareto_main.dat"
# moving scenes (issue 14): static with a playing video, moving objects (incremental against a
# full re-march), an orbiting camera, and the flicker of each; appended to the report
"$build/tests/bench/bench_motion" --cache "$build/bench" --ref-strata 16 --ref-passes 4 \
  --warmup 1 --frames 4 --out "$out"
# per-frame stalls (issue 16): a video frame's readback against the GPU powers, and the longest
# frame across the coarse classification, inline against the worker thread; appended as text
{ printf '\n## Per-frame stalls (tests/bench/measure_frame_stalls 24 640 360 12)\n\n```\n'
  "$build/tests/bench/measure_frame_stalls" 24 640 360 12
  printf '```\n'; } >> "$out"
# the memory column (issue 18): GPU bytes, bytes a pixel and peak RSS per configuration and
# size, an `alvis render` child each (demo lit by its video), appended to the report
"$build/tests/bench/bench_memory" --alvis "$build/alvis" --tmp "$build/bench" --append \
  --sizes "${BENCH_MEMORY_SIZES:-640x360,1280x720,1920x1080}" --out "$out"
# the multiresolution gather of the core CPU renderer (issue 14 item 3): off
# against levels 1..3, interleaved, against its own reference of the still demo (cached)
mref="$build/bench/multires_demo_320x180"
[ -f "$mref.pfm" ] && [ -f "$mref.mask.pfm" ] ||
  "$build/alvis" reference data/scenes/demo.gltf --size 320x180 --spp 8 --strata 32 \
    --out "$mref.pfm" --mask-out "$mref.mask.pfm" >/dev/null
{ printf '\n## Multiresolution gather, core CPU renderer (tests/bench/bench_multires, demo 320x180, default)\n\n```\n'
  "$build/tests/bench/bench_multires" data/scenes/demo.gltf "$mref.pfm" "$mref.mask.pfm" 3
  printf '```\n'; } >> "$out"
# ... and on the GLES renderer (gles/pass_multires.c): multires 0..2, full frames interleaved
{ printf '\n## Multiresolution gather, GLES (tests/bench/bench_multires --gles, demo 320x180, default)\n\n```\n'
  "$build/tests/bench/bench_multires" --gles data/scenes/demo.gltf "$mref.pfm" "$mref.mask.pfm" 5 2
  printf '```\n'; } >> "$out"
# the surface rule (issue 15 item 2): thin voxels (the presets) against the conservative rule
# of before, interleaved in one run on the demo; the report's tables appended
"$build/tests/bench/bench" --cache "$build/bench" --sizes 320x180,640x360 --scenes demo \
  --configs default-conservative,default,high-conservative,high --ref-strata 32 --ref-passes 8 \
  --warmup 1 --frames 3 --no-skiprows --no-scaling --out "$build/bench/voxel_rule.md" >/dev/null
{ printf '\n## Voxel surface rule: thin (the presets) against conservative (tests/bench/bench --configs default-conservative,default,high-conservative,high)\n\n'
  awk '/^### /{on=1} /^## /{on=0} on' "$build/bench/voxel_rule.md"; } >> "$out"
# the inset (issue 15 item 2): closed meshes voxelized half a cell inside their surface (the
# presets) against at their surface, interleaved, on the scenes with closed occluders and the
# large one
"$build/tests/bench/bench" --cache "$build/bench" --sizes 320x180,640x360 \
  --scenes demo,dynamic,lobby,wall,box_shadow,hall \
  --configs default-noinset,default,high-noinset,high --ref-strata 32 --ref-passes 8 \
  --warmup 1 --frames 3 --no-skiprows --no-scaling --out "$build/bench/inset.md" >/dev/null
{ printf '\n## Voxel inset: closed meshes half a cell inside their surface (the presets) against at it (tests/bench/bench --configs default-noinset,default,high-noinset,high)\n\n'
  awk '/^### /{on=1} /^## /{on=0} on' "$build/bench/inset.md"; } >> "$out"
# a large scene (issue 15): the demo's view in a scene three times as wide (demo_hall: the floor
# runs on to 24 m outside the walls), so the voxel cell is three times the demo's
"$build/tests/bench/bench" --cache "$build/bench" --sizes 320x180 --scenes demo,hall \
  --configs default,high --ref-strata 32 --ref-passes 8 --warmup 1 --frames 3 --no-skiprows \
  --no-scaling --out "$build/bench/hall.md" >/dev/null
{ printf '\n## Large scene: the demo against demo_hall, its view in a scene three times as wide (tests/bench/bench --scenes demo,hall)\n\n'
  awk '/^### /{on=1} /^## /{on=0} on' "$build/bench/hall.md"; } >> "$out"
# the coarse classification (core/coarse_classify.c): today's pyramid descent against the flat loop of
# before (tests/unit/coarse_old.h), alternating, the same classes required
{ printf '\n## Coarse classification (tests/bench/bench_coarse data/scenes/demo.gltf 1 128 256 512)\n\n```\n'
  "$build/tests/bench/bench_coarse" data/scenes/demo.gltf 1 128 256 512
  printf '```\n'; } >> "$out"
sh tests/bench/plot.sh "$build/bench/pareto_main.dat" "$png" "$(sed -n 's/^- Driver: //p' "$out")"
echo "make bench: wrote $out and $png"
