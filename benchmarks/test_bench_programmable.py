"""What the template buys (lab part 6): the same triangles drawn with each programmable interpolation compiled
into the rasterizer (inlined) and reached through a function pointer or a std::function per call
(pytest-benchmark, `make bench`). The images are identical; only the dispatch differs."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
import pytest

from cpu_renderer._core import ImageDrawable, TriangleFill
from crosscheck.knobs import DEFAULT_KNOBS
from crosscheck.renderers.cpu import render_scene
from scenes import library_paths, load_scene
from scenes.geometry import scene_geometry

SIZE = 500
TRIANGLES = 2_000
DISPATCHES = ("inlined", "function_pointer", "std_function")
# linear and step blend colours at every step of the lab's incremental fill; posterize transforms every fragment.
VARIANTS = (
    ("linear", TriangleFill.INCREMENTAL),
    ("step", TriangleFill.INCREMENTAL),
    ("posterize", TriangleFill.BARYCENTRIC),
)


def _triangles() -> tuple[npt.NDArray[np.int32], npt.NDArray[np.uint8]]:
    """2000 triangles of about 60 px across (some 1000 pixels each: the pixel loops dominate), random colours,
    seeded."""
    rng = np.random.default_rng(1)
    centres = rng.integers(30, SIZE - 30, (TRIANGLES, 1, 2))
    xy = np.clip(centres + rng.integers(-30, 31, (TRIANGLES, 3, 2)), 0, SIZE - 1).astype(np.int32)
    return np.ascontiguousarray(xy), rng.integers(0, 256, (TRIANGLES, 3, 3), dtype=np.uint8)


XY, RGB = _triangles()


def draw(name: str, fill: TriangleFill, dispatch: str) -> ImageDrawable:
    image = ImageDrawable(SIZE, SIZE)
    image.set_interpolator(name, bands=4, dispatch=dispatch)
    image.triangles(XY, RGB, fill)
    return image


@pytest.mark.parametrize("dispatch", DISPATCHES)
@pytest.mark.parametrize(("name", "fill"), VARIANTS, ids=[v[0] for v in VARIANTS])
def test_bench_programmable_dispatch(benchmark: Any, name: str, fill: TriangleFill, dispatch: str) -> None:
    image = benchmark(draw, name, fill, dispatch)
    benchmark.extra_info["pixels_written"] = int((image.primitive_ids >= 0).sum())
    # The same image whatever the dispatch: the benchmark measures the call, not another result.
    assert np.array_equal(image.pixels, draw(name, fill, "inlined").pixels)


CARTOON_COW = next(p for p in library_paths(["programmable"]) if p.stem == "cartoon_cow")


@pytest.mark.parametrize("dispatch", DISPATCHES)
def test_bench_programmable_cartoon_cow(benchmark: Any, dispatch: str) -> None:
    # A library scene end to end: CGAL's cow lit, cartoon bands and silhouette per fragment, 400x400.
    scene = load_scene(CARTOON_COW)
    scene_geometry(scene)  # resolved once, outside the timings
    frame = benchmark(render_scene, scene, DEFAULT_KNOBS, dispatch)
    assert np.array_equal(frame.color, render_scene(scene).color)
