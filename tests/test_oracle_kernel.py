"""The oracle's C++ per-sample passes (reports/_oracle_kernel) against their numpy formulation
(tests/oracle_reference.py), bit for bit: coverage, ties and edge distances on library scenes, random triangle
soups (integer and not, small and large, inside and far outside the image), and the exact orientation sign
against Python's rationals."""

from __future__ import annotations

import random
from fractions import Fraction

import numpy as np
import numpy.typing as npt
import pytest

from reports import _oracle_kernel
from reports import geometry_oracle as oracle
from scenes.loader import library_paths, load_scene
from tests import oracle_reference as reference

# Library scenes whose per-sample passes are compared (the numpy formulation is slow on the large meshes): every
# 2D stage, and 3D scenes with clipped, culled, degenerate, subpixel and textured triangles.
SCENES = (
    "lines",
    "triangles",
    "interpolation",
    "zbuffer/",
    "projection/",
    "mesh/cgal_cow",
    "extremes/",
    "texture/floor",
)


def _inputs(triangles: npt.NDArray[np.float64], width: int, height: int) -> dict[str, npt.NDArray[np.generic]]:
    """The arrays `reports.geometry_oracle._evaluate` hands the passes, for triangles [T, 3, 2] (lab frame)."""
    finite = np.isfinite(triangles).all(axis=(1, 2))
    integral = finite & (triangles == np.round(triangles)).all(axis=(1, 2))
    safe = np.where(finite[:, None, None], triangles, 0)
    exact = integral & (np.abs(safe) < oracle._EXACT_INTEGER).all(axis=(1, 2))
    a, b, c = (np.nan_to_num(triangles[:, k]) for k in range(3))
    orientation, _ = oracle._orient(a, b, c, exact)
    corners = np.ascontiguousarray(np.where(finite[:, None, None], triangles, np.nan))
    extent = oracle._extent(corners)
    lo, hi = oracle._boxes_of(extent, 0.0, width, height)
    wide_lo, wide_hi = oracle._boxes_of(extent, oracle.DISTANCE_RADIUS, width, height)
    counted = np.flatnonzero(finite & (orientation != 0)).astype(np.int64)
    return {
        "corners": corners,
        "lo": lo,
        "hi": hi,
        "wide_lo": wide_lo,
        "wide_hi": wide_hi,
        "exact": exact,
        "orientation": orientation,
        "counted": counted,
        "finite": np.flatnonzero(finite).astype(np.int64),
    }


def _assert_passes_agree(triangles: npt.NDArray[np.float64], width: int, height: int) -> None:
    arrays = _inputs(np.asarray(triangles, np.float64), width, height)
    corners, lo, hi, exact, orientation = (arrays[k] for k in ("corners", "lo", "hi", "exact", "orientation"))
    assert isinstance(corners, np.ndarray)
    fast = oracle._coverage(corners, arrays["counted"], lo, hi, exact, orientation, width, height)
    slow = reference._coverage(corners, arrays["counted"], lo, hi, exact, orientation, width)
    fast_order = np.lexsort((fast.primitive, fast.flat))
    slow_order = np.lexsort((slow.primitive, slow.flat))
    np.testing.assert_array_equal(fast.flat[fast_order], slow.flat[slow_order])
    np.testing.assert_array_equal(fast.primitive[fast_order], slow.primitive[slow_order])
    assert fast.values[fast_order].tobytes() == slow.values[slow_order].tobytes()
    for name in ("tie_x", "tie_y", "tie_primitive", "tie_on"):  # both by triangle, row, column
        np.testing.assert_array_equal(getattr(fast, name), getattr(slow, name), err_msg=name)

    tie_flat = fast.tie_y.astype(np.int64) * width + fast.tie_x
    best, nearest = _oracle_kernel.nearest_edges(
        corners,
        arrays["wide_lo"],
        arrays["wide_hi"],
        arrays["finite"],
        oracle.DISTANCE_RADIUS,
        oracle._LARGE_BOX,
        width,
        height,
        tie_flat,
        fast.tie_primitive,
    )
    slow_best, slow_nearest = reference.nearest_edges(
        corners,
        lo,
        hi,
        arrays["wide_lo"],
        arrays["wide_hi"],
        exact,
        oracle.DISTANCE_RADIUS,
        width,
        height,
        tie_flat,
        fast.tie_primitive,
    )
    assert best.tobytes() == slow_best.tobytes()
    np.testing.assert_array_equal(nearest, slow_nearest)
    _assert_bookkeeping_agrees(np.asarray(triangles, np.float64), arrays, fast, width, height)


