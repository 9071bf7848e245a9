#!/usr/bin/env bash
# asplat's benchmarks beside the peers of ../shared/peers, in one run, on the bunny.
# First, once: (cd ../shared/peers && ./install.sh && ./run_all.sh), which builds the
# peer binaries into $PEERS_OUT (default /tmp/asplat-peers) and converts the bunny.
# Then: cargo build --release && scripts/bench-vs-peers.sh
set -u
cd "$(dirname "$0")/.."
A=target/release/asplat
P=${PEERS_OUT:-${TMPDIR:-/tmp}/asplat-peers}
PY=${PEERS_VENV:-${TMPDIR:-/tmp}/asplat-peers-venv}/bin/python
[ -x "$P/bin/pcl_mls_mt" ] || { echo "peers not built in $P: run ../shared/peers/run_all.sh first" >&2; exit 1; }
echo "== asplat fitting benchmarks"
$A bench --reps 9 --only mls-all,fit-process,lop,scaling
echo "== PCL pcl_mls_mt R=0.003 order 2, 2 threads"
for r in 1 2 3 4 5; do "$P/bin/pcl_mls_mt" "$P/cloud.pcd" /tmp/pclmt.pcd 0.003 2 2 simple 2>&1 | grep -oE "compute_ms=[0-9.]+"; done
echo "== CGAL WLOP 5 %, TBB: tuned radius 0.0085, then the default radius"
for r in 1 2 3 4 5; do "$P/bin/cgal_par" wlop "$P/cloud.xyz" /tmp/wlop5.xyz 5 0.0085 35 0 2>&1 | grep -oE "compute_ms=[0-9.]+"; done
for r in 1 2 3; do "$P/bin/cgal_par" wlop "$P/cloud.xyz" /tmp/wlop5d.xyz 5 0 35 0 2>&1 | grep -oE "compute_ms=[0-9.]+"; done
echo "== evenness of the 5 % sets (cloud_stats.py)"
"$PY" ../shared/peers/cloud_stats.py "$P/mesh.obj" /tmp/wlop5.xyz /tmp/asplat-bench/bunny_lop5.xyz 2>&1 | tail -3
echo "== rendering at 512x512: Open3D/Embree flat splats, then asplat quadric and cubic"
for r in 1 2 3; do (cd "$P" && "$PY" "$OLDPWD/../shared/peers/run_open3d.py" raycast_splats cloud.ply /tmp/o3d_splats.png 512 512 1.2 2>&1 | grep -oE "cast_ms=[0-9.]+"); done
$A fit ../shared/data/bunny.ply -o /tmp/bench_q.ply > /dev/null
$A fit ../shared/data/bunny.ply -o /tmp/bench_c.ply --degree 3 > /dev/null
for r in 1 2 3; do $A render /tmp/bench_q.ply -o /tmp/bench_q.png --frames 20 | grep -oE "[0-9.]+ ms/frame"; done
for r in 1 2 3; do $A render /tmp/bench_c.ply -o /tmp/bench_c.png --frames 20 | grep -oE "[0-9.]+ ms/frame"; done
$A bench --only render-scaling --reps 20
