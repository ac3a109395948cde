"""The scene loader on the 3D stages: cameras, lights, meshes, and every error naming file and key."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from scenes import SceneError, load_scene
from scenes.geometry import scene_geometry
from scenes.meshes import cube, sphere, torus

VALID = """
[scene]
name = "t"
stage = "zbuffer"
size = [20, 10]
[camera]
type = "look_at"
eye = [0, 0, 5]
target = [0, 0, 0]
[[triangles]]
vertices = [[-1, -1, 0], [1, -1, 0], [0, 1, 0]]
color = [10, 20, 30]
"""

MESH = """
[scene]
name = "m"
stage = "mesh"
size = [20, 20]
[shading]
ambient = 0.2
diffuse = 0.9
specular = 300
exponent = 50
[light]
position = [0, -2, -10]
[[meshes]]
file = "tetra.off"
auto_scale = 1.2
translate = [0, 0, 3]
"""


def write(tmp_path: Path, text: str) -> Path:
    (tmp_path / "tetra.off").write_text("OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
    path = tmp_path / "s.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_zbuffer_scene_defaults_and_resolved(tmp_path: Path) -> None:
    scene = load_scene(write(tmp_path, VALID))
    assert scene.is_3d and scene.lighting is None and scene.camera.up == (0.0, 1.0, 0.0)
    assert scene.triangles_3d[0].vertices[2] == (0.0, 1.0, 0.0) and scene.triangles_3d[0].flat
    resolved = scene.resolved()
    assert resolved["camera"]["type"] == "look_at" and resolved["camera"]["near"] == 0.1
    assert resolved["shading"] is None and len(resolved["triangles"]) == 1


def test_mesh_scene_file_resolved_relative_to_the_scene(tmp_path: Path) -> None:
    scene = load_scene(write(tmp_path, MESH))
    assert scene.meshes[0].path == (tmp_path / "tetra.off").resolve()
    assert scene.lighting is not None and scene.lighting.specular == 300.0
    geometry = scene_geometry(scene)
    assert geometry.faces.shape == (4, 3) and geometry.positions.shape == (4, 3)
    assert np.ptp(geometry.positions, axis=0).max() == pytest.approx(1.2)  # auto_scale(1.2)
    assert geometry.positions.mean(axis=0)[2] == pytest.approx(3.0 - 0.6 + 0.3, abs=0.5)
    assert np.allclose(np.linalg.norm(geometry.normals, axis=1), 1.0)


Edit = Callable[[str], str]


@pytest.mark.parametrize(
    ("base", "edit", "message"),
    [
        (VALID, lambda t: t.replace("[camera]", "[camera]\nfov = 30"), r"camera.fov: unknown key"),
        (VALID, lambda t: t.replace('type = "look_at"', 'type = "pinhole"'), r"camera.type: expected one of lab"),
        (VALID, lambda t: t.replace("target = [0, 0, 0]", "target = [0, 0, 5]"), r"camera.target: the target is"),
        (VALID, lambda t: t.replace("[camera]", "[camera]\nup = [0, 0, 1]"), r"camera.up: up is parallel"),
        (VALID, lambda t: t.replace("[camera]", "[camera]\nnear = 2.0\nfar = 1.0"), r"camera.far: expected far > near"),
        (VALID, lambda t: t.replace("[[triangles]]", "[camera2]\n[[triangles]]"), r"camera2: unknown key"),
        (VALID, lambda t: t.replace("[-1, -1, 0]", "[-1, -1]"), r"triangles\[0\].vertices\[0\]: expected a point"),
        (VALID, lambda t: t.replace("[-1, -1, 0]", "[-1, -1, nan]"), r"vertices\[0\]\[2\]: expected a finite"),
        (VALID, lambda t: t.replace("[-1, -1, 0]", '[-1, -1, "z"]'), r"vertices\[0\]\[2\]: expected a number"),
        (VALID, lambda t: t.replace("[-1, -1, 0]", "[-1, -1, 1e30]"), r"vertices\[0\]\[2\]: expected a finite"),
        (
            VALID,
            lambda t: t.replace(
                "color = [10, 20, 30]", "color = [10, 20, 30]\nnormals = [[0, 0, nan], [0, 0, 1], [0, 0, 1]]"
            ),
            r"triangles\[0\].normals\[0\]\[2\]: expected a finite",
        ),
        (VALID, lambda t: t + "[light]\nposition = [0, 0, 0]\n", r"shading: \[shading\] and \[light\] go together"),
        (VALID, lambda t: t.replace("[scene]", "[scene]\ncull_back_faces = 1"), r"cull_back_faces: expected true"),
        (MESH, lambda t: t.replace("tetra.off", "missing.off"), r"meshes\[0\].file: no such mesh file"),
        (MESH, lambda t: t.replace('file = "tetra.off"', 'procedural = "teapot"'), r"procedural: expected one of"),
        (MESH, lambda t: t.replace('file = "tetra.off"', 'cgal = "no such"'), r"meshes\[0\].cgal: 'no such' is not"),
        (MESH, lambda t: t.replace('file = "tetra.off"', 'cgal = "nonexistent"'), r"meshes\[0\].cgal: no CGAL mesh"),
        (MESH, lambda t: t.replace('file = "tetra.off"', 'file = "t.off"\nprocedural = "cube"'), r"exactly one of"),
        (MESH, lambda t: t.replace("auto_scale = 1.2", "auto_scale = 0"), r"auto_scale: expected a finite number"),
        (MESH, lambda t: t.replace("exponent = 50", "exponent = -1"), r"shading.exponent: expected a finite number"),
        (MESH, lambda t: t.replace("[light]", "[light]\ncolor = [300, 0, 0]"), r"light.color\[0\]: expected"),
        (
            MESH,
            lambda t: t.replace("[scene]", '[tolerance]\nmodel = "edge"\ndepth = 2\nreason = "r"\n[scene]'),
            r"tolerance.depth: expected a finite number in 0..1",
        ),
    ],
)
def test_mesh_and_zbuffer_scene_errors_name_the_key(tmp_path: Path, base: str, edit: Edit, message: str) -> None:
    with pytest.raises(SceneError, match=message):
        load_scene(write(tmp_path, edit(base)))


def test_mesh_bad_off_in_a_scene_names_the_off_file_and_line(tmp_path: Path) -> None:
    path = write(tmp_path, MESH)
    (tmp_path / "tetra.off").write_text("OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 9\n")
    with pytest.raises(ValueError, match=r"tetra.off:7: face 0: vertex index 9 out of range 0..3"):
        scene_geometry(load_scene(path))


@pytest.mark.parametrize(
    "mesh", [sphere((16, 12)), torus((24, 12), (1.0, 0.35)), cube()], ids=["sphere", "torus", "cube"]
)
def test_mesh_procedural_meshes_wind_counter_clockwise_outside(mesh: tuple[np.ndarray, ...]) -> None:
    vertices, faces, patches = mesh
    corners = vertices[faces]
    volume = np.einsum("ij,ij->i", corners[:, 0], np.cross(corners[:, 1], corners[:, 2])).sum() / 6
    assert volume > 0 and len(patches) == len(faces)
    # Closed: every directed edge appears once and its reverse once.
    edges = {(int(a), int(b)) for f in faces for a, b in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0]))}
    assert len(edges) == 3 * len(faces) and all((b, a) in edges for a, b in edges)
