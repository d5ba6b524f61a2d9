#!/bin/sh
# make demo: the demo scene lit by the shipped test video, on the GLES backend (EGL, headless),
# to out/demo.mp4 plus a contact sheet out/demo.png of four frames; then the animated room
# (data/scenes/demo_anim.gltf: the ball rolls across the floor and back while a box slides, a
# 4 s loop) to out/demo_anim.mp4 and out/demo_anim.png, so the shadows move. Usage: demo.sh BUILD
set -e
build=${1:-build}
alvis="$build/alvis"
scene=data/scenes/demo.gltf
video=data/video/demo.mp4
size=${DEMO_SIZE:-320x180}
mkdir -p out out/demo_frames
echo "make demo: rendering $scene lit by $video at $size (GLES through EGL) ..."
start=$(date +%s)
"$alvis" render "$scene" --light "$video" --size "$size" --out out/demo.mp4 --stats
end=$(date +%s)
# four frames across the clip for the contact sheet (exact frames by index)
for k in 0 36 84 120; do
  "$alvis" render "$scene" --light "$video" --size "$size" --frames "$k:$((k + 1))" \
    --out out/demo_frames/%04d.pfm --quiet
done
"$alvis" montage out/demo.png out/demo_frames/0000.pfm out/demo_frames/0036.pfm \
  out/demo_frames/0084.pfm out/demo_frames/0120.pfm --columns 2
echo "make demo: wrote out/demo.mp4 (the clip) and out/demo.png (frames 0, 36, 84, 120)"
echo "make demo: the clip took $((end - start)) s"

# The animated room: one 4 s loop at 12 fps with the fast preset (every frame moves geometry,
# so nothing is cached: the default preset costs about 5x as much here).
anim=data/scenes/demo_anim.gltf
echo "make demo: rendering $anim (a rolling ball and a sliding box) at $size ..."
start=$(date +%s)
"$alvis" render "$anim" --light "$video" --size "$size" --fps 12 --frames 0:48 --quality fast \
  --out out/demo_anim.mp4 --stats
end=$(date +%s)
mkdir -p out/demo_anim_frames
for k in 0 12 24 42; do
  "$alvis" render "$anim" --light "$video" --size "$size" --fps 12 --frames "$k:$((k + 1))" \
    --quality fast --out out/demo_anim_frames/%04d.pfm --quiet
done
"$alvis" montage out/demo_anim.png out/demo_anim_frames/0000.pfm out/demo_anim_frames/0012.pfm \
  out/demo_anim_frames/0024.pfm out/demo_anim_frames/0042.pfm --columns 2
echo "make demo: wrote out/demo_anim.mp4 and out/demo_anim.png (t = 0, 1, 2, 3.5 s)"
echo "make demo: the animated clip took $((end - start)) s"
