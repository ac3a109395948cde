"""Speed of the C++ core (pytest-benchmark, `make bench`): never asserted by timed tests."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import cpu_renderer as cr

SIZE = 500
COUNT = 10_000


def random_triangles(seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """COUNT triangles of about 50 pixels: a random vertex plus two random offsets up to 12 px."""
    rng = np.random.default_rng(seed)
    origin = rng.integers(0, SIZE, (COUNT, 1, 2))
    offsets = rng.integers(-12, 13, (COUNT, 2, 2))
    xy = np.concatenate([origin, origin + offsets], axis=1).astype(np.int32)
    rgb = rng.integers(0, 256, (COUNT, 3, 3), dtype=np.uint8)
    return np.ascontiguousarray(xy), rgb


@pytest.mark.parametrize("fill", ["FLAT", "BARYCENTRIC", "INCREMENTAL"])
def test_bench_10k_triangles_500x500(benchmark: Any, fill: str) -> None:
    xy, rgb = random_triangles()
    image = cr.ImageDrawable(SIZE, SIZE)

    def draw() -> None:
        image.triangles(xy, rgb, getattr(cr.TriangleFill, fill))

    benchmark(draw)
    benchmark.extra_info["triangles"] = COUNT


def test_bench_mean_triangle_size_is_about_50_pixels() -> None:
    # Not a timing: checks that the benchmark's triangles are the size the benchmark claims.
    xy, rgb = random_triangles()
    total = 0
    for i in range(0, COUNT, 100):
        image = cr.ImageDrawable(SIZE, SIZE)
        image.triangles(xy[i : i + 1], rgb[i : i + 1], cr.TriangleFill.FLAT)
        total += int((image.primitive_ids == 0).sum())
    assert 35 <= total / (COUNT // 100) <= 70


def test_bench_10k_lines_500x500(benchmark: Any) -> None:
    rng = np.random.default_rng(1)
    xy = rng.integers(0, SIZE, (COUNT, 2, 2)).astype(np.int32)
    rgb = rng.integers(0, 256, (COUNT, 2, 3), dtype=np.uint8)
    image = cr.ImageDrawable(SIZE, SIZE)
    benchmark(lambda: image.lines(xy, rgb))
