"""The geometry judge's facts about a scene's union of triangles: which tie pixels every consistent fill rule gives
to some triangle (a crack when left undrawn). Hand-built cases, then the vectorised computation against a direct
per-pixel reading of its definition on random fans and folds."""

from __future__ import annotations

import math
from collections.abc import Sequence
from fractions import Fraction

import numpy as np
import numpy.typing as npt
import pytest

from reports.geometry_judge import _union_interior_near, _union_interior_ties
from reports.geometry_oracle import GeometryOracle
from scenes.model import CameraSpec, Scene, Triangle2D, Triangle3D

WHITE = (255, 255, 255)
Corners = tuple[tuple[int, int], tuple[int, int], tuple[int, int]]


def _oracle(triangles: Sequence[Corners], size: tuple[int, int]) -> GeometryOracle:
    scene = Scene(
        name="hand",
        stage="triangles",
        size=size,
        triangles=tuple(Triangle2D(t, (WHITE, WHITE, WHITE), True) for t in triangles),
    )
    return GeometryOracle.from_scene(scene)


def _direct(oracle: GeometryOracle) -> npt.NDArray[np.bool_]:
    """The definition, pixel by pixel: a corner sample is inside the union when the sectors of the triangles
    meeting there cover every direction (probed between neighbouring sector boundaries); an edge sample when two
    triangles lie on opposite sides of an edge through it that they share (TieEdges.shared)."""
    out = np.zeros((oracle.height, oracle.width), bool)
    ties = oracle.tie_edges
    by_sample: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for x, y, primitive, bits, shared in zip(ties.x, ties.y, ties.primitive, ties.edges, ties.shared, strict=True):
        if bits & (bits - 1) or shared:
            by_sample.setdefault((int(x), int(y)), []).append((int(primitive), int(bits)))
    for (x, y), rows in by_sample.items():
        corner_rows = [(p, b) for p, b in rows if b & (b - 1)]
        edge_rows = [(p, b) for p, b in rows if not b & (b - 1)]
        if corner_rows:
            sectors = []
            for p, bits in corner_rows:
                k = next(k for k in range(3) if bits & (1 << k) and bits & (1 << ((k + 2) % 3)))
                t = oracle.triangles[p]
                a, b, c = t[k], t[(k + 1) % 3], t[(k + 2) % 3]
                sectors.append((math.atan2(b[1] - a[1], b[0] - a[0]), math.atan2(c[1] - a[1], c[0] - a[0])))
            out[y, x] |= _sectors_cover(sectors)
        directions = set()
        for p, bits in edge_rows:
            k = int(math.log2(bits))
            t = oracle.triangles[p]
            a, b, c = t[k], t[(k + 1) % 3], t[(k + 2) % 3]
            side = np.sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
            d = (b - a) * side
            d = d / np.hypot(*d)
            key = (round(float(d[0]), 9) + 0.0, round(float(d[1]), 9) + 0.0)
            if (-key[0] + 0.0, -key[1] + 0.0) in directions:
                out[y, x] = True
            directions.add(key)
    return out


def _sectors_cover(sectors: list[tuple[float, float]]) -> bool:
    """Whether sectors (from one ray to another, the narrower way round) cover every direction: probed between
    every pair of neighbouring sector boundaries farther apart than 1e-9 rad (the judge's tolerance: a gap no
    wider is rounding, as where the last sector's end meets the first's start)."""
    spans = []
    for first, second in sectors:
        width = (second - first) % (2 * math.pi)
        if width > math.pi:
            first, width = second, 2 * math.pi - width
        spans.append((first % (2 * math.pi), width))
    bounds = sorted({s for s, _ in spans} | {(s + w) % (2 * math.pi) for s, w in spans})
    gaps = [(bounds[i], (bounds[(i + 1) % len(bounds)] - bounds[i]) % (2 * math.pi)) for i in range(len(bounds))]
    probes = [start + gap / 2 for start, gap in gaps if gap > 1e-9]
    return all(any((p - s) % (2 * math.pi) <= w for s, w in spans) for p in probes)


def test_a_fan_hub_is_inside_and_its_rim_corners_are_not() -> None:
    hub = (20, 20)
    rim = [(32, 20), (28, 29), (20, 33), (11, 28), (7, 20), (12, 11), (20, 6), (29, 12)]
    oracle = _oracle([(hub, rim[k], rim[(k + 1) % 8]) for k in range(8)], (40, 40))
    inside = _union_interior_ties(oracle)
    assert inside[20, 20]  # the hub: eight sectors all the way round
    assert not any(inside[y, x] for x, y in rim)  # the rim's corners lie on the union's boundary
    assert inside[20, 26] and inside[26, 20]  # on the spokes (20, 20)-(20, 33) and (20, 20)-(32, 20)


