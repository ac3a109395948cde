"""The mesh stage's speed (pytest-benchmark, `make bench`): CGAL's armadillo (52k triangles) lit and drawn 500x500
by the CPU renderer in each mode, on one thread and on every core, and by moderngl on the same machine; and the
cost per triangle of a lit UV sphere of about 500,000 triangles (the bench's largest cost-curve mesh)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest

from crosscheck.bench import sphere_scene
from crosscheck.knobs import MODES
from crosscheck.renderers.cpu import cpu_mesh, render_scene
from scenes import library_paths, load_scene
from scenes.geometry import scene_geometry

ARMADILLO = next(p for p in library_paths(["mesh"]) if p.stem == "cgal_armadillo")


@pytest.fixture(scope="module")
def armadillo() -> Any:
    scene = load_scene(ARMADILLO)
    scene_geometry(scene, cpu_mesh)  # resolved once (OFF parse, normals), outside the timings
    return scene


@pytest.fixture(scope="module")
def sphere() -> Any:
    scene = sphere_scene(500_000)
    scene_geometry(scene, cpu_mesh)
    return scene


@pytest.fixture(scope="module")
def moderngl_renderer() -> Iterator[Any]:
    from crosscheck.renderers import RendererConfig, create_renderer

    renderer = create_renderer("moderngl", RendererConfig("egl"))
    yield renderer
    renderer.release()


@pytest.mark.parametrize("threads", [1, 0], ids=["1-thread", "all-cores"])
@pytest.mark.parametrize("mode", list(MODES))
def test_bench_armadillo_cpu_renderer(benchmark: Any, armadillo: Any, mode: str, threads: int) -> None:
    benchmark(render_scene, armadillo, MODES[mode], threads=threads)
    benchmark.extra_info["triangles"] = scene_geometry(armadillo, cpu_mesh).triangle_count


@pytest.mark.parametrize("mode", list(MODES))
def test_bench_sphere_500k_triangles(benchmark: Any, sphere: Any, mode: str) -> None:
    # ns per triangle: the mean time divided by extra_info's triangle count.
    benchmark.pedantic(render_scene, (sphere, MODES[mode]), rounds=5, warmup_rounds=1)
    benchmark.extra_info["triangles"] = scene_geometry(sphere, cpu_mesh).triangle_count


@pytest.mark.gl
def test_bench_armadillo_moderngl(benchmark: Any, armadillo: Any, moderngl_renderer: Any) -> None:
    # Includes uploading the vertex and index buffers and reading the three attachments back.
    benchmark(moderngl_renderer.render, armadillo)
