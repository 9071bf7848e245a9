"""The Python package against the command line and real clients.

Needs the package installed (``pip install ./crates/asplat-py``). Tests that
compare with the CLI take its binary from ``$ASPLAT_BIN``; those that read
the shared models take them from ``$ASPLAT_DATA`` (default ../shared/data
beside the checkout). Either missing: those tests are skipped, saying why.
"""
import json
import os
import pathlib
import subprocess
import warnings

import numpy as np
import pytest

import asplat

ROOT = pathlib.Path(__file__).resolve().parents[3]
DATA = pathlib.Path(os.environ.get("ASPLAT_DATA", ROOT.parent / "shared" / "data"))
BIN = os.environ.get("ASPLAT_BIN")


def shared(name):
    p = DATA / name
    if not p.exists():
        pytest.skip(f"SKIPPED: {p} is absent (set ASPLAT_DATA)")
    return p


def cli(*args):
    if not BIN:
        pytest.skip("SKIPPED: ASPLAT_BIN is not set (the asplat binary to compare with)")
    out = subprocess.run([BIN, *map(str, args)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout


def png(path):
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB"))


def sphere(n=3000, seed=1):
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3))
    return p / np.linalg.norm(p, axis=1, keepdims=True)


def test_fit_on_the_bunny_matches_the_command_line(tmp_path):
    bunny = shared("bunny.ply")
    # the command line: fit, render the first view, compare with the mesh
    cli_file = tmp_path / "cli.ply"
    v = json.loads(cli("fit", bunny, "-o", cli_file, "--json", "--no-error"))
    cli("render", cli_file, "-o", tmp_path / "cli.png")
    cli("render", bunny, "--reference", "-o", tmp_path / "ref.png")
    c = json.loads(cli("compare", tmp_path / "ref.png", tmp_path / "cli.png", "--json"))
    # the same from Python, on the bunny's points (its faces say it is a mesh)
    cloud = asplat.read(bunny)
    splats = asplat.fit(cloud.points, faces=cloud.faces)
    assert len(splats) == v["splats"]
    py_file = tmp_path / "py.ply"
    splats.save(py_file)
    assert py_file.stat().st_size == cli_file.stat().st_size
    assert py_file.read_bytes() == cli_file.read_bytes()
    img = asplat.render(splats)
    assert img.shape == (512, 512, 3) and img.dtype == np.uint8
    assert np.array_equal(img, png(tmp_path / "cli.png"))
    p = asplat.compare(png(tmp_path / "ref.png"), img)
    assert abs(p["psnr"] - c["psnr"]) < 1e-9, (p, c)
    # a Cloud passed whole is the same fit
    assert len(asplat.fit(cloud)) == len(splats)


def test_arrays_describe_the_splats():
    pts = sphere()
    s = asplat.fit(pts, degree=2)
    n = len(s)
    assert 0 < n < len(pts)
    assert s.centers.shape == (n, 3) and s.centers.dtype == np.float32
    assert s.coeffs.shape == (n, 6)
    assert s.radius.shape == (n,) and (s.radius > 0).all()
    assert s.h.shape == (n,)
    assert np.allclose(np.linalg.norm(s.normals, axis=1), 1, atol=1e-5)
    assert np.allclose(np.linalg.norm(s.tangents, axis=1), 1, atol=1e-5)
    assert np.abs((s.normals * s.tangents).sum(axis=1)).max() < 1e-5
    # the origins lie on the unit sphere and the normals point outward
    # (the spanning-tree orientation of a closed surface), or all inward
    r = np.linalg.norm(s.centers, axis=1)
    assert np.abs(r - 1).max() < 0.05
    out = (s.normals * s.centers).sum(axis=1) / r
    assert (out > 0.9).all() or (out < -0.9).all()
    assert s.colors is None
    # clip lines (a, b, d): (a, b) unit, d at most 1 (1: the whole disc;
    # a closed sphere has no rim to clip)
    assert s.clips.shape == (n, 3) and (s.clips[:, 2] <= 1).all()
    assert np.allclose(np.linalg.norm(s.clips[:, :2], axis=1), 1, atol=1e-5)
    # count gives exactly that many, degree sets K
    s3 = asplat.fit(pts, degree=3, count=50)
    assert len(s3) == 50 and s3.coeffs.shape == (50, 10)


def test_open3d_style_arrays_float64_points_and_unit_float_colours(tmp_path):
    pts = sphere(2000, 2)  # float64, as np.asarray(pcd.points) gives
    cols = np.clip(0.5 + 0.5 * pts, 0, 1)  # floats in [0, 1], as Open3D's
    s = asplat.fit(pts, normals=pts, colors=cols)
    assert s.colors is not None and s.colors.dtype == np.uint8
    # each splat's colour is that of the points around it
    want = np.clip(0.5 + 0.5 * s.centers / np.linalg.norm(s.centers, axis=1, keepdims=True), 0, 1) * 255
    assert np.abs(s.colors.astype(float) - want).max() < 40
    # file normals are used: every splat faces outward
    assert ((s.normals * s.centers).sum(axis=1) > 0).all()
    s.save(tmp_path / "s.ply")
    back = asplat.load(tmp_path / "s.ply")
    assert len(back) == len(s)
    assert np.array_equal(back.centers, s.centers)
    assert np.array_equal(back.colors, s.colors)


