#!/usr/bin/env bash
# budget-selections.sh BIN: `fit --bytes` (no error check) on the six shared meshes at the per-byte table's budgets
# B, B/2, B/4 with a compact output (B the bytes of the model's quadric s = 1 file) and at 60000 and 120000 bytes
# with a full splat file; prints for each the selections the search ran (`budget_selections`), the splats, the degree,
# the selection kept and the whole-process seconds
A=$1; D=${ASPLAT_DATA:-../shared/data}; T=$(mktemp -d)
row='import json,sys; d=json.load(sys.stdin); print(d["budget_selections"], d["splats"], d["degree"], d["selection"], round(d["seconds"]["total"], 2))'
for m in bunny.ply horse.zip dragon_res3.ply igea.ply armadillo.obj angel.ifs; do
  $A fit $D/$m -o $T/q.ply --degree 2 --no-error --json > /dev/null
  B=$(stat -c %s $T/q.ply)
  for b in $B $((B / 2)) $((B / 4)); do
    echo "$m $b asz $($A fit $D/$m -o $T/s.asz --bytes $b --no-error --json | python3 -c "$row")"
  done
  for b in 60000 120000; do
    echo "$m $b ply $($A fit $D/$m -o $T/s.ply --bytes $b --no-error --json | python3 -c "$row")"
  done
done
rm -rf $T
