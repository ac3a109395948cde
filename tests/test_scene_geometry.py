"""scenes.geometry against the renderer's own Mesh: two independent readings of every mesh of the library.

The module resolves meshes without cpu_renderer (trimesh or its own parser, its own normals and auto-scale);
here, and only here, the C++ Mesh builds the same arrays, so that each implementation checks the other.
"""

from __future__ import annotations

import ast
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest

from cpu_renderer._core import Mesh
from crosscheck.renderers.cpu import cpu_mesh
from scenes import meshes
from scenes.geometry import (
    OffError,
    SceneGeometry,
    _mesh_arrays,
    _trimesh_off,
    harness_mesh,
    read_off,
    rotation,
    scene_geometry,
)
from scenes.loader import library_paths, load_scene
from scenes.model import MeshInstance

GEOMETRY_SOURCE = Path(__file__).resolve().parent.parent / "scenes" / "geometry.py"
MESH_SCENES = [p for p in library_paths() if load_scene(p).meshes]
CGAL_FILES = sorted(meshes.cgal_mesh_dir().glob("*.off")) if meshes.cgal_mesh_dir().is_dir() else []
RELATIVE = 1e-12


def _ids(paths: list[Path]) -> list[str]:
    return [f"{p.parent.name}/{p.stem}" for p in paths]


def _cpp_mesh_arrays(instance: MeshInstance) -> tuple[npt.NDArray[Any], ...]:
    """The arrays as the C++ Mesh builds them (the module's former implementation, kept as the cross-check)."""
    if instance.path is not None:
        mesh = Mesh()
        mesh.load_off(str(instance.path))
        patches = np.arange(len(mesh.faces), dtype=np.int32)
    else:
        if instance.procedural == "sphere":
            v, f, patches = meshes.sphere(instance.segments)
        elif instance.procedural == "torus":
            v, f, patches = meshes.torus(instance.segments, instance.radii)
        else:
            v, f, patches = meshes.cube()
        mesh = Mesh.from_arrays(np.ascontiguousarray(v), np.ascontiguousarray(f))
    if instance.auto_scale is not None:
        mesh.auto_scale(instance.auto_scale)
    mesh.compute_normal()
    r = rotation(instance.rotate)
    positions = np.asarray(mesh.vertices @ r.T + np.array(instance.translate), np.float64)
    normals = np.asarray(mesh.normals @ r.T, np.float64)
    faces = np.asarray(mesh.faces, np.int32)
    colors = np.tile(np.array(instance.color, np.uint8), (len(positions), 1))
    if instance.patches:
        corners = faces.reshape(-1)
        positions, normals = positions[corners], normals[corners]
        colors = np.repeat(meshes.patch_colors(patches), 3, axis=0)
        faces = np.arange(len(corners), dtype=np.int32).reshape(-1, 3)
    return positions, normals, colors, faces


def _relative_error(a: npt.NDArray[np.float64], b: npt.NDArray[np.float64]) -> float:
    scale = max(float(np.abs(b).max(initial=0.0)), 1e-300)
    return float(np.abs(a - b).max(initial=0.0)) / scale


