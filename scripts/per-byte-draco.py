#!/usr/bin/env python3
"""asplat's compact file against Google's Draco at equal bytes (issue 43).

Usage: per-byte-draco.py ASPLAT PYTHON MODEL...   (PYTHON: an interpreter with numpy and pymeshlab,
       e.g. the one scripts/validation-set.sh makes; `draco_encoder` on PATH: Debian's `draco`)

Per model: the plain fit's `.asz` (layout 3) of B bytes, then `fit --bytes` at B/2 and B/4, and at each
budget the Draco mesh (`../shared/peers/draco_at_equal_bytes.py`: MeshLab's quadric edge collapse, the
most faces whose .drc fits); both drawn by asplat's renderers against the full mesh, worst of the views
(0, 15), (120, 15), (240, 30). Also the plain fit's splats in layout 2, and their views: the ratio of
the two layouts for the same splats.
"""
import json, os, subprocess, sys, tempfile

VIEWS = [(0, 15), (120, 15), (240, 30)]
A, PY, models = os.path.abspath(sys.argv[1]), sys.argv[2], sys.argv[3:]
HERE = os.path.dirname(os.path.abspath(__file__))
PEERS = os.path.join(HERE, "..", "..", "shared", "peers")
tmp = tempfile.mkdtemp()


def run(*a):
    return subprocess.run([A, *a], check=True, capture_output=True, text=True).stdout


def views(f, model, refs, extra=()):
    ps = []
    for (az, el), r in zip(VIEWS, refs):
        p = os.path.join(tmp, "v.png")
        run("render", f, "--frame-from", model, "-o", p, "--azimuth", str(az), "--elevation", str(el), *extra)
        ps.append(json.loads(run("compare", r, p, "--json"))["psnr"])
    return ps


for model in models:
    name = os.path.splitext(os.path.basename(model))[0]
    refs = []
    for j, (az, el) in enumerate(VIEWS):
        r = os.path.join(tmp, "%s-ref%d.png" % (name, j))
        run("render", model, "--reference", "-o", r, "--azimuth", str(az), "--elevation", str(el))
        refs.append(r)
    full = os.path.join(tmp, name + ".ply")
    run("fit", model, "-o", full)
    plain, l2 = os.path.join(tmp, name + ".asz"), os.path.join(tmp, name + "-l2.asz")
    run("export", full, "--format", "compact", "-o", plain)
    run("export", full, "--format", "compact", "--layout", "2", "-o", l2)
    b = os.path.getsize(plain)
    row = {"model": name, "B": b, "layout2_bytes": os.path.getsize(l2), "layout2": views(l2, model, refs),
           "cells": []}
    for k, budget in enumerate([b, b // 2, b // 4]):
        f = plain
        if k:
            f = os.path.join(tmp, "%s-%d.asz" % (name, budget))
            run("fit", model, "-o", f, "--bytes", str(budget))
        ours = views(f, model, refs)
        drc = os.path.join(tmp, "%s-drc%d.ply" % (name, budget))
        out = subprocess.run([PY, os.path.join(PEERS, "draco_at_equal_bytes.py"), model, drc, str(budget)],
                             check=True, capture_output=True, text=True).stdout.split()
        theirs = views(drc, model, refs, ["--reference"])
        row["cells"].append({"budget": budget, "asplat_bytes": os.path.getsize(f), "asplat": ours,
                             "draco_faces": int(out[0]), "draco_bytes": int(out[1]), "draco": theirs})
    print(json.dumps(row), flush=True)
