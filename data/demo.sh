#!/bin/sh
# make demo: the demo scene lit by the shipped test video, on the GLES backend (EGL, headless),
# to out/demo.mp4 plus a contact sheet out/demo.png of four frames. Usage: demo.sh BUILD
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
