"""The mesh stage's speed: CGAL's armadillo (52k triangles) lit and drawn 500x500 by the CPU renderer and by
moderngl on the same machine (pytest-benchmark, `make bench`)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest

from crosscheck.renderers.cpu import render_scene
from scenes import library_paths, load_scene
from scenes.geometry import scene_geometry

ARMADILLO = next(p for p in library_paths(["mesh"]) if p.stem == "cgal_armadillo")


@pytest.fixture(scope="module")
def armadillo() -> Any:
    scene = load_scene(ARMADILLO)
    scene_geometry(scene)  # resolved once (OFF parse, normals), outside the timings
    return scene


@pytest.fixture(scope="module")
def moderngl_renderer() -> Iterator[Any]:
    from crosscheck.renderers import RendererConfig, create_renderer

    renderer = create_renderer("moderngl", RendererConfig("egl"))
    yield renderer
    renderer.release()


def test_bench_armadillo_cpu_renderer(benchmark: Any, armadillo: Any) -> None:
    benchmark(render_scene, armadillo)
    benchmark.extra_info["triangles"] = scene_geometry(armadillo).triangle_count


@pytest.mark.gl
def test_bench_armadillo_moderngl(benchmark: Any, armadillo: Any, moderngl_renderer: Any) -> None:
    # Includes uploading the vertex and index buffers and reading the three attachments back.
    benchmark(moderngl_renderer.render, armadillo)
