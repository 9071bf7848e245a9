"""asplat: algebraic splats for point clouds.

Read a cloud, fit curved surface patches (algebraic splats) to it, render
them on the CPU and export them for other tools, with numpy arrays in and
out::

    import asplat
    cloud = asplat.read("bunny.ply")
    splats = asplat.fit(cloud.points)
    image = asplat.render(splats, azimuth=30)   # (512, 512, 3) uint8
    splats.save("bunny.splats.ply")
    splats.export("bunny.glb", "mesh")

Every call releases the GIL while it works. Errors raise AsplatError with
the same one-line message as the asplat command line.
"""
from ._asplat import (
    AsplatError,
    Cloud,
    SplatSet,
    __version__,
    compare,
    fit,
    load,
    read,
    render,
)

__all__ = [
    "AsplatError",
    "Cloud",
    "SplatSet",
    "__version__",
    "compare",
    "fit",
    "load",
    "read",
    "render",
]
