"""The geometry oracle's cost: one pass over the whole library, and CGAL's armadillo alone (the judge pays it
once per scene and mode)."""

from __future__ import annotations

from typing import Any

from reports.geometry_oracle import GeometryOracle
from scenes import library_paths, load_scene
from scenes.geometry import scene_geometry


def test_bench_oracle_library(benchmark: Any) -> None:
    scenes = [load_scene(p) for p in library_paths()]
    for scene in scenes:
        if scene.is_3d:
            scene_geometry(scene)  # meshes read once, outside the timing
    benchmark.pedantic(lambda: [GeometryOracle.from_scene(s, "lab") for s in scenes], rounds=3, iterations=1)


def test_bench_oracle_armadillo(benchmark: Any) -> None:
    scene = load_scene(next(p for p in library_paths(["mesh"]) if "armadillo" in p.stem))
    scene_geometry(scene)
    benchmark.pedantic(GeometryOracle.from_scene, args=(scene, "lab"), rounds=3, iterations=1)
