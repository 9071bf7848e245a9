#!/usr/bin/env bash
# psnr-vs-mesh.sh BIN: the default fit of each shared mesh model, its splat count and PSNR (dB) at the three views
# (0/15, 120/15, 240/30) against the mesh drawn by the reference renderer; FIT_ARGS adds fit options
A=$1; D=${ASPLAT_DATA:-../shared/data}; T=$(mktemp -d)
for m in bunny.ply horse.zip igea.ply dragon_res3.ply armadillo.obj angel.ifs; do
  $A fit $D/$m -o $T/s.ply --no-error --json $FIT_ARGS > $T/f.json 2>/dev/null
  n=$(python3 -c "import json; print(json.load(open('$T/f.json'))['splats'])")
  tot=0; ps=""
  for v in "0 15" "120 15" "240 30"; do set -- $v
    $A render $D/$m --reference -o $T/m.png --azimuth $1 --elevation $2 >/dev/null
    $A render $T/s.ply --frame-from $D/$m -o $T/s.png --azimuth $1 --elevation $2 >/dev/null
    p=$($A compare $T/m.png $T/s.png --json | python3 -c 'import json,sys; print(round(json.load(sys.stdin)["psnr"],2))')
    ps="$ps $p"
  done
  echo "$m $n $ps"
done
rm -rf $T