def test_an_edge_of_the_union_is_not_inside_but_a_shared_one_is() -> None:
    oracle = _oracle([((0, 0), (8, 0), (8, 8)), ((0, 0), (8, 8), (0, 8))], (10, 10))
    inside = _union_interior_ties(oracle)
    assert inside[4, 4] and inside[2, 2]  # on the shared diagonal
    assert not inside[0, 4] and not inside[4, 8]  # on the square's top and right edges
    assert not inside[0, 0] and not inside[8, 8]  # the diagonal's ends are corners of the square


def test_a_fold_that_sums_to_a_full_turn_but_leaves_a_gap_is_not_inside() -> None:
    # Four triangles meet at (10, 10): two cover the right half-plane's quarter twice, two the left's; their
    # angles sum to 2 pi yet the directions up and down... are covered once and the lower-left quarter never.
    c = (10, 10)
    folds = [(c, (16, 10), (10, 4)), (c, (16, 10), (10, 4)), (c, (10, 16), (16, 10)), (c, (4, 10), (10, 4))]
    oracle = _oracle(folds, (20, 20))
    assert not _union_interior_ties(oracle)[10, 10]
    whole = [(c, (16, 10), (10, 4)), (c, (10, 4), (4, 10)), (c, (4, 10), (10, 16)), (c, (10, 16), (16, 10))]
    assert _union_interior_ties(_oracle(whole, (20, 20)))[10, 10]


@pytest.mark.parametrize("seed", range(12))
def test_the_vectorised_union_matches_the_definition_on_random_fans(seed: int) -> None:
    """Random fans about lattice hubs, some with a triangle left out or doubled: the vectorised reading of every
    tie sample equals the direct one."""
    rng = np.random.default_rng(seed)
    triangles: list[Corners] = []
    for hub_x, hub_y in ((12, 12), (36, 12), (12, 36), (36, 36)):
        count = int(rng.integers(3, 9))
        angles = np.sort(rng.uniform(0, 2 * np.pi, count))
        radius = rng.integers(5, 10, count)
        rim = [
            (hub_x + round(r * math.cos(a)), hub_y + round(r * math.sin(a)))
            for a, r in zip(angles, radius, strict=True)
        ]
        for k in range(count):
            if rng.random() < 0.15:
                continue  # a gap in the fan
            triangle = ((hub_x, hub_y), rim[k], rim[(k + 1) % count])
            triangles.append(triangle)
            if rng.random() < 0.15:
                triangles.append((triangle[0], triangle[2], triangle[1]))  # a fold: the same triangle, turned
    oracle = _oracle(triangles, (48, 48))
    assert len(oracle.tie_edges) > 0
    assert np.array_equal(_union_interior_ties(oracle), _direct(oracle))


def test_the_union_is_computed_once_per_oracle_and_read_only() -> None:
    oracle = _oracle([((0, 0), (8, 0), (8, 8)), ((0, 0), (8, 8), (0, 8))], (10, 10))
    first = _union_interior_ties(oracle)
    assert _union_interior_ties(oracle) is first and not first.flags.writeable


# --- centres near a shared edge (3D: vertices move by snapping) ---------------------------------------------------

BLUR = 2.0**-7  # reports.geometry_judge.SNAP_UNCERTAINTY, the 3D blur of the half-space modes


def _grid_scene(seed: int, size: int = 24, step: float = 3.0) -> Scene:
    """A jittered grid of triangles (orthographic, one world unit a pixel) whose window vertices are off the
    lattice: centres come within BLUR of the shared edges, as on a mesh."""
    rng = np.random.default_rng(seed)
    count = int(size / step) + 1
    half = size / 2
    jitter = rng.uniform(-0.9, 0.9, (count, count, 2))
    points = [
        [(i * step - half + jitter[j, i, 0], j * step - half + jitter[j, i, 1], 5.0) for i in range(count)]
        for j in range(count)
    ]
    triangles = []
    for j in range(count - 1):
        for i in range(count - 1):
            a, b, c, d = points[j][i], points[j][i + 1], points[j + 1][i + 1], points[j + 1][i]
            for corners in ((a, b, c), (a, c, d)) if rng.random() < 0.5 else ((a, b, d), (b, c, d)):
                triangles.append(Triangle3D(corners, (WHITE, WHITE, WHITE), True))
    camera = CameraSpec(projection="orthographic", height=float(size))
    return Scene(name="grid", stage="zbuffer", size=(size, size), triangles_3d=tuple(triangles), camera=camera)


