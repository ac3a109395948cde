"""Meshes a scene can name: CGAL's classic meshes from the set-up's cache, and procedural ones."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import numpy.typing as npt

# Filled by scripts/fetch_cgal_meshes.sh from Debian's libcgal-demo; never committed.
CGAL_CACHE = Path(__file__).resolve().parent.parent / ".cache" / "cgal" / "meshes"
_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


def cgal_mesh_dir() -> Path:
    return Path(os.environ.get("CROSSCHECK_CGAL_MESHES", CGAL_CACHE))


def cgal_mesh_path(name: str) -> Path:
    """The OFF file of CGAL mesh `name` (e.g. "elephant"); LookupError, saying how to fetch it, when absent."""
    if not _NAME.match(name):
        raise LookupError(f"{name!r} is not a CGAL mesh name (letters, digits, '_', '.', '-')")
    directory = cgal_mesh_dir()
    path = directory / f"{name}.off"
    if not path.is_file():
        if not directory.is_dir():
            raise LookupError(
                f"CGAL meshes not found in {directory}: run scripts/fetch_cgal_meshes.sh "
                "(it unpacks them from Debian's libcgal-demo package)"
            )
        known = sorted(p.stem for p in directory.glob("*.off"))
        close = [k for k in known if k.lower().startswith(name.lower()[:3])][:8]
        hint = f"; similar: {', '.join(close)}" if close else ""
        raise LookupError(f"no CGAL mesh {name!r} in {directory}{hint}")
    return path


Mesh = tuple[npt.NDArray[np.float64], npt.NDArray[np.int32], npt.NDArray[np.int32]]


def _grid_faces(u: int, v: int, wrap_v: bool) -> tuple[npt.NDArray[np.int32], npt.NDArray[np.int32]]:
    """Two counter-clockwise triangles per cell of a (u x v) grid wrapped in u (and in v when asked); each
    face's patch is its cell."""
    faces, patches = [], []
    rows = v if wrap_v else v - 1
    for j in range(rows):
        for i in range(u):
            a, b = j * u + i, j * u + (i + 1) % u
            c, d = ((j + 1) % v) * u + (i + 1) % u, ((j + 1) % v) * u + i
            faces += [(a, d, c), (a, c, b)]
            patches += [j * u + i] * 2
    return np.array(faces, np.int32), np.array(patches, np.int32)


def sphere(segments: tuple[int, int]) -> Mesh:
    """The lab's figure 9: a unit UV sphere, `segments` = (around, pole to pole); poles are vertex fans."""
    around, rings = segments
    theta = np.linspace(0, np.pi, rings + 1)[1:-1]  # latitudes without the poles
    phi = np.linspace(0, 2 * np.pi, around, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    body = np.stack([np.sin(t) * np.cos(p), np.cos(t), np.sin(t) * np.sin(p)], axis=-1).reshape(-1, 3)
    faces, patches = _grid_faces(around, rings - 1, wrap_v=False)
    faces = faces[:, ::-1]  # latitude grows downwards here: reversed, the cells wind counter-clockwise outside
    north, south = len(body), len(body) + 1
    vertices = np.vstack([body, [[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]]])
    last = (rings - 2) * around
    caps, cap_patches = [], []
    for i in range(around):
        caps.append((north, (i + 1) % around, i))
        caps.append((south, last + i, last + (i + 1) % around))
        cap_patches += [len(patches) + i, len(patches) + around + i]
    faces = np.vstack([faces, np.array(caps, np.int32)]).astype(np.int32)
    return vertices.astype(np.float64), faces, np.concatenate([patches, np.array(cap_patches, np.int32)])


def torus(segments: tuple[int, int], radii: tuple[float, float]) -> Mesh:
    """A torus around the y axis: `segments` = (around the axis, around the tube), radii (major, minor)."""
    around, tube = segments
    major, minor = radii
    phi = np.linspace(0, 2 * np.pi, around, endpoint=False)
    theta = np.linspace(0, 2 * np.pi, tube, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    ring = major + minor * np.cos(t)
    vertices = np.stack([ring * np.cos(p), minor * np.sin(t), ring * np.sin(p)], axis=-1).reshape(-1, 3)
    faces, patches = _grid_faces(around, tube, wrap_v=True)
    return vertices.astype(np.float64), faces, patches


def cube() -> Mesh:
    """The cube [-1, 1]^3, two counter-clockwise triangles per side, one patch per side."""
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], np.float64)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = [(a, b, c) for a, b, c, d in quads] + [(a, c, d) for a, b, c, d in quads]
    order = np.array([i for q in range(6) for i in (q, q + 6)])
    patches = np.repeat(np.arange(6, dtype=np.int32), 2)
    return corners, np.array(faces, np.int32)[order], patches


def patch_colors(patches: npt.NDArray[np.int32]) -> npt.NDArray[np.uint8]:
    """A distinct, stable colour per patch (golden-ratio hues), so the triangulation shows."""
    hue = (patches.astype(np.float64) * 0.618033988749895) % 1.0
    k = (np.array([5.0, 3.0, 1.0]) + hue[:, None] * 6.0) % 6.0
    rgb = 1.0 - 0.75 * np.clip(np.minimum(k, 4.0 - k), 0.0, 1.0)
    return np.asarray(np.round(rgb * 255), dtype=np.uint8)