def test_mesh_geometry_module_does_not_import_the_renderer() -> None:
    tree = ast.parse(GEOMETRY_SOURCE.read_text(encoding="utf-8"))
    imported = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    imported += [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert not [m for m in imported if m.split(".")[0] == "cpu_renderer"]


@pytest.mark.parametrize("path", MESH_SCENES, ids=_ids(MESH_SCENES))
def test_mesh_scene_geometry_equals_the_renderers_mesh(path: Path) -> None:
    scene = load_scene(path)
    for instance in scene.meshes:
        ours = _mesh_arrays(instance, harness_mesh)
        theirs = _cpp_mesh_arrays(instance)
        # The CPU renderer's adapter resolves the same instance with the renderer's own Mesh.
        adapter = _mesh_arrays(instance, cpu_mesh)
        for mine, cpp in zip(adapter[:4], theirs, strict=True):
            assert np.array_equal(mine, cpp)
        assert _relative_error(ours[0], theirs[0]) <= RELATIVE  # positions
        assert _relative_error(ours[1], theirs[1]) <= RELATIVE  # normals (unit, or zero)
        assert np.array_equal(ours[2], theirs[2])  # colours
        assert np.array_equal(ours[3], theirs[3])  # faces, in the lab's order


@pytest.mark.skipif(not CGAL_FILES, reason="CGAL meshes not fetched (scripts/fetch_cgal_meshes.sh)")
@pytest.mark.parametrize("path", CGAL_FILES, ids=[p.stem for p in CGAL_FILES])
def test_mesh_every_cgal_off_file_reads_as_the_lab_reads_it(path: Path) -> None:
    mesh = Mesh()
    try:
        mesh.load_off(str(path))
    except ValueError:
        with pytest.raises(OffError, match=rf"^{path}:\d+: "):
            read_off(path)
        return
    vertices, faces = read_off(path)
    assert np.array_equal(vertices, np.asarray(mesh.vertices))
    assert np.array_equal(faces, np.asarray(mesh.faces))


QUIRKS = {
    "coff_counts_on_header": "COFF 4 2 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 9 9 9\n3 0 1 2\n3 0 2 3\n",
    "noff_normals": "NOFF\n3 1\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n",
    "cnoff": "CNOFF\n3 1 0\n0 0 0 0 0 1 1 0 0\n1 0 0 0 0 1 0 1 0\n0 1 0 0 0 1 0 0 1 1\n3 0 1 2\n",
    "comments_and_blank_lines": "# a mesh\nOFF\n\n4 2 0 # counts\n0 0 0\n1 0 0 # x\n\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n",
    "crlf": "OFF\r\n4 2 0\r\n0 0 0\r\n1 0 0\r\n1 1 0\r\n0 1 0\r\n3 0 1 2\r\n3 0 2 3\r\n",
    "quad": "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n",
    "mixed_polygons": "OFF\n6 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 2 0\n2 2 0\n5 0 1 2 3 4\n3 0 1 5\n4 5 4 3 2\n",
    "face_colours": "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 255 0 0\n3 0 2 3 0.5 0.5 0.5\n",
}


@pytest.mark.parametrize("name", list(QUIRKS))
def test_mesh_off_quirks_read_as_the_lab_reads_them(tmp_path: Path, name: str) -> None:
    path = tmp_path / f"{name}.off"
    path.write_bytes(QUIRKS[name].encode())
    mesh = Mesh()
    mesh.load_off(str(path))
    vertices, faces = read_off(path)
    assert np.array_equal(vertices, np.asarray(mesh.vertices))
    assert np.array_equal(faces, np.asarray(mesh.faces))


@pytest.mark.parametrize(
    ("name", "trimesh_reads_it"),
    [
        ("coff_counts_on_header", False),  # colours: checked by the lab's parser only
        ("crlf", True),
        ("comments_and_blank_lines", False),
        ("quad", False),
        ("face_colours", False),
    ],
)
def test_mesh_trimesh_is_asked_only_where_it_reads_the_lab(name: str, trimesh_reads_it: bool) -> None:
    assert (_trimesh_off(QUIRKS[name], name) is not None) == trimesh_reads_it


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", r"empty file, expected an OFF header"),
        ("PLY\n", r":1: bad header: expected 'OFF'"),
        ("OFF\n", r":1: file ends after the header"),
        ("OFF\n3 x 0\n", r":2: face count: expected an integer"),
        ("OFF\n3 1 0\n0 0 0\n1 0\n", r":4: vertex 1: expected 3 coordinates, got 2 values"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n", r":6: face 0: vertex index 9 out of range 0..2"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", r":6: face 0: a face needs at least 3 vertices"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n", r":7: unexpected data after the last of 1 faces"),
        ("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", r":6: file ends after 1 of 2 faces"),
        ("OFF\n3 1 0\n0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n", r":4: z is not finite"),
    ],
)
def test_mesh_bad_off_is_rejected_with_its_line(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.off"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(OffError, match=message):
        read_off(path)
    with pytest.raises(ValueError, match=message):
        Mesh().load_off(str(path))


def test_mesh_scene_geometry_keeps_its_fields(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(
        '[scene]\nname = "t"\nstage = "mesh"\nsize = [8, 8]\n[[meshes]]\nprocedural = "cube"\nauto_scale = 2.0\n'
        "translate = [0.0, 0.0, 4.0]\npatches = true\n",
        encoding="utf-8",
    )
    geometry = scene_geometry(load_scene(path))
    assert isinstance(geometry, SceneGeometry) and geometry.triangle_count == 12 and geometry.primitive_count == 12
    assert geometry.positions.shape == (36, 3) and geometry.faces.dtype == np.int32
    assert np.allclose(np.linalg.norm(geometry.normals, axis=1), 1.0)
