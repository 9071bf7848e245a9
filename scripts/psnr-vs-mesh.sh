#!/usr/bin/env bash
# psnr-vs-mesh.sh BIN: the default fit of each shared mesh model, its splat count and PSNR (dB) at the three views
# (0/15, 120/15, 240/30) against the mesh drawn by the reference renderer, then fit --json's two-sided error in % of
# the diagonal: the patch side's p99 (per sample, then per area) and max, the data side's max, and the splat holding the patch side's max;
# FIT_ARGS adds fit options
A=$1; D=${ASPLAT_DATA:-../shared/data}; T=$(mktemp -d)
for m in bunny.ply horse.zip igea.ply dragon_res3.ply armadillo.obj angel.ifs; do
  $A fit $D/$m -o $T/s.ply --json $FIT_ARGS > $T/f.json 2>/dev/null
  n=$(python3 -c "import json; print(json.load(open('$T/f.json'))['splats'])")
  err=$(python3 -c "import json; v=json.load(open('$T/f.json')); p=lambda k: round(100*v[k],3) if v.get(k) is not None else '-'; print('| p99', p('surface_p99_error_rel'), 'per area', p('surface_p99_area_rel'), 'max', p('surface_max_error_rel'), 'data max', p('max_error_rel'), 'at splat', v.get('surface_max_error_splat'))")
  ps=""
  for v in "0 15" "120 15" "240 30"; do set -- $v
    $A render $D/$m --reference -o $T/m.png --azimuth $1 --elevation $2 >/dev/null
    $A render $T/s.ply --frame-from $D/$m -o $T/s.png --azimuth $1 --elevation $2 >/dev/null
    p=$($A compare $T/m.png $T/s.png --json | python3 -c 'import json,sys; print(round(json.load(sys.stdin)["psnr"],2))')
    ps="$ps $p"
  done
  echo "$m $n $ps $err"
done
rm -rf $T
