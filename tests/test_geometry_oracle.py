"""The geometric oracle: hand-written exact-pixel cases, the Bresenham rule, and agreement with the CPU renderer
on the library (the renderer is imported here only, as the second opinion; the oracle itself never imports it)."""

from __future__ import annotations

import ast
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest

from reports.geometry_oracle import GeometryOracle, Snap, bresenham_pixels, check_bresenham
from scenes.loader import library_paths, load_scene
from scenes.model import Line2D, Scene, Triangle2D

ORACLE_SOURCE = Path(__file__).resolve().parent.parent / "reports" / "geometry_oracle.py"
LIBRARY = library_paths()
LIBRARY_IDS = [f"{p.parent.name}/{p.stem}" for p in LIBRARY]
WHITE = (255, 255, 255)


def _cpu() -> tuple[Any, dict[str, Any]]:
    """The CPU renderer's render_scene and mode table, wherever the harness keeps them now."""
    try:
        from crosscheck.knobs import MODES
        from crosscheck.renderers.cpu import render_scene
    except ImportError:
        from cpu_renderer.options import MODES  # type: ignore[no-redef,import-untyped,unused-ignore]
        from cpu_renderer.render import render_scene  # type: ignore[no-redef,import-untyped,unused-ignore]
    return render_scene, MODES


def _triangles_scene(triangles: Sequence[tuple[tuple[int, int], ...]], size: tuple[int, int]) -> Scene:
    return Scene(
        name="hand",
        stage="triangles",
        size=size,
        triangles=tuple(Triangle2D((t[0], t[1], t[2]), (WHITE, WHITE, WHITE), True) for t in triangles),
    )


