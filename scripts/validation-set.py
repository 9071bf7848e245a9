#!/usr/bin/env python3
"""Makes the validation set: models no tuning of the fit ever looks at.

Usage: validation-set.py OUT_DIR [DATA_DIR]   (numpy, pymeshlab; scripts/validation-set.sh sets them up)

Every model is made from the shared data by a fixed, seeded recipe, so the set
is the same on every machine: meshes decimated at several ratios (MeshLab's
quadric edge collapse), isotropically remeshed, with holes cut, a mesh's
vertices alone (a point cloud), and noisy vertices (Gaussian noise of half the
mean edge, 1 % strays) whose true surface is the clean mesh. OUT_DIR/models.tsv
lists NAME, INPUT (the file to fit) and REFERENCE (the mesh the pictures are
compared against: the input itself for meshes, the clean mesh for the clouds),
plus the two simulated scans (synth:scan-sphere, synth:scan-blob), whose
reference is their own points.
"""
import os
import sys
import zipfile

import numpy as np
import pymeshlab

out = sys.argv[1]
data = sys.argv[2] if len(sys.argv) > 2 else os.environ.get("ASPLAT_DATA", "../shared/data")
os.makedirs(out, exist_ok=True)
rng = np.random.default_rng(42)
rows = []


def load(name):
    ms = pymeshlab.MeshSet()
    path = os.path.join(data, name)
    if name.endswith(".zip"):
        with zipfile.ZipFile(path) as z:
            inner = [n for n in z.namelist() if n.endswith(".ply")][0]
            path = os.path.join(out, "_" + os.path.basename(inner))
            with open(path, "wb") as f:
                f.write(z.read(inner))
    ms.load_new_mesh(path)
    ms.meshing_remove_unreferenced_vertices()
    return ms


def save(ms, name):
    path = os.path.join(out, name)
    ms.save_current_mesh(path, binary=True, save_vertex_normal=False, save_vertex_color=False)
    return path


def save_points(p, name):
    path = os.path.join(out, name)
    with open(path, "w") as f:
        f.write("\n".join("%.9g %.9g %.9g" % tuple(q) for q in p) + "\n")
    return path


def mean_edge(m):
    v, f = m.vertex_matrix(), m.face_matrix()
    e = np.concatenate([v[f[:, 0]] - v[f[:, 1]], v[f[:, 1]] - v[f[:, 2]], v[f[:, 2]] - v[f[:, 0]]])
    return float(np.linalg.norm(e, axis=1).mean())


def decimated(src, ratio, name):
    ms = load(src)
    ms.meshing_decimation_quadric_edge_collapse(targetperc=ratio, preservenormal=True, qualitythr=0.3)
    p = save(ms, name)
    rows.append((name.rsplit(".", 1)[0], p, p))


def remeshed(src, name):
    ms = load(src)
    ms.meshing_isotropic_explicit_remeshing(iterations=3, targetlen=pymeshlab.PercentageValue(0.5))
    p = save(ms, name)
    rows.append((name.rsplit(".", 1)[0], p, p))


def holes(src, n_holes, name):
    ms = load(src)
    m = ms.current_mesh()
    v, f = m.vertex_matrix(), m.face_matrix()
    diag = float(np.linalg.norm(v.max(0) - v.min(0)))
    centres = v[rng.choice(len(v), n_holes, replace=False)]
    c = v[f].mean(axis=1)
    keep = np.ones(len(f), bool)
    for q in centres:
        keep &= np.linalg.norm(c - q, axis=1) > 0.03 * diag
    ms2 = pymeshlab.MeshSet()
    ms2.add_mesh(pymeshlab.Mesh(vertex_matrix=v, face_matrix=f[keep]))
    ms2.meshing_remove_unreferenced_vertices()
    p = save(ms2, name)
    rows.append((name.rsplit(".", 1)[0], p, p))


def vertices(src, name, noise=0.0, strays=0.0, ratio=None):
    ms = load(src)
    if ratio is not None:
        ms.meshing_decimation_quadric_edge_collapse(targetperc=ratio, preservenormal=True)
    ref = save(ms, "_" + name.rsplit(".", 1)[0] + "_truth.ply")
    m = ms.current_mesh()
    v = m.vertex_matrix().copy()
    e = mean_edge(m)
    v += rng.normal(0.0, noise * e, v.shape)
    k = int(strays * len(v))
    if k:
        # strays 2-10 edges off, in random directions
        d = rng.normal(size=(k, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        v = np.concatenate([v, v[rng.choice(len(v), k)] + d * rng.uniform(2, 10, (k, 1)) * e])
    rows.append((name.rsplit(".", 1)[0], save_points(v, name), ref))


decimated("igea.ply", 0.10, "igea_dec10.ply")
decimated("armadillo.obj", 0.25, "armadillo_dec25.ply")
decimated("horse.zip", 0.05, "horse_dec5.ply")
decimated("dragon_res3.ply", 0.30, "dragon_dec30.ply")
remeshed("bunny.ply", "bunny_iso.ply")
remeshed("horse.zip", "horse_iso.ply")
holes("igea.ply", 6, "igea_holes.ply")
vertices("armadillo.obj", "armadillo_points.xyz")
vertices("bunny.ply", "bunny_points.xyz")
vertices("horse.zip", "horse_noisy.xyz", noise=0.5, strays=0.01, ratio=0.5)
vertices("igea.ply", "igea_noisy.xyz", noise=0.3, strays=0.01, ratio=0.25)
for real in ("bunny_res2.ply", "bunny_res3.ply"):
    p = os.path.abspath(os.path.join(data, real))
    rows.append((real.rsplit(".", 1)[0], p, p))
rows.append(("scan-sphere", "synth:scan-sphere", "synth:scan-sphere"))
rows.append(("scan-blob", "synth:scan-blob", "synth:scan-blob"))
for f in os.listdir(out):
    if f.startswith("_") and not f.endswith("_truth.ply"):
        os.remove(os.path.join(out, f))
with open(os.path.join(out, "models.tsv"), "w") as f:
    for r in rows:
        f.write("\t".join(r) + "\n")
print("%d validation models in %s/models.tsv" % (len(rows), out))