def _covered(triangles: npt.NDArray[np.float64], x: int, y: int) -> bool:
    """The centre (x, y) lies inside or on one of the triangles (lab frame), in exact rational arithmetic."""
    for t in triangles:
        (ax, ay), (bx, by), (cx, cy) = (tuple(Fraction(float(v)) for v in corner) for corner in t)
        signs = [
            (qx - px) * (y - py) - (qy - py) * (x - px)
            for (px, py), (qx, qy) in (((ax, ay), (bx, by)), ((bx, by), (cx, cy)), ((cx, cy), (ax, ay)))
        ]
        if all(s >= 0 for s in signs) or all(s <= 0 for s in signs):
            return True
    return False


def test_a_centre_near_a_shared_edge_is_inside_the_union_and_one_near_its_boundary_is_not() -> None:
    # Two triangles sharing the diagonal of a square whose corners lie a 1/1024 pixel off the lattice.
    off = 2.0**-10
    square = [(-4 + off, -4 + off, 5.0), (4 + off, -4 + off, 5.0), (4 + off, 4 + off, 5.0), (-4 + off, 4 + off, 5.0)]
    scene = Scene(
        name="square", stage="zbuffer", size=(16, 16),
        triangles_3d=(
            Triangle3D((square[0], square[1], square[2]), (WHITE, WHITE, WHITE), True),
            Triangle3D((square[0], square[2], square[3]), (WHITE, WHITE, WHITE), True),
        ),
        camera=CameraSpec(projection="orthographic", height=16.0),
    )  # fmt: skip
    oracle = GeometryOracle.from_scene(scene, "none")
    near = _union_interior_near(oracle, BLUR)
    diagonal = [(k, k) for k in range(5, 12)]  # centres 1/1024 px from the shared diagonal, between its ends
    assert all(oracle.edge_distance[y, x] < BLUR for x, y in diagonal)
    assert all(near[y, x] for x, y in diagonal)
    rim = [(4, 8), (12, 8), (8, 4), (8, 12)]  # as near to the square's own edges: either side is legal
    assert all(oracle.edge_distance[y, x] < BLUR and not near[y, x] for x, y in rim)
    assert not near[4, 4] and not near[12, 12]  # the diagonal's ends, corners of the square
    assert near.sum() == len(diagonal)  # nothing else: every other centre is inside a triangle or outside


@pytest.mark.parametrize("seed", range(6))
def test_a_centre_near_a_shared_edge_stays_covered_when_the_vertices_move(seed: int) -> None:
    """The rule's claim: wherever it says the union covers a centre, every placement of the vertices within the
    blur (here: 20 random ones, and llvmpipe's own 1/256 snapping) still covers it with some triangle."""
    scene = _grid_scene(seed)
    oracle = GeometryOracle.from_scene(scene, "none")
    near = _union_interior_near(oracle, BLUR)
    ys, xs = np.nonzero(near)
    assert len(xs) > 0
    rng = np.random.default_rng(seed)
    vertices, inverse = np.unique(oracle.triangles.reshape(-1, 2), axis=0, return_inverse=True)
    placements = [np.round((vertices + 0.5) * 256) / 256 - 0.5]  # snapped to 1/256 in window coordinates
    placements += [vertices + rng.uniform(-BLUR, BLUR, vertices.shape) / math.sqrt(2) for _ in range(20)]
    for moved in placements:
        triangles = moved[inverse.reshape(-1)].reshape(-1, 3, 2)
        for x, y in zip(xs.tolist(), ys.tolist(), strict=True):
            close = np.abs(triangles - (x, y)).max(axis=(1, 2)) < 8
            assert _covered(triangles[close], x, y), (seed, x, y)


def test_a_centre_near_an_edge_two_triangles_share_from_the_same_side_is_not_inside() -> None:
    # A fold: both triangles lie above their shared edge, so centres just below it are outside the union.
    off = 2.0**-10
    a, b = (-4.0, off, 5.0), (4.0, off, 5.0)
    scene = Scene(
        name="fold", stage="zbuffer", size=(16, 16),
        triangles_3d=(
            Triangle3D((a, b, (0.0, -5.0, 5.0)), (WHITE, WHITE, WHITE), True),
            Triangle3D((a, b, (1.0, -3.0, 5.0)), (WHITE, WHITE, WHITE), True),
        ),
        camera=CameraSpec(projection="orthographic", height=16.0),
    )  # fmt: skip
    oracle = GeometryOracle.from_scene(scene, "none")
    assert all(oracle.edge_distance[8, x] < BLUR for x in range(5, 12))
    assert not _union_interior_near(oracle, BLUR).any()
