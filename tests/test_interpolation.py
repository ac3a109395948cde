"""Stage `interpolation`: per-vertex colours, barycentric and incremental (question 4)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import cpu_renderer as cr

RGB3 = ((255, 0, 0), (0, 255, 0), (0, 0, 255))
coordinate = st.integers(0, 63)
vertex = st.tuples(coordinate, coordinate)
channel = st.integers(0, 255)
color = st.tuples(channel, channel, channel)


def draw(vertices: tuple[tuple[int, int], ...], colors: tuple[tuple[int, int, int], ...], fill: cr.TriangleFill,
         size: int = 64) -> cr.ImageDrawable:  # fmt: skip
    image = cr.ImageDrawable(size, size)
    image.triangle(*vertices, *colors, fill)
    return image


def barycentric_numpy(vertices: tuple[tuple[int, int], ...], colors: tuple[tuple[int, int, int], ...],
                      x: int, y: int) -> np.ndarray:  # fmt: skip
    """The lab's determinant ratios, written independently."""
    a, b, c = (np.array(v, float) for v in vertices)
    p = np.array([x, y], float)

    def det(u: np.ndarray, v: np.ndarray) -> float:
        return float(u[0] * v[1] - u[1] * v[0])

    d = det(a - c, b - c)
    weights = np.array([det(p - c, b - c) / d, det(p - c, c - a) / d, det(p - b, a - b) / d])
    return np.asarray(np.clip(np.floor(weights @ np.array(colors, float) + 0.5), 0, 255))


def test_interpolation_vertices_keep_their_colours() -> None:
    vertices = ((5, 5), (40, 10), (20, 45))
    for fill in (cr.TriangleFill.BARYCENTRIC, cr.TriangleFill.INCREMENTAL):
        image = draw(vertices, RGB3, fill, 50)
        for v, c in zip(vertices, RGB3, strict=True):
            assert image.get_pixel(v) == c


def test_interpolation_barycentric_matches_numpy_formula() -> None:
    vertices = ((5, 5), (40, 10), (20, 45))
    image = draw(vertices, RGB3, cr.TriangleFill.BARYCENTRIC, 50)
    for y, x in np.argwhere(image.primitive_ids == 0):
        assert tuple(image.pixels[y, x]) == tuple(barycentric_numpy(vertices, RGB3, int(x), int(y)))


# Triangles whose edges are axis-aligned or at 45°: their Bresenham pixels lie exactly on the edges, so the
# two methods compute the same linear function and differ only by the incremental method's two roundings.
EXACT_EDGE_TRIANGLES = [
    ((2, 2), (60, 2), (2, 60)),
    ((60, 60), (2, 60), (60, 2)),
    ((4, 30), (30, 4), (56, 30)),
    ((10, 10), (10, 50), (50, 50)),
]


@pytest.mark.parametrize("vertices", EXACT_EDGE_TRIANGLES, ids=[f"interpolation-{i}" for i in range(4)])
@given(colors=st.tuples(color, color, color))
def test_interpolation_methods_agree_within_1_lsb_on_exact_edges(
    vertices: tuple[tuple[int, int], ...], colors: tuple[tuple[int, int, int], ...]
) -> None:
    a = draw(vertices, colors, cr.TriangleFill.BARYCENTRIC).pixels.astype(int)
    b = draw(vertices, colors, cr.TriangleFill.INCREMENTAL).pixels.astype(int)
    assert np.abs(a - b).max() <= 1


@settings(max_examples=200)
@given(st.tuples(vertex, vertex, vertex), st.tuples(color, color, color))
def test_interpolation_methods_differ_by_at_most_half_the_gradient(
    vertices: tuple[tuple[int, int], ...], colors: tuple[tuple[int, int, int], ...]
) -> None:
    # An edge pixel is at most 1/2 px from the true edge along its minor axis, and the incremental method gives it
    # the edge's colour there: the error is at most 1/2 the colour gradient (per axis) plus the two roundings.
    v = np.array(vertices, float)
    m = np.array([v[1] - v[0], v[2] - v[0]])
    area2 = abs(np.linalg.det(m))
    assume(area2 >= 20)
    c = np.array(colors, float)
    gradient = np.abs(np.linalg.solve(m, np.array([c[1] - c[0], c[2] - c[0]])))  # [2 axes, 3 channels]
    bound = 0.5 * gradient.sum(axis=0) + 1.0 + 1e-9
    a = draw(vertices, colors, cr.TriangleFill.BARYCENTRIC)
    b = draw(vertices, colors, cr.TriangleFill.INCREMENTAL)
    assert np.array_equal(a.primitive_ids, b.primitive_ids)
    # Barycentric weights go negative on edge pixels outside the true triangle and clamp there; compare inside.
    ys, xs = np.nonzero(a.primitive_ids == 0)
    inside = []
    for x, y in zip(xs, ys, strict=True):
        p = np.array([x, y], float) - v[0]
        w = np.linalg.solve(m.T, p)
        if w.min() >= 0 and w.sum() <= 1:
            inside.append((y, x))
    if not inside:
        return
    rows, cols = np.array(inside).T
    diff = np.abs(a.pixels[rows, cols].astype(int) - b.pixels[rows, cols].astype(int))
    assert np.all(diff <= np.ceil(bound))


def test_interpolation_zero_area_triangle_falls_back_to_incremental() -> None:
    vertices = ((3, 3), (15, 9), (27, 15))
    a = draw(vertices, RGB3, cr.TriangleFill.BARYCENTRIC, 32)
    b = draw(vertices, RGB3, cr.TriangleFill.INCREMENTAL, 32)
    assert np.array_equal(a.pixels, b.pixels)
    assert a.get_pixel((3, 3)) == (255, 0, 0)


def test_interpolation_flat_colours_are_exact() -> None:
    image = draw(((5, 5), (40, 10), (20, 45)), ((9, 99, 199),) * 3, cr.TriangleFill.BARYCENTRIC, 50)
    assert np.all(image.pixels[image.primitive_ids == 0] == (9, 99, 199))
