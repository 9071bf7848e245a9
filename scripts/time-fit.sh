#!/usr/bin/env bash
# time-fit.sh REPS OLD NEW ARGS...: `fit bunny.ply ARGS` as a whole process by two binaries run alternately, REPS
# times each; prints each one's median wall and CPU (user + system) milliseconds (a noisy machine moves both alike)
R=$1; O=$2; N=$3; shift 3; D=${ASPLAT_DATA:-../shared/data}; T=$(mktemp -d)
for i in $(seq $R); do
  for b in old new; do
    if [ $b = old ]; then B=$O; else B=$N; fi
    /usr/bin/time -f "$b %e %U %S" $B fit $D/bunny.ply -o $T/$b.ply "$@" --json 2>&1 > /dev/null | tail -1
  done
done | python3 -c '
import sys, statistics as st
d = {}
for l in sys.stdin:
    b, w, u, s = l.split(); d.setdefault(b, []).append((float(w), float(u) + float(s)))
print(" ".join(f"{b} wall {st.median(x[0] for x in v) * 1000:.0f} cpu {st.median(x[1] for x in v) * 1000:.0f} ms" for b, v in d.items()))'
rm -rf $T