def _dilated(mask: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    padded = np.pad(mask, 1)
    out = np.zeros_like(mask)
    for dy in range(3):
        for dx in range(3):
            out |= padded[dy : dy + mask.shape[0], dx : dx + mask.shape[1]]
    return out


def test_triangles_oracle_module_imports_neither_the_renderer_nor_gl() -> None:
    tree = ast.parse(ORACLE_SOURCE.read_text(encoding="utf-8"))
    names = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    names += [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert not [m for m in names if m.split(".")[0] in ("cpu_renderer", "moderngl", "pyrender", "crosscheck")]


def test_triangles_square_split_on_its_diagonal_gives_each_tie_to_exactly_one() -> None:
    # A 4x4 square through pixel centres, split on the diagonal (0, 0)-(4, 4): its centres (1, 1)..(3, 3) lie on
    # an edge both triangles share.
    oracle = GeometryOracle.from_scene(_triangles_scene([((0, 0), (4, 0), (4, 4)), ((0, 0), (4, 4), (0, 4))], (6, 6)))
    for i in (1, 2, 3):
        ties = oracle.tie_edges.at(i, i)
        assert sorted(t[0] for t in ties) == [0, 1]
        assert sum(t[2] for t in ties) == 1 and sum(t[3] for t in ties) == 1  # one owner under each rule
        assert oracle.covered_gl[i, i] == 1 and oracle.covered_d3d[i, i] == 1 and oracle.on_shared_edge[i, i]
        assert oracle.inside_count[i, i] == 0 and oracle.owner[i, i] == -1 and oracle.edge_distance[i, i] == 0
    assert oracle.inside_count[1:4, 1:4].sum() == 6 and oracle.owner[1, 3] == 0 and oracle.owner[3, 1] == 1
    # The square's top edge (y = 0) is a top edge: D3D takes it, llvmpipe's rule does not; its bottom edge
    # (y = 4) the other way round; its left edge (x = 0) both.
    assert oracle.covered_d3d[0, 2] == 1 and oracle.covered_gl[0, 2] == 0
    assert oracle.covered_d3d[4, 2] == 0 and oracle.covered_gl[4, 2] == 1
    assert oracle.covered_gl[2, 0] == 1 and oracle.covered_d3d[2, 0] == 1
    assert oracle.covered_gl[2, 4] == 0 and oracle.covered_d3d[2, 4] == 0  # the right edge: neither
    assert oracle.shared_edges.tolist() == [[[0.0, 0.0], [4.0, 4.0]]]


def test_triangles_fan_leaves_no_crack_and_no_double_hit() -> None:
    # Eight triangles around a hub, the rim a convex octagon with integer corners: every centre strictly inside
    # the octagon is covered exactly once under each tie rule; only ties lack a strict owner.
    hub = (20, 20)
    rim = [(32, 20), (28, 29), (20, 33), (11, 28), (7, 20), (12, 11), (20, 6), (29, 12)]
    fan = [(hub, rim[k], rim[(k + 1) % 8]) for k in range(8)]
    oracle = GeometryOracle.from_scene(_triangles_scene(fan, (40, 40)))
    y, x = np.mgrid[0:40, 0:40]
    inside = np.ones((40, 40), bool)
    for k in range(8):
        (ax, ay), (bx, by) = rim[k], rim[(k + 1) % 8]
        inside &= (bx - ax) * (y - ay) - (by - ay) * (x - ax) > 0  # the rim winds clockwise on screen
    assert inside.sum() > 400
    assert (oracle.covered_gl[inside] == 1).all() and (oracle.covered_d3d[inside] == 1).all()
    untouched = inside & (oracle.inside_count == 0)
    assert untouched.any() and (oracle.tie_count[untouched] >= 2).all()  # centres on the spokes, or the hub
    assert oracle.on_shared_edge[untouched].all()


def test_triangles_zero_area_covers_nothing() -> None:
    oracle = GeometryOracle.from_scene(_triangles_scene([((1, 1), (5, 5), (3, 3))], (8, 8)))
    assert oracle.degenerate.tolist() == [True] and oracle.covered_gl.sum() == 0 and len(oracle.tie_edges) == 0


def test_lines_lab_figure_4_has_36_pixels() -> None:
    pixels = bresenham_pixels((10, 10), (45, 32))
    assert len(pixels) == 36 and pixels[0].tolist() == [10, 10] and pixels[-1].tolist() == [45, 32]
    assert check_bresenham(pixels, (10, 10), (45, 32)) == []


@pytest.mark.parametrize(
    ("p0", "p1"), [((0, 0), (7, 3)), ((7, 3), (0, 0)), ((3, 0), (0, 9)), ((0, 5), (5, 0)), ((2, 2), (2, 2))]
)
def test_lines_bresenham_follows_its_rule_and_its_reverse(p0: tuple[int, int], p1: tuple[int, int]) -> None:
    forward, backward = bresenham_pixels(p0, p1), bresenham_pixels(p1, p0)
    assert check_bresenham(forward, p0, p1) == [] and forward[0].tolist() == list(p0)
    assert sorted(map(tuple, forward.tolist())) == sorted(map(tuple, backward.tolist()))


def test_lines_bresenham_checker_rejects_a_missing_last_pixel() -> None:
    pixels = bresenham_pixels((10, 10), (45, 32))[:-1]
    problems = check_bresenham(pixels, (10, 10), (45, 32))
    assert "endpoint (45, 32) missing" in problems and any("expected 36 pixels" in p for p in problems)


def test_lines_bresenham_checker_accepts_either_tie() -> None:
    # (0, 0)-(2, 1): at x = 1 the ideal y is 1/2 exactly.
    assert check_bresenham([(0, 0), (1, 0), (2, 1)], (0, 0), (2, 1)) == []
    assert check_bresenham([(0, 0), (1, 1), (2, 1)], (0, 0), (2, 1)) == []
    assert check_bresenham([(0, 0), (1, 1), (2, 1), (1, 0)], (0, 0), (2, 1)) != []  # two pixels in a column
    assert any("half a pixel" in p for p in check_bresenham([(0, 0), (1, 1), (2, 2), (3, 2)], (0, 0), (3, 1)))


def test_lines_clipped_to_the_image_without_walking_the_rest() -> None:
    inside = bresenham_pixels((-1_000_000, 5), (1_000_000, 7), size=(16, 16))
    assert len(inside) == 16 and (inside[:, 1] == 6).all()


def test_lines_oracle_pixels_per_line_and_outline() -> None:
    scene = Scene(name="l", stage="lines", size=(8, 8), lines=(Line2D((1, 1), (6, 3), (WHITE, WHITE)),))
    oracle = GeometryOracle.from_scene(scene)
    assert oracle.line_pixels[0].tolist() == bresenham_pixels((1, 1), (6, 3)).tolist()
    assert oracle.line_cover.sum() == 6 and oracle.outlines[0].tolist() == [[1, 1], [6, 3], [1, 1]]
    primitives = oracle.primitives()
    assert primitives.is_line.tolist() == [True] and primitives.starts.shape == (1, 3, 2)


def test_triangles_oracle_rejects_unknown_snap() -> None:
    with pytest.raises(ValueError, match=r"snap must be one of lab, none, got 'gl'"):
        GeometryOracle.from_scene(_triangles_scene([((0, 0), (4, 0), (4, 4))], (6, 6)), "gl")  # type: ignore[arg-type]


# --- agreement with the CPU renderer on the library (the renderer is the second opinion here) ---------------------


def _lines_mask(oracle: GeometryOracle) -> npt.NDArray[np.bool_]:
    return _dilated(oracle.line_cover > 0)


@pytest.mark.parametrize("path", LIBRARY, ids=LIBRARY_IDS)
def test_oracle_agrees_with_the_cpu_renderers_coverage(path: Path) -> None:
    """Lab mode against snap="lab": every centre strictly inside a triangle, more than a pixel from any edge (the
    lab's Bresenham edges reach half a pixel out) and, in 3D, in front of the next triangle by more than 1e-3 of
    its depth, is drawn by that triangle. gl-exact against snap="none": the same with 0.05 px (llvmpipe snaps
    vertices to 1/256 px in float32); in 2D every pixel is llvmpipe's rule exactly, ties included."""
    render_scene, modes = _cpu()
    scene = load_scene(path)
    pairs: tuple[tuple[str, Snap], ...] = (("lab", "lab"), ("gl-exact", "none"))
    for mode, snap in pairs:
        oracle = GeometryOracle.from_scene(scene, snap)
        ids = render_scene(scene, modes[mode]).primitive_id
        clear = ~_lines_mask(oracle) & ~oracle.uncertain
        if scene.is_3d:
            margin = 1.0 if mode == "lab" else 0.05
            judged = clear & (oracle.front >= 0) & (oracle.depth_gap > 1e-3) & (oracle.edge_distance > margin)
            expected = oracle.front
        elif mode == "lab" or scene.interpolator == "step":  # the step is drawn by the lab's raster in every mode
            judged = clear & (oracle.inside_count > 0) & (oracle.edge_distance > 1.0)
            expected = oracle.last_inside
        else:
            # The CPU clips a 2D triangle crossing the image's border in float32 clip space (as Mesa does): the new
            # edges may move a tie by rounding, so ties of such triangles are not judged.
            crossing = ~(
                (oracle.triangles >= 0).all(axis=(1, 2))
                & (oracle.triangles < [scene.width, scene.height]).all(axis=(1, 2))
            )
            moved = np.zeros(ids.shape, bool)
            rows = np.isin(oracle.tie_edges.primitive, np.nonzero(crossing)[0])
            moved[oracle.tie_edges.y[rows], oracle.tie_edges.x[rows]] = True
            judged = clear & ~moved
            expected = oracle.last_gl
        wrong = judged & (ids != expected)
        assert not wrong.any(), (
            f"{mode}: {int(wrong.sum())} of {int(judged.sum())} pixels, e.g. {np.argwhere(wrong)[:3]}"
        )


@pytest.mark.parametrize(
    "path", [p for p in LIBRARY if p.parent.name in ("lines", "zbuffer")], ids=lambda p: f"{p.parent.name}/{p.stem}"
)
def test_lines_cpu_renderer_draws_the_oracles_bresenham_pixels(path: Path) -> None:
    render_scene, modes = _cpu()
    scene = load_scene(path)
    oracle = GeometryOracle.from_scene(scene)
    ids = render_scene(scene, modes["lab"]).primitive_id
    for i, pixels in enumerate(oracle.line_pixels):
        if not oracle.judged[oracle.triangle_count + i]:
            continue
        drawn = {tuple(p) for p in np.argwhere(ids == oracle.triangle_count + i)[:, ::-1].tolist()}
        assert drawn <= {tuple(p) for p in pixels.tolist()}  # where not drawn over by a later line or nearer triangle
