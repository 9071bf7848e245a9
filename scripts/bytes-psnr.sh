#!/usr/bin/env bash
# bytes-psnr.sh BIN [MODEL...]: `fit --bytes` with a compact (.asz) output at B, B/2 and B/4, B the model's line in
# per-byte-budgets.txt (the per-byte table's budgets; else the bytes of its quadric s = 1 splat file), then each
# file's splats, clipped splats, degree, whole-process seconds, bytes and PSNR (dB) at the three views (0/15, 120/15,
# 240/30) against the mesh drawn by the reference renderer (the last of the three is usually the worst)
A=$1; shift; D=${ASPLAT_DATA:-../shared/data}; T=$(mktemp -d)
models=${*:-bunny.ply horse.zip dragon_res3.ply}
for m in $models; do
  B=$(awk -v m=$m '$1 == m {print $2}' "$(dirname "$0")/per-byte-budgets.txt")
  if [ -z "$B" ]; then $A fit $D/$m -o $T/q.ply --degree 2 --no-error --json > /dev/null; B=$(stat -c %s $T/q.ply); fi
  for v in "0 15" "120 15" "240 30"; do set -- $v; $A render $D/$m --reference -o $T/ref-$1-$2.png --azimuth $1 --elevation $2 > /dev/null; done
  for b in $B $((B / 2)) $((B / 4)); do
    f=$($A fit $D/$m -o $T/s.asz --bytes $b --json | python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["splats"], d["clipped_splats"], d["degree"], round(d["seconds"]["total"], 2))')
    ps=""
    for v in "0 15" "120 15" "240 30"; do set -- $v
      $A render $T/s.asz --frame-from $D/$m -o $T/s.png --azimuth $1 --elevation $2 > /dev/null
      ps="$ps $($A compare $T/ref-$1-$2.png $T/s.png --json | python3 -c 'import json,sys; print(round(json.load(sys.stdin)["psnr"], 2))')"
    done
    echo "$m $b | $f $(stat -c %s $T/s.asz) |$ps"
  done
done
rm -rf $T
