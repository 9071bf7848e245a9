#!/usr/bin/env python3
"""Quality per byte from an `asplat eval` report folder: for each meshed model,
at the bytes B of its default quadric s=1 file and at B/2 and B/4, the best
asplat representation (full or compact file) within the budget against the
input mesh decimated by meshoptimizer to that budget (its PSNR interpolated
in log-bytes between the decimations eval measured). Worst of three views.

Then the plain fit (quartic s=1), full and compact, against the best
representation within its bytes.

B is the model's line in per-byte-budgets.txt beside this script where it has
one (the quadric s=1 files' bytes before the faces' centroids), else the
report's own quadric s=1 file.

usage: per-byte.py REPORT_DIR
"""
import json, glob, math, os, sys
budgets = {}
with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), 'per-byte-budgets.txt')) as f:
    for line in f:
        if line.strip() and not line.startswith('#'):
            name, b = line.split(); budgets[name.split('.')[0]] = int(b)
def worst(v): return min(float('inf') if x is None else x for x in v) if v else float('nan')
for f in sorted(glob.glob(sys.argv[1] + '/models/*.json')):
    m = json.load(open(f))
    reps = m['representations']
    q1 = [r for r in reps if r['kind']=='holefree' and r['degree']==2 and abs(r['param']-1)<1e-9][0]
    B = budgets.get(m['name'].split('.')[0], q1['file_bytes'])
    cands = []
    mesh = []
    for r in reps:
        cands.append((r['file_bytes'], worst(r['psnr_views']), r['label']+' full'))
        if r.get('compact_bytes'):
            cands.append((r['compact_bytes'], worst(r['compact_psnr_views']), r['label']+' compact'))
        for k in ('mesh_at_file','mesh_at_compact'):
            if r.get(k): mesh.append((r[k]['bytes'], worst(r[k]['psnr_views'])))
    mesh.sort()
    def mesh_at(b):
        lo = [p for p in mesh if p[0] <= b]; hi = [p for p in mesh if p[0] >= b]
        if not lo or not hi: return float('nan')
        (b0,p0),(b1,p1) = lo[-1], hi[0]
        if b1 == b0: return p0
        t = (math.log(b)-math.log(b0))/(math.log(b1)-math.log(b0)); return p0 + t*(p1-p0)
    print(f"{m['name']}: budget B {B} B; quadric s=1 file {q1['file_bytes']} B, worst {worst(q1['psnr_views']):.2f} dB")
    for share, tag in ((1,'B'),(0.5,'B/2'),(0.25,'B/4')):
        b = B*share
        ok = [c for c in cands if c[0] <= b]
        best = max(ok, key=lambda c: c[1]) if ok else None
        mb = mesh_at(b)
        if best:
            print(f"  {tag:4s} {b:9.0f} B: best asplat {best[2]:28s} {best[0]:8d} B {best[1]:6.2f} dB | mesh {mb:6.2f} dB | {'WIN' if best[1] > mb else 'lose'} ({best[1]-mb:+.2f})")
    # the plain fit (quartic s = 1) against the best representation within
    # its bytes, for a full and for a compact output
    d = [r for r in reps if r['kind']=='holefree' and r['degree']==4 and abs(r['param']-1)<1e-9]
    if d:
        d = d[0]
        for tag, b, p in (('full', d['file_bytes'], worst(d['psnr_views'])),
                          ('compact', d.get('compact_bytes'), worst(d.get('compact_psnr_views') or []))):
            ok = [c for c in cands if b and c[0] <= b]
            if ok:
                best = max(ok, key=lambda c: c[1])
                print(f"  plain fit, {tag:7s} {b:8d} B {p:6.2f} dB | best within it {best[2]:28s} {best[1]:6.2f} dB | gap {best[1]-p:+.2f}")
