"""Stage `lines`: the lab's Bresenham segments (questions 1 and 2)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import cpu_renderer as cr
from tests.oracles import canonical_bresenham, lab_alpha, lab_bresenham

coordinate = st.integers(-40, 80)
point = st.tuples(coordinate, coordinate)


def pixels(u0: tuple[int, int], u1: tuple[int, int]) -> list[tuple[int, int]]:
    return [tuple(p.u) for p in cr.bresenham(u0, u1)]  # type: ignore[misc]


# One segment per octant from (0, 0), written out by hand: every pixel, in order from the first endpoint.
OCTANTS = {
    "x+y+ shallow": ((0, 0), (5, 2), [(0, 0), (1, 0), (2, 1), (3, 1), (4, 2), (5, 2)]),
    "x+y+ steep": ((0, 0), (2, 5), [(0, 0), (0, 1), (1, 2), (1, 3), (2, 4), (2, 5)]),
    "x-y+ steep": ((0, 0), (-2, 5), [(0, 0), (0, 1), (-1, 2), (-1, 3), (-2, 4), (-2, 5)]),
    "x-y+ shallow": ((0, 0), (-5, 2), [(0, 0), (-1, 0), (-2, 1), (-3, 1), (-4, 2), (-5, 2)]),
    "x-y- shallow": ((0, 0), (-5, -2), [(0, 0), (-1, 0), (-2, -1), (-3, -1), (-4, -2), (-5, -2)]),
    "x-y- steep": ((0, 0), (-2, -5), [(0, 0), (0, -1), (-1, -2), (-1, -3), (-2, -4), (-2, -5)]),
    "x+y- steep": ((0, 0), (2, -5), [(0, 0), (0, -1), (1, -2), (1, -3), (2, -4), (2, -5)]),
    "x+y- shallow": ((0, 0), (5, -2), [(0, 0), (1, 0), (2, -1), (3, -1), (4, -2), (5, -2)]),
}


@pytest.mark.parametrize("octant", list(OCTANTS), ids=[f"lines-octant-{k}" for k in OCTANTS])
def test_lines_each_octant_exact_pixels(octant: str) -> None:
    u0, u1, expected = OCTANTS[octant]
    assert pixels(u0, u1) == expected


def test_lines_lab_example_36_pixels_both_endpoints() -> None:
    result = cr.bresenham((10, 10), (45, 32))
    assert len(result) == 36
    assert tuple(result[0].u) == (10, 10) and tuple(result[-1].u) == (45, 32)
    assert result[0].alpha == 0.0 and result[-1].alpha == 1.0
    alphas = [p.alpha for p in result]
    assert alphas == sorted(alphas)


def test_lines_zero_length_is_one_pixel() -> None:
    result = cr.bresenham((7, 3), (7, 3))
    assert [tuple(p.u) for p in result] == [(7, 3)]
    assert result[0].alpha == 0.0


@given(point, point)
def test_lines_same_pixels_whichever_endpoint_first(u0: tuple[int, int], u1: tuple[int, int]) -> None:
    forward = pixels(u0, u1)
    backward = pixels(u1, u0)
    assert set(forward) == set(backward)
    assert forward == backward[::-1]


@given(point, point)
def test_lines_match_the_lab_loop_from_the_canonical_endpoint(u0: tuple[int, int], u1: tuple[int, int]) -> None:
    result = pixels(u0, u1)
    assert set(result) == canonical_bresenham(u0, u1)
    assert len(result) == max(abs(u1[0] - u0[0]), abs(u1[1] - u0[1])) + 1
    assert result[0] == u0 and result[-1] == u1


def test_lines_the_lab_loop_itself_depends_on_direction() -> None:
    # Why the canonical start exists: the handout's loop breaks ties towards where it starts.
    assert set(lab_bresenham(2, -9, 4, -5)) != set(lab_bresenham(4, -5, 2, -9))
    assert set(pixels((2, -9), (4, -5))) == set(pixels((4, -5), (2, -9)))


@given(point, point)
def test_lines_alpha_is_the_lab_distance_ratio(u0: tuple[int, int], u1: tuple[int, int]) -> None:
    for p in cr.bresenham(u0, u1):
        assert p.alpha == pytest.approx(lab_alpha(tuple(p.u), u0, u1), abs=1e-12)  # type: ignore[arg-type]


@given(point, point)
def test_lines_window_keeps_exactly_the_inside_pixels(u0: tuple[int, int], u1: tuple[int, int]) -> None:
    window = (0, 0, 31, 23)
    clipped = [tuple(p.u) for p in cr.bresenham(u0, u1, window)]
    inside = [p for p in pixels(u0, u1) if 0 <= p[0] <= 31 and 0 <= p[1] <= 23]
    assert clipped == inside


def test_lines_huge_segment_is_clipped_without_walking_it() -> None:
    # 2e9 pixels long: walking it would take minutes and gigabytes; the closed form visits only the image.
    image = cr.ImageDrawable(64, 48)
    image.line((-1_000_000_000, -999_999_990), (1_000_000_000, 1_000_000_010), (255, 0, 0))
    drawn = [tuple(p) for p in np.argwhere(image.primitive_ids == 0)]
    assert drawn == [(x + 10, x) for x in range(38)]  # (row, column) on y = x + 10 until the bottom row


def test_lines_constant_colour_and_primitive_ids() -> None:
    image = cr.ImageDrawable(50, 50)
    image.fill((0, 0, 0))
    image.line((10, 10), (45, 32), (255, 255, 255))
    white = np.all(image.pixels == 255, axis=2)
    assert white.sum() == 36
    assert np.array_equal(white, image.primitive_ids == 0)
    assert image.next_primitive_id == 1


def test_lines_interpolated_colour_follows_alpha() -> None:
    image = cr.ImageDrawable(50, 50)
    image.fill((255, 255, 255))
    image.line((10, 10), (45, 32), (0, 255, 0), (0, 0, 255))
    assert image.get_pixel((10, 10)) == (0, 255, 0)
    assert image.get_pixel((45, 32)) == (0, 0, 255)
    for p in cr.bresenham((10, 10), (45, 32)):
        expected = cr.Color.interpolate_linear((0, 255, 0), (0, 0, 255), p.alpha)
        assert image.get_pixel(p.u) == (expected.r, expected.g, expected.b)


@pytest.mark.parametrize(
    ("c0", "c1", "alpha", "expected"),
    [
        ((255, 0, 0), (0, 0, 255), 0.4, (153, 0, 102)),  # the lab's magenta example
        ((0, 0, 0), (255, 255, 255), 0.5, (128, 128, 128)),  # 127.5 rounds to nearest (up)
        ((10, 20, 30), (200, 100, 0), 0.0, (10, 20, 30)),
        ((10, 20, 30), (200, 100, 0), 1.0, (200, 100, 0)),
        ((10, 20, 30), (200, 100, 0), 7.0, (200, 100, 0)),  # alpha clamps to [0, 1]
    ],
)
def test_lines_interpolate_linear(
    c0: tuple[int, int, int], c1: tuple[int, int, int], alpha: float, expected: tuple[int, int, int]
) -> None:
    assert tuple(cr.Color.interpolate_linear(c0, c1, alpha)) == expected


def test_lines_off_image_never_write_out_of_bounds() -> None:
    image = cr.ImageDrawable(8, 6)
    image.fill((1, 2, 3))
    image.line((-50, -50), (-10, -3), (255, 0, 0))  # wholly outside
    assert np.all(image.pixels == (1, 2, 3))
    image.line((-3, 2), (20, 2), (255, 0, 0))
    assert [tuple(p) for p in np.argwhere(image.primitive_ids == 1)] == [(2, x) for x in range(8)]
