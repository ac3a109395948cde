"""The geometry oracle's cost: one pass over the whole library in each snap mode, and CGAL's armadillo alone (52k
triangles, 500x500; the judge pays it once per scene and mode). Meshes are read before the timings and held
for them (scenes.geometry's own cache keeps only the last few), so that the timings are the oracle's alone."""

from __future__ import annotations

from typing import Any

import pytest

import reports.geometry_oracle
from reports.geometry_oracle import GeometryOracle, Snap
from scenes import library_paths, load_scene
from scenes.geometry import scene_geometry
from scenes.model import Scene


def _resolved(monkeypatch: pytest.MonkeyPatch, scenes: list[Scene]) -> None:
    geometry = {scene: scene_geometry(scene) for scene in scenes if scene.is_3d}
    monkeypatch.setattr(reports.geometry_oracle, "scene_geometry", geometry.__getitem__)


@pytest.mark.parametrize("snap", ["lab", "none"])
def test_bench_oracle_library(benchmark: Any, monkeypatch: pytest.MonkeyPatch, snap: Snap) -> None:
    scenes = [load_scene(p) for p in library_paths()]
    _resolved(monkeypatch, scenes)
    benchmark.pedantic(lambda: [GeometryOracle.from_scene(s, snap) for s in scenes], rounds=3, iterations=1)


def test_bench_oracle_armadillo(benchmark: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    scene = load_scene(next(p for p in library_paths(["mesh"]) if p.stem == "cgal_armadillo"))
    _resolved(monkeypatch, [scene])
    benchmark.pedantic(GeometryOracle.from_scene, args=(scene, "lab"), rounds=5, iterations=1)