def test_exports_open_in_trimesh_with_the_counts_written(tmp_path):
    trimesh = pytest.importorskip("trimesh", reason="SKIPPED: trimesh is not installed")
    s = asplat.fit(sphere(), degree=2)
    for ext in ["ply", "obj", "glb"]:
        path = tmp_path / f"m.{ext}"
        w = s.export(path, "mesh")
        assert w["unit"] == "triangles"
        m = trimesh.load(path, process=False, force="mesh")
        assert len(m.faces) == w["records"], ext
        assert len(m.vertices) == w["vertices"], ext
        # the sphere's mesh: vertices on the unit sphere, area about 4π
        # (with the cells' seams overlapping)
        assert np.abs(np.linalg.norm(m.vertices, axis=1) - 1).max() < 0.03
        assert 4 * np.pi * 0.97 < m.area < 4 * np.pi * 2.5
    w = s.export(tmp_path / "g.ply", "3dgs")
    # seven pieces a curved splat, at the centre and at 0.6 R on six
    # spokes, less those beyond the splat's clip line (a·x + b·y > d in
    # units of the radius)
    ang = 2 * np.pi * np.arange(6) / 6
    at = np.concatenate([[[0.0, 0.0]], 0.6 * np.stack([np.cos(ang), np.sin(ang)], axis=1)])
    c = s.clips.astype(np.float64)
    kept = (at @ c[:, :2].T <= c[:, 2] + 1e-6).sum()
    assert w["unit"] == "gaussians" and w["records"] == kept
    w = s.export(tmp_path / "p.ply", "points", spacing=0.02)
    assert w["unit"] == "points" and w["records"] > 0
    w = s.export(tmp_path / "c.asz", "compact")
    assert len(asplat.load(tmp_path / "c.asz")) == len(s)
    # layout 3 (entropy coded) against layout 2 through zstd, and a coarser
    # tolerance takes fewer bytes
    s.save(tmp_path / "z.asz", zstd=True)
    s.save(tmp_path / "e.asz")
    s.save(tmp_path / "coarse.asz", tolerance=1.0)
    size = lambda n: (tmp_path / n).stat().st_size
    assert len(asplat.load(tmp_path / "e.asz")) == len(s)
    assert size("e.asz") < size("z.asz")
    assert size("coarse.asz") < size("e.asz")


def test_bad_input_raises_with_the_files_name(tmp_path):
    with pytest.raises(asplat.AsplatError, match="nope.ply"):
        asplat.read(tmp_path / "nope.ply")
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n")
    with pytest.raises(asplat.AsplatError, match="bad.ply"):
        asplat.read(bad)
    with pytest.raises(asplat.AsplatError, match=r"shape \(N, 3\)"):
        asplat.fit(np.zeros((10, 2)))
    with pytest.raises(asplat.AsplatError, match="one spot"):
        asplat.fit(np.zeros((200, 3)))
    with pytest.raises(asplat.AsplatError, match="at least"):
        asplat.fit(sphere(10))
    with pytest.raises(asplat.AsplatError, match="quality"):
        asplat.fit(sphere(), quality=-1)
    with pytest.raises(asplat.AsplatError, match="count"):
        asplat.fit(sphere(), count=0)
    with pytest.raises(asplat.AsplatError, match="normals"):
        asplat.fit(sphere(), normals=np.ones((5, 3)))
    with pytest.raises(asplat.AsplatError, match="faces"):
        asplat.fit(sphere(), faces=[[0, 1, 99999]])
    with pytest.raises(asplat.AsplatError):
        asplat.fit("not an array")
    s = asplat.fit(sphere())
    with pytest.raises(asplat.AsplatError, match="m.stl"):
        s.export(tmp_path / "m.stl", "mesh")
    assert not (tmp_path / "m.stl").exists()
    with pytest.raises(asplat.AsplatError, match="format 'x'"):
        s.export(tmp_path / "m.ply", "x")
    with pytest.raises(asplat.AsplatError, match="up"):
        asplat.render(s, up="w")
    with pytest.raises(asplat.AsplatError, match="width"):
        asplat.render(s, width=0)
    pts = tmp_path / "pts.xyz"
    pts.write_text("".join(f"{x} {y} {z}\n" for x, y, z in sphere(300)))
    with pytest.raises(asplat.AsplatError, match="not a splat file"):
        asplat.load(pts)
    # NaN rows are dropped with a warning, as the readers drop them
    p = sphere()
    p[:7] = np.nan
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s = asplat.fit(p)
    assert any("dropped 7 points" in str(w.message) for w in caught)
    assert len(s) > 0


def test_render_frames_like_the_command_line_and_compares(tmp_path):
    s = asplat.fit(sphere())
    a = asplat.render(s, 128, 96, azimuth=30)
    assert a.shape == (96, 128, 3)
    # the sphere fills the middle, the corners are background
    assert a[48, 64].sum() > 0 and a[0, 0].sum() == 0
    # framing on a box twice as large makes the picture smaller
    b = asplat.render(s, 128, 96, azimuth=30, frame=[[-2, -2, -2], [2, 2, 2]])
    assert (b.sum(axis=2) > 0).sum() < 0.5 * (a.sum(axis=2) > 0).sum()
    same = asplat.compare(a, a)
    assert same["psnr"] == float("inf") and same["hole_fraction"] == 0
    diff = asplat.compare(a, b)
    assert diff["psnr"] < 30 and diff["hole_fraction"] > 0.3
    assert same["silhouette_share"] == 0 and same["excess_fraction"] == 0
    # the smaller picture's error is mostly where the larger has surface
    assert diff["silhouette_share"] > 0.5 and diff["excess_fraction"] < 0.01
