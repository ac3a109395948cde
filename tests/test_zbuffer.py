"""zbuffer stage: the lab's depth test (question 6), order independence, depth interpolation."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from cpu_renderer import ImageDrawableZBuffer, TriangleFill

TRIANGLES = [
    (((5, 5), (40, 8), (20, 40)), (255, 0, 0), 3.0),
    (((15, 2), (45, 30), (8, 35)), (0, 255, 0), 2.0),
    (((2, 20), (30, 44), (44, 12)), (0, 0, 255), 4.0),
]


def draw(order: tuple[int, ...]) -> ImageDrawableZBuffer:
    image = ImageDrawableZBuffer(48)
    image.fill((255, 255, 255))
    for i in order:
        (u0, u1, u2), c, z = TRIANGLES[i]
        image.triangle(u0, u1, u2, c, c, c, z, z, z, TriangleFill.FLAT)
    return image


def test_zbuffer_image_is_the_same_whatever_the_drawing_order() -> None:
    first = draw((0, 1, 2))
    for order in itertools.permutations(range(3)):
        image = draw(order)
        assert np.array_equal(image.pixels, first.pixels), order
        assert np.array_equal(image.depth, first.depth), order


def test_zbuffer_nearest_wins_and_depth_starts_at_infinity() -> None:
    image = draw((2, 0, 1))
    assert np.isinf(image.depth[47, 47]) and image.depth.dtype == np.float32
    assert image.get_pixel((17, 20)) == (0, 255, 0) and image.depth[20, 17] == 2.0  # green (z = 2) over red


def test_zbuffer_rejects_depth_at_or_behind_zero_and_keeps_the_first_of_equals() -> None:
    image = ImageDrawableZBuffer(8)
    image.line((0, 0), (7, 0), (255, 0, 0), (255, 0, 0), 0.0, 0.0)  # z = 0: never written (0 < z)
    assert image.get_pixel((3, 0)) == (0, 0, 0) and np.isinf(image.depth[0, 3])
    image.line((0, 1), (7, 1), (255, 0, 0), (255, 0, 0), 1.0, 1.0)
    image.line((0, 1), (7, 1), (0, 255, 0), (0, 255, 0), 1.0, 1.0)  # equal depth: the first stays (GL_LESS)
    assert image.get_pixel((3, 1)) == (255, 0, 0)


@pytest.mark.parametrize("fill", [TriangleFill.BARYCENTRIC, TriangleFill.INCREMENTAL])
def test_zbuffer_depth_interpolated_like_colour(fill: TriangleFill) -> None:
    image = ImageDrawableZBuffer(40)
    image.triangle((0, 0), (30, 0), (0, 30), (0, 0, 0), (0, 0, 0), (0, 0, 0), 1.0, 4.0, 7.0, fill)
    # Depth is a plane in screen space: z = 1 + x/10 + y/5 at every pixel centre inside.
    ys, xs = np.nonzero(np.isfinite(image.depth))
    expected = 1.0 + xs / 10.0 + ys / 5.0
    tolerance = 1e-6 if fill == TriangleFill.BARYCENTRIC else 0.2  # incremental: half a pixel's gradient per end
    assert np.abs(image.depth[ys, xs] - expected).max() <= tolerance


def test_zbuffer_line_depth_by_alpha() -> None:
    image = ImageDrawableZBuffer(20)
    image.line((0, 5), (10, 5), (0, 0, 0), (0, 0, 0), 2.0, 4.0)
    assert image.depth[5, 0] == 2.0 and image.depth[5, 10] == 4.0 and image.depth[5, 5] == pytest.approx(3.0)
