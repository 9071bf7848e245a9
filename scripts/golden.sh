#!/usr/bin/env bash
# golden.sh OUT [ASPLAT]: fits and pictures for checking that a refactor is
# bit-identical: run it before and after, then `cmp` the two folders file by
# file (the *.json error figures may differ in timings only). The GPU renders
# need an adapter (`source ../shared/ci/gpu-sw.sh` for lavapipe).
set -euo pipefail
OUT=$1
A=${2:-target/release/asplat}
D=${ASPLAT_DATA:-../shared/data}
mkdir -p "$OUT"
for m in bunny_res2.ply horse.zip angel.ifs; do
  for deg in 1 2 3 4; do
    b=$OUT/${m%%.*}_d$deg
    "$A" fit "$D/$m" -o "$b.ply" --degree $deg --json > "$b.json"
    for az in 0 120; do
      "$A" render "$b.ply" -o "${b}_az$az.png" --azimuth $az > /dev/null
    done
  done
  "$A" fit "$D/$m" -o "$OUT/${m%%.*}_lop.ply" --count 500 --json > "$OUT/${m%%.*}_lop.json"
  "$A" render "$OUT/${m%%.*}_lop.ply" -o "$OUT/${m%%.*}_lop.png" --azimuth 240 --elevation 30 > /dev/null
  "$A" render "$OUT/${m%%.*}_d2.ply" -o "$OUT/${m%%.*}_d2_gpu.png" --backend gpu > /dev/null
  "$A" render "$OUT/${m%%.*}_d3.ply" -o "$OUT/${m%%.*}_d3_gpu.png" --backend gpu > /dev/null
  "$A" render "$OUT/${m%%.*}_d2.ply" -o "$OUT/${m%%.*}_d2_noblend.png" --no-blend --no-cull > /dev/null
  "$A" render "$D/$m" -o "$OUT/${m%%.*}_ref.png" --reference > /dev/null
done
