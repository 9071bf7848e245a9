#!/usr/bin/env python3
"""asplat.fit from numpy against `asplat fit` on the same model, medians.

usage: py-bench.py ASPLAT_BIN MODEL [RUNS]

Alternates the two so both see the same machine load. For the CLI it
reports the whole process and the fit's own stages (neighbours + fit +
select, from --json, no read or write); for Python, asplat.fit on the
model's points (already read: the arrays are passed in, one copy made).
"""
import json
import statistics
import subprocess
import sys
import tempfile
import time

import asplat

bin_, model = sys.argv[1], sys.argv[2]
runs = int(sys.argv[3]) if len(sys.argv) > 3 else 7
cloud = asplat.read(model)
points, faces = cloud.points, cloud.faces
cli_total, cli_fit, py_fit = [], [], []
with tempfile.TemporaryDirectory() as d:
    for _ in range(runs):
        t = time.perf_counter()
        out = subprocess.run(
            [bin_, "fit", model, "-o", f"{d}/x.ply", "--json", "--no-error"],
            capture_output=True, text=True, check=True,
        ).stdout
        cli_total.append(time.perf_counter() - t)
        s = json.loads(out)["seconds"]
        cli_fit.append(s["neighbors"] + s["outliers"] + s["fit"] + s["select"])
        t = time.perf_counter()
        splats = asplat.fit(points, faces=faces)
        py_fit.append(time.perf_counter() - t)
m = statistics.median
print(f"{model}: {len(splats)} splats, {runs} runs, medians")
print(f"  asplat fit, whole process      {m(cli_total) * 1e3:8.1f} ms")
print(f"  asplat fit, fit stages         {m(cli_fit) * 1e3:8.1f} ms")
print(f"  asplat.fit(points) from numpy  {m(py_fit) * 1e3:8.1f} ms "
      f"({m(py_fit) / m(cli_fit) - 1:+.1%} against the fit stages)")
