#!/bin/sh
# Regenerates host/features/freak_pairs.cpp: learns FREAK's 512 pairs from training images that the
# tests and benchmarks do not use (Middlebury stereo pairs and the OpenCV calibration images).
#   tools/freak-train/regenerate.sh [BUILD_DIR]     (SG_DATA_DIR: shared data, default ../shared/data)
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/host}
data=${SG_DATA_DIR:-$root/../shared/data}
cmake --build "$build" --target sg-freak-train
exe=$(find "$build" -name sg-freak-train -type f | head -n 1)
set -- "$data"/middlebury/tsukuba/im2.png "$data"/middlebury/tsukuba/im6.png \
       "$data"/middlebury/venus/im2.png "$data"/middlebury/venus/im6.png
for i in 01 03 05 07 09 11 13; do set -- "$@" "$data/stereo-calib-opencv/left$i.jpg"; done
out="$root/host/features/freak_pairs.cpp"
"$exe" --scales 1,0.7,0.5 --rotations 4 --out "$out" "$@"
if command -v clang-format >/dev/null; then clang-format -i --style=file "$out"; fi
echo "wrote $out"
