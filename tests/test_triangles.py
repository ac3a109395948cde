"""Stage `triangles`: the lab's column scanline fill between Bresenham edges (question 3)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cpu_renderer as cr
from tests.oracles import lab_triangle_pixels

W, H = 40, 32
coordinate = st.integers(-15, 55)
vertex = st.tuples(coordinate, coordinate)
triangle = st.tuples(vertex, vertex, vertex)


def drawn(image: cr.ImageDrawable, primitive: int = 0) -> set[tuple[int, int]]:
    return {(int(x), int(y)) for y, x in np.argwhere(image.primitive_ids == primitive)}


def test_triangles_lab_triangle_known_count() -> None:
    image = cr.ImageDrawable(50, 50)
    image.fill((255, 255, 255))
    image.triangle((5, 5), (40, 10), (20, 45), (255, 0, 0))
    red = np.all(image.pixels == (255, 0, 0), axis=2)
    assert red.sum() == 721  # pinned; equal to the brute-force oracle below
    assert red.sum() == len(lab_triangle_pixels(((5, 5), (40, 10), (20, 45)), 50, 50))


def test_triangles_axis_aligned_right_triangle_by_hand() -> None:
    image = cr.ImageDrawable(8, 8)
    image.triangle((1, 1), (4, 1), (1, 4), (9, 9, 9))
    # Columns x = 1..4 from y = 1 down to the hypotenuse y = 5 - x.
    assert drawn(image) == {(x, y) for x in range(1, 5) for y in range(1, 6 - x)}


@settings(max_examples=300)
@given(triangle)
def test_triangles_match_brute_force_oracle(v: tuple[tuple[int, int], ...]) -> None:
    image = cr.ImageDrawable(W, H)
    image.triangle(v[0], v[1], v[2], (0, 0, 0))
    assert drawn(image) == lab_triangle_pixels(v, W, H)  # type: ignore[arg-type]


@given(triangle)
def test_triangles_vertex_order_does_not_change_coverage(v: tuple[tuple[int, int], ...]) -> None:
    reference = None
    for order in ((0, 1, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0), (0, 2, 1), (1, 0, 2)):
        image = cr.ImageDrawable(W, H)
        image.triangle(v[order[0]], v[order[1]], v[order[2]], (0, 0, 0))
        reference = reference or drawn(image)
        assert drawn(image) == reference


@given(triangle)
def test_triangles_closed_form_scanline_equals_the_labs(v: tuple[tuple[int, int], ...]) -> None:
    x_min, lab = cr.scanline_buffer(*v)
    fast = cr.triangle_scanline(*v, x_min, x_min + len(lab) - 1)
    assert len(fast) == len(lab)
    for (lab_low, lab_high), (low, high) in zip(lab, fast, strict=True):
        for a, b in ((lab_low, low), (lab_high, high)):
            assert (tuple(a.u), a.alpha, a.line_index) == (tuple(b.u), b.alpha, b.line_index)


# Edges either side of 2^15 pixels, where the closed form changes from 32-bit to 64-bit division.
long_coordinate = st.integers(-20_000, 20_000) | st.sampled_from([-(2**14), 2**14, 2**15 - 1, 2**15, 2**15 + 1])


@settings(max_examples=40, deadline=None)
@given(st.tuples(*(st.tuples(long_coordinate, long_coordinate),) * 3), st.integers(0, 63))
def test_triangles_closed_form_scanline_equals_the_labs_on_long_edges(
    v: tuple[tuple[int, int], ...], offset: int
) -> None:
    x_min, lab = cr.scanline_buffer(*v)
    first = x_min + min(offset * 97, len(lab) - 1)
    last = min(first + 200, x_min + len(lab) - 1)
    fast = cr.triangle_scanline(*v, first, last)
    assert len(fast) == last - first + 1
    for (lab_low, lab_high), (low, high) in zip(lab[first - x_min : last - x_min + 1], fast, strict=True):
        for a, b in ((lab_low, low), (lab_high, high)):
            assert (tuple(a.u), a.alpha, a.line_index) == (tuple(b.u), b.alpha, b.line_index)


def test_triangles_scanline_buffer_fields() -> None:
    x_min, buffer = cr.scanline_buffer((0, 0), (4, 0), (0, 4))
    assert x_min == 0 and len(buffer) == 5
    low, high = buffer[0]
    assert tuple(low.u) == (0, 0) and low.line_index == 0 and low.alpha == 0.0
    assert tuple(high.u) == (0, 4) and high.line_index == 1 and high.alpha == 1.0


@pytest.mark.parametrize(
    ("name", "vertices", "expected"),
    [
        ("point", ((3, 3), (3, 3), (3, 3)), {(3, 3)}),
        ("horizontal", ((1, 2), (5, 2), (3, 2)), {(x, 2) for x in range(1, 6)}),
        ("vertical", ((2, 1), (2, 6), (2, 3)), {(2, y) for y in range(1, 7)}),
        ("collinear diagonal", ((0, 0), (2, 2), (4, 4)), {(i, i) for i in range(5)}),
    ],
    ids=lambda v: f"triangles-degenerate-{v}" if isinstance(v, str) else "",
)
def test_triangles_degenerate_draw_what_geometry_says(
    name: str, vertices: tuple[tuple[int, int], ...], expected: set[tuple[int, int]]
) -> None:
    image = cr.ImageDrawable(8, 8)
    image.triangle(*vertices, (0, 0, 0))
    assert drawn(image) == expected


def test_triangles_off_image_and_huge_are_clipped() -> None:
    image = cr.ImageDrawable(16, 12)
    image.fill((7, 7, 7))
    image.triangle((-100, -100), (-50, -10), (-80, 50), (255, 0, 0))  # wholly outside
    assert np.all(image.pixels == 7)
    image.triangle((-2_000_000_000, -2_000_000_000), (2_000_000_000, 0), (0, 2_000_000_000), (255, 0, 0))
    assert np.all(image.primitive_ids == 1)  # covers the whole image, in bounded time


def test_triangles_shared_edge_has_no_crack() -> None:
    image = cr.ImageDrawable(48, 48)
    image.triangle((4, 4), (43, 9), (10, 43), (255, 0, 0))
    image.triangle((43, 9), (40, 42), (10, 43), (0, 0, 255))
    both = lab_triangle_pixels(((4, 4), (43, 9), (10, 43)), 48, 48) | lab_triangle_pixels(
        ((43, 9), (40, 42), (10, 43)), 48, 48
    )
    assert drawn(image, 0) | drawn(image, 1) == both
