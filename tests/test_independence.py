"""The judge does not lean on the thing it judges: the references and the reports never import the renderer under
test, and a bug in the renderer's own mesh stage shows in the cross-check instead of being shared by both sides."""

from __future__ import annotations

import ast
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest

import crosscheck.renderers.cpu as cpu
from crosscheck.knobs import MODES
from reports.compare import compare
from reports.tolerance import tolerance_for
from scenes import library_paths, load_scene
from scenes.geometry import scene_geometry
from scenes.model import MeshInstance

ROOT = Path(__file__).resolve().parents[1]


def _imports(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    return names + [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]


@pytest.mark.parametrize("package", ["reference", "reports", "scenes"])
def test_independence_judge_side_never_imports_the_renderer(package: str) -> None:
    for path in sorted((ROOT / package).rglob("*.py")):
        assert not [m for m in _imports(path) if m.split(".")[0] == "cpu_renderer"], path


def test_independence_oracle_kernel_includes_nothing_of_the_renderer() -> None:
    # The oracle's C++ passes are the judge's own code: no header of the renderer's core (nor Python's in the
    # kernel itself), and the build links it with no library of the renderer.
    sources = sorted((ROOT / "reports").rglob("*.[ch]pp"))
    assert sources
    for path in sources:
        includes = [line for line in path.read_text(encoding="utf-8").splitlines() if line.startswith("#include")]
        assert not [line for line in includes if "cpu_renderer" in line or "core/" in line], path
        if path.parent.name == "kernel":
            assert not [line for line in includes if "nanobind" in line or "Python.h" in line], path
    cmake = (ROOT / "CMakeLists.txt").read_text(encoding="utf-8")
    links = [line for line in cmake.splitlines() if "target_link_libraries(" in line and "oracle" in line]
    assert links and not [line for line in links if "cpu_renderer" in line], links


def test_independence_renderer_never_imports_the_harness() -> None:
    for path in sorted((ROOT / "cpu_renderer").rglob("*.py")):
        harness = {"crosscheck", "reference", "reports", "scenes"}
        assert not [m for m in _imports(path) if m.split(".")[0] in harness], path


Resolved = tuple[npt.NDArray[np.float64], npt.NDArray[np.int32], npt.NDArray[np.float64]]
HONEST_MESH = cpu.cpu_mesh  # the renderer's own mesh stage, before a test breaks it


def _skip_first_face(instance: MeshInstance) -> Resolved:
    vertices, faces, normals = HONEST_MESH(instance)
    return vertices, faces[1:], normals


def _auto_scale_off(instance: MeshInstance) -> Resolved:
    vertices, faces, normals = HONEST_MESH(instance)
    return vertices * 1.05, faces, normals


def _normals_not_area_weighted(instance: MeshInstance) -> Resolved:
    vertices, faces, _ = HONEST_MESH(instance)
    v = vertices[faces]
    unit = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    unit /= np.maximum(np.linalg.norm(unit, axis=1, keepdims=True), 1e-300)
    normals = np.zeros_like(vertices)
    for k in range(3):
        np.add.at(normals, faces[:, k], unit)
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    return vertices, faces, normals


MUTANTS = {
    "skip-first-face": _skip_first_face,
    "auto-scale-off": _auto_scale_off,
    "normals-not-area-weighted": _normals_not_area_weighted,
}
COW = next(p for p in library_paths(["mesh"]) if p.stem == "cgal_cow")


@pytest.mark.gl
@pytest.mark.parametrize("mutant", MUTANTS)
def test_independence_mesh_stage_bug_of_the_renderer_fails_the_cross_check(
    mutant: str, moderngl_renderer: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    scene = load_scene(COW)
    reference = moderngl_renderer.render(scene)
    honest = cpu.render_scene(scene, MODES["lab"])
    assert compare(honest, reference, "moderngl", scene, tolerance_for(scene)).passed
    scene_geometry.cache_clear()
    monkeypatch.setattr(cpu, "cpu_mesh", MUTANTS[mutant])
    try:
        broken = cpu.render_scene(scene, MODES["lab"])
    finally:
        scene_geometry.cache_clear()
    result = compare(broken, reference, "moderngl", scene, tolerance_for(scene))
    assert not result.passed, f"mesh/{COW.stem}: {mutant} passed: {result.verdict_reason}"
