"""Type stubs of the extension module (the Rust side of the package)."""
from os import PathLike
from typing import Any, Dict, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, "PathLike[str]"]
_Array = npt.ArrayLike

class AsplatError(Exception):
    """An asplat error; the message names the file and what is wrong."""

class Cloud:
    """A point cloud (or mesh) as read; arrays are copied out on access."""

    @property
    def points(self) -> npt.NDArray[np.float32]:
        """(N, 3) positions, re-centred where the file's were large (see offset)."""
    @property
    def normals(self) -> Optional[npt.NDArray[np.float32]]:
        """(N, 3) unit normals, or None."""
    @property
    def colors(self) -> Optional[npt.NDArray[np.uint8]]:
        """(N, 3) colours, or None."""
    @property
    def faces(self) -> Optional[npt.NDArray[np.uint32]]:
        """(M, 3) triangles where the file had faces, else None."""
    @property
    def offset(self) -> npt.NDArray[np.float64]:
        """(3,) what was subtracted from the file's coordinates."""
    @property
    def sensors(self) -> npt.NDArray[np.float32]:
        """(S, 3) sensor positions the file recorded (may be empty)."""
    @property
    def dropped_points(self) -> int:
        """Points dropped on reading for NaN or infinite coordinates."""
    def __len__(self) -> int: ...

class SplatSet:
    """Algebraic splats: origin, frame, disc radius, h and coefficients each."""

    @property
    def degree(self) -> int:
        """Polynomial degree of every splat (1 flat, 2 quadric, 3, 4)."""
    @property
    def centers(self) -> npt.NDArray[np.float32]:
        """(N, 3) splat origins."""
    @property
    def normals(self) -> npt.NDArray[np.float32]:
        """(N, 3) unit normals of the splats' frames."""
    @property
    def tangents(self) -> npt.NDArray[np.float32]:
        """(N, 3) unit tangents u (v = n x u)."""
    @property
    def radius(self) -> npt.NDArray[np.float32]:
        """(N,) disc radii."""
    @property
    def h(self) -> npt.NDArray[np.float32]:
        """(N,) local feature sizes."""
    @property
    def coeffs(self) -> npt.NDArray[np.float32]:
        """(N, K) coefficients of g(u, v), order 1, u, v, u^2, uv, v^2, ..."""
    @property
    def colors(self) -> Optional[npt.NDArray[np.uint8]]:
        """(N, 3) colours, or None when the input had none."""
    @property
    def bbox(self) -> npt.NDArray[np.float32]:
        """(2, 3) the box of the input the splats were fitted to."""
    def __len__(self) -> int: ...
    def save(self, path: _Path, zstd: bool = False, tolerance: float | None = None) -> None:
        """Writes the splat file: PLY, or the compact file for a .asz path
        (layout 3, entropy coded; tolerance: its coefficient step in model
        units; zstd: layout 2 with its body through zstd)."""
    def export(
        self,
        path: _Path,
        format: str = "3dgs",
        resolution: int = 4,
        whole_discs: bool = False,
        spacing: Optional[float] = None,
        zstd: bool = False,
    ) -> Dict[str, Any]:
        """Exports as "3dgs", "mesh" (.ply/.obj/.glb), "points" or "compact"."""

def read(path: _Path) -> Cloud:
    """Reads a point cloud or mesh (PLY, OBJ, XYZ, IFS, LAS/LAZ, PCD, E57, .conf, .zip)."""

def fit(
    points: Union[_Array, Cloud],
    normals: Optional[_Array] = None,
    colors: Optional[_Array] = None,
    degree: int = 4,
    quality: float = 1.0,
    count: Optional[int] = None,
    k: int = 100,
    *,
    faces: Optional[_Array] = None,
    keep_outliers: bool = False,
    trim: bool = True,
    seed: int = 0,
) -> SplatSet:
    """Fits algebraic splats to points, as `asplat fit` does."""

def load(path: _Path) -> SplatSet:
    """Reads a splat file (PLY or .asz)."""

def render(
    splats: SplatSet,
    width: int = 512,
    height: int = 512,
    azimuth: float = 0.0,
    elevation: float = 15.0,
    *,
    fov: float = 30.0,
    distance: Optional[float] = None,
    up: str = "y",
    frame: Union[Cloud, SplatSet, Sequence[Sequence[float]], None] = None,
    blend: bool = True,
    cull: bool = True,
) -> npt.NDArray[np.uint8]:
    """Renders on the CPU into an (height, width, 3) uint8 array."""

def compare(a: npt.NDArray[np.uint8], b: npt.NDArray[np.uint8]) -> Dict[str, float]:
    """PSNR, SSIM and hole fraction of b against the reference a."""
