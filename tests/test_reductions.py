"""reports.reductions against numpy's own reductions, whose results it must reproduce exactly, and the judge's
±1 px match looked at only where a verdict needs it."""

from __future__ import annotations

import numpy as np
import pytest

from reports.judge import matches_within_a_pixel
from reports.reductions import all_of, any_of, channel_max, channel_mean, reduce_axes

SHAPES_AND_AXES = [
    ((7, 3), -1),
    ((5, 4, 3), -1),
    ((6, 3, 2), 1),
    ((6, 3, 2), (1, 2)),
    ((0, 3, 2), (1, 2)),
    ((4, 0), -1),
]


@pytest.mark.parametrize(("shape", "axes"), SHAPES_AND_AXES)
def test_minima_and_maxima_are_numpys_nan_included(shape: tuple[int, ...], axes: int | tuple[int, ...]) -> None:
    values = np.random.default_rng(1).normal(size=shape)
    if values.size:
        values.flat[::5] = np.nan  # propagated as numpy's min and max propagate it
        values.flat[1::7] = -0.0
    if values.size == 0 and values.shape[-1] == 0:
        pytest.skip("numpy's min has no identity for an empty axis")
    if values.size == 0:
        assert reduce_axes(np.maximum, values, axes).shape == values.max(axis=axes).shape
        return
    assert np.array_equal(reduce_axes(np.minimum, values, axes), values.min(axis=axes), equal_nan=True)
    assert np.array_equal(reduce_axes(np.maximum, values, axes), values.max(axis=axes), equal_nan=True)


@pytest.mark.parametrize(("shape", "axes"), SHAPES_AND_AXES)
def test_logical_reductions_are_numpys(shape: tuple[int, ...], axes: int | tuple[int, ...]) -> None:
    mask = np.random.default_rng(2).random(shape) < 0.8
    assert np.array_equal(all_of(mask, axes), mask.all(axis=axes))
    assert np.array_equal(any_of(~mask, axes), (~mask).any(axis=axes))
    assert all_of(mask, axes).dtype == np.bool_


def test_channel_max_and_mean_are_numpys() -> None:
    rng = np.random.default_rng(3)
    image = rng.integers(-255, 256, (9, 11, 3)).astype(np.int16)
    assert np.array_equal(channel_max(image), image.max(axis=2)) and channel_max(image).dtype == np.int16
    ssim_map = rng.random((9, 11, 3)).astype(np.float32)
    assert np.array_equal(channel_mean(ssim_map), np.asarray(ssim_map, np.float64).mean(axis=2))
    pixels = rng.integers(0, 256, (9, 11, 3)).astype(np.uint8)
    assert np.array_equal(channel_mean(pixels), pixels.astype(np.float64).mean(axis=2))


def _matches_everywhere(a: np.ndarray, b: np.ndarray, lsb: int) -> np.ndarray:
    """The ±1 px match by its definition: b shifted by every offset of the 3 x 3 neighbourhood (edge-clamped)."""

    def one_way(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        height, width = x.shape[:2]
        padded = np.pad(y.astype(np.int16), ((1, 1), (1, 1), (0, 0)), mode="edge")
        found = np.zeros((height, width), bool)
        for dy in range(3):
            for dx in range(3):
                found |= np.abs(x.astype(np.int16) - padded[dy : dy + height, dx : dx + width]).max(axis=2) <= lsb
        return found

    return one_way(a, b) & one_way(b, a)


@pytest.mark.parametrize("lsb", [0, 1])
def test_the_judges_neighbourhood_match_looks_only_where_asked(lsb: int) -> None:
    """The judge matches a pixel within ±1 px only where a verdict needs it (pixels over the LSB); there it is the
    definition's answer, at the image's borders too, and elsewhere False."""
    rng = np.random.default_rng(4)
    for _ in range(50):
        height, width = (int(n) for n in rng.integers(1, 9, 2))
        a, b = (rng.integers(0, 4, (height, width, 3)).astype(np.uint8) for _ in range(2))
        where = rng.random((height, width)) < 0.5
        expected = _matches_everywhere(a, b, lsb)
        assert np.array_equal(matches_within_a_pixel(a, b, lsb), expected)
        assert np.array_equal(matches_within_a_pixel(a, b, lsb, where), expected & where)