def _assert_bookkeeping_agrees(
    triangles: npt.NDArray[np.float64],
    arrays: dict[str, npt.NDArray[np.generic]],
    cover: oracle._Coverage,
    width: int,
    height: int,
) -> None:
    """The per-pixel bookkeeping over the passes' samples: shared edges, counts with least and greatest ids, and
    the depth order (z from made-up corner depths with equal and NaN ones, as the lab's z is interpolated)."""
    usable = np.zeros(len(triangles), bool)
    usable[arrays["counted"]] = True
    shared, edges = oracle._shared_edges(triangles, usable)
    slow_shared, slow_edges = reference.shared_edges(triangles, usable)
    np.testing.assert_array_equal(shared, slow_shared)
    assert edges.tobytes() == slow_edges.tobytes()

    pixels = width * height
    fast_arrays = [np.zeros(pixels, np.int32), np.full(pixels, 2**31 - 1, np.int32), np.full(pixels, -1, np.int32)]
    slow_arrays = [a.copy() for a in fast_arrays]
    oracle._accumulate(cover.flat, cover.primitive, *fast_arrays)
    reference.accumulate(cover.flat, cover.primitive, *slow_arrays)
    for fast, slow in zip(fast_arrays, slow_arrays, strict=True):
        np.testing.assert_array_equal(fast, slow)
    count, greatest = np.zeros(pixels, np.int32), np.full(pixels, -1, np.int32)
    oracle._accumulate(cover.flat, cover.primitive, count, None, greatest)  # no least wanted: the rest the same
    np.testing.assert_array_equal(count, slow_arrays[0])
    np.testing.assert_array_equal(greatest, slow_arrays[2])

    inside_count, last_inside = fast_arrays[0], fast_arrays[2]
    rng = np.random.default_rng(len(triangles))
    depths = rng.choice([1.0, 2.0, 2.5, -3.0], size=(len(triangles), 3))  # few values: equal z at many pixels
    depths[::7] = np.nan
    _, area = oracle._orient(*(np.nan_to_num(triangles[:, k]) for k in range(3)), np.asarray(arrays["exact"], bool))
    weights = cover.values[:, [1, 2, 0]] / np.where(area[cover.primitive] != 0, area[cover.primitive], 1.0)[:, None]
    for z in ((weights * depths[cover.primitive]).sum(axis=1), np.zeros(len(cover.flat))):
        rows = (cover.flat, cover.primitive, z)
        front, gap = oracle._depth_order(rows, last_inside, inside_count)
        with np.errstate(invalid="ignore"):  # numpy's minimum warns of the NaN it propagates
            slow_front, slow_gap = reference.depth_order(rows, last_inside, inside_count)
        np.testing.assert_array_equal(front, slow_front)
        assert gap.tobytes() == slow_gap.tobytes()


def _library_scenes() -> list[str]:
    return [str(p) for p in library_paths() if any(key in p.as_posix() for key in SCENES)]


@pytest.mark.parametrize("path", _library_scenes(), ids=lambda p: p.split("/scenes/")[-1].removesuffix(".toml"))
def test_kernel_matches_numpy_on_library_scene(path: str) -> None:
    scene = load_scene(path)
    for snap in oracle.SNAPS if scene.is_3d else ("lab",):
        projected = oracle._project_scene(scene, snap) if scene.is_3d else oracle._scene_2d(scene)
        _assert_passes_agree(projected.triangles, scene.width, scene.height)


