#!/usr/bin/env python3
"""What each stage of the fit is worth: the plain fit against the same fit
with one stage switched off (`fit --without STAGE`), on the tuning set (the six
shared meshes) and on the validation set (scripts/validation-set.sh).

Usage: stage-ablation.py ASPLAT [VALIDATION_DIR] [--only tuning|validation] [--stages a,b] [--json OUT]

Per model and setting: splats, the worst of three views' PSNR (dB) against the
reference mesh drawn by the reference renderer (both two-sided), the two-sided error's patch
side p99 (% of the diagonal) and the fit's wall time. The table gives, per
stage, worst-view dB of the plain fit minus that without the stage (positive:
the stage pays) and the splat ratio (without / plain); "=" where switching the
stage off changed nothing.
"""
import json
import os
import subprocess
import sys
import tempfile
import time

VIEWS = [(0, 15), (120, 15), (240, 30)]
STAGES = ["strays", "face-samples", "outliers", "adaptive-support", "lowered-degree", "scatter", "trim", "inset",
          "repair", "prune", "clip"]
TUNING = ["bunny.ply", "horse.zip", "igea.ply", "dragon_res3.ply", "armadillo.obj", "angel.ifs"]

args = sys.argv[1:]
opt = {}
pos = []
i = 0
while i < len(args):
    if args[i].startswith("--"):
        opt[args[i][2:]] = args[i + 1]
        i += 2
    else:
        pos.append(args[i])
        i += 1
BIN = os.path.abspath(pos[0])
VAL = pos[1] if len(pos) > 1 else None
DATA = os.environ.get("ASPLAT_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))
stages = opt.get("stages", ",".join(STAGES)).split(",")
tmp = tempfile.mkdtemp()


def run(*a):
    return subprocess.run([BIN, *a], check=True, capture_output=True, text=True).stdout


def references(ref):
    pics = []
    for j, (az, el) in enumerate(VIEWS):
        p = os.path.join(tmp, "ref%d.png" % j)
        run("render", ref, "--reference", "-o", p, "--azimuth", str(az), "--elevation", str(el))
        pics.append(p)
    return pics


def measure(inp, ref, refs, without):
    out = os.path.join(tmp, "s.asz")
    extra = ["--without", without] if without else []
    t = time.monotonic()
    v = json.loads(run("fit", inp, "-o", out, "--json", *extra))
    wall = time.monotonic() - t
    ps = []
    for (az, el), r in zip(VIEWS, refs):
        p = os.path.join(tmp, "s.png")
        # two-sided, as the reference mesh is drawn: through a mesh's holes
        # the culled splats would show background where the mesh shows its
        # inside (igea_holes: 4.4 dB between the two ways of drawing)
        run("render", out, "--frame-from", ref, "-o", p, "--azimuth", str(az), "--elevation", str(el), "--no-cull")
        c = json.loads(run("compare", r, p, "--json"))
        ps.append(c["psnr"] if c["psnr"] is not None else 99.0)
    p99 = v.get("surface_p99_error_rel")
    return {"splats": v["splats"], "percent": v["percent"], "views": ps, "worst": min(ps),
            "p99": None if p99 is None else 100 * p99, "seconds": wall,
            "bytes": os.path.getsize(out)}


def table(title, models):
    rows = {}
    for name, inp, ref in models:
        refs = references(ref)
        plain = measure(inp, ref, refs, None)
        r = {"plain": plain}
        for s in stages:
            r[s] = measure(inp, ref, refs, s)
        rows[name] = r
        print("  %s done (%d splats, %.2f dB)" % (name, plain["splats"], plain["worst"]), file=sys.stderr)
    print("\n### %s\n" % title)
    print("| model | plain: splats (%), worst dB, p99 %, s | " + " | ".join(stages) + " |")
    print("|---|---|" + "---|" * len(stages))
    for name, r in rows.items():
        p = r["plain"]
        cells = []
        for s in stages:
            w = r[s]
            if w["splats"] == p["splats"] and w["views"] == p["views"]:
                cells.append("=")
            else:
                cells.append("%+.2f / %.2f×" % (p["worst"] - w["worst"], w["splats"] / p["splats"]))
        p99 = "-" if p["p99"] is None else "%.3f" % p["p99"]
        print("| %s | %d (%.1f), %.2f, %s, %.2f | %s |" % (name, p["splats"], p["percent"], p["worst"], p99,
                                                           p["seconds"], " | ".join(cells)))
    return rows


result = {}
only = opt.get("only")
if only in (None, "tuning"):
    tuning = [(m.split(".")[0], os.path.join(DATA, m), os.path.join(DATA, m)) for m in TUNING]
    result["tuning"] = table("Tuning set (the six shared meshes)", tuning)
if only in (None, "validation") and VAL:
    with open(os.path.join(VAL, "models.tsv")) as f:
        models = [tuple(line.rstrip("\n").split("\t")) for line in f if line.strip()]
    result["validation"] = table("Validation set (scripts/validation-set.sh)", models)
if "json" in opt:
    with open(opt["json"], "w") as f:
        json.dump(result, f, indent=1)