@pytest.mark.parametrize("seed", range(12))
def test_kernel_matches_numpy_on_random_triangles(seed: int) -> None:
    rng = np.random.default_rng(seed)
    width, height = int(rng.integers(8, 48)), int(rng.integers(8, 48))
    count = int(rng.integers(1, 60))
    scale = [1.0, 0.5, 40.0, 1e6][seed % 4]  # pixel-sized, subpixel, larger than the image, far outside it
    centres = rng.uniform(-4, max(width, height) + 4, (count, 1, 2))
    triangles = centres + rng.normal(0, scale, (count, 3, 2))
    if seed % 3 == 0:
        triangles = np.round(triangles)  # integer corners: exact float64 edge functions
    if seed % 3 == 1:
        triangles = np.round(triangles * 4) / 4  # quarter pixels: centres on edges, not exactly integral
    triangles[0, 2] = triangles[0, 0] + 0.5 * (triangles[0, 1] - triangles[0, 0])  # a degenerate one
    if count > 2:
        triangles[1, 0] = np.nan  # one with no image
    _assert_passes_agree(triangles, width, height)


def test_exact_orientation_sign_matches_rationals() -> None:
    rng = random.Random(7)
    for _ in range(4000):
        scale = 10.0 ** rng.randint(-8, 12)
        a = (rng.uniform(-1, 1) * scale, rng.uniform(-1, 1) * scale)
        b = (rng.uniform(-1, 1) * scale, rng.uniform(-1, 1) * scale)
        t = rng.choice([0.5, 1 / 3, rng.random(), 2.0, -1.0])
        p = [a[k] + t * (b[k] - a[k]) for k in range(2)]  # on the line, up to rounding
        if rng.random() < 0.3:
            p[rng.randrange(2)] += rng.choice([-1, 1]) * abs(p[0]) * 2.0**-52
        ax, ay, bx, by, px, py = (Fraction(v) for v in (*a, *b, *p))
        exact = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
        expected = (exact > 0) - (exact < 0)
        assert _oracle_kernel.exact_orientation_sign(*a, *b, *p) == expected, (a, b, p)


def test_kernel_rejects_a_box_outside_the_image() -> None:
    corners = np.array([[[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]])
    lo, hi = np.array([[0, 0]], np.int32), np.array([[4, 4]], np.int32)
    ids = np.array([0], np.int64)
    with pytest.raises(ValueError, match="leaves the 4x4 image"):
        _oracle_kernel.coverage(corners, lo, hi, ids, np.ones(1, np.uint8), np.ones(1, np.int8), 4, 4)
    with pytest.raises(ValueError, match="triangle id 3"):
        _oracle_kernel.coverage(corners, lo, hi, ids + 3, np.ones(1, np.uint8), np.ones(1, np.int8), 8, 8)
    with pytest.raises(ValueError, match="outside the image"):
        _oracle_kernel.nearest_edges(corners, lo, hi, ids, 2.0, 1024, 8, 8, np.array([64]), np.array([0], np.int32))


def test_bookkeeping_rejects_samples_outside_the_image_and_mismatched_arrays() -> None:
    count, least, greatest = np.zeros(4, np.int32), np.zeros(4, np.int32), np.zeros(4, np.int32)
    with pytest.raises(ValueError, match="sample 4 is not one of the 4 pixels"):
        _oracle_kernel.accumulate(np.array([4], np.int64), np.array([0], np.int32), count, least, greatest)
    with pytest.raises(ValueError, match="differ in length"):
        _oracle_kernel.accumulate(np.array([0, 1], np.int64), np.array([0], np.int32), count, least, greatest)
    front, gap = np.zeros(4, np.int32), np.zeros(4)
    with pytest.raises(ValueError, match="sample -1 is not one of the 4 pixels"):
        _oracle_kernel.depth_order(np.array([-1]), np.array([0], np.int32), np.zeros(1), count, front, gap)
    with pytest.raises(ValueError, match="one value per triangle"):
        _oracle_kernel.shared_edges(np.zeros((2, 3, 2)), np.ones(1, np.uint8))
    assert not count.any() and not front.any()  # nothing written before the check
