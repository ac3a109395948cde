"""The half-space rasterizer (the gl-exact mode): no crack and no double hit, llvmpipe's coverage exactly."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
import pytest

import cpu_renderer as cr
from crosscheck.knobs import MODES
from crosscheck.renderers.cpu import render_scene
from reports.compare import compare
from reports.tolerance import tolerance_for
from scenes import library_paths, load_scene

SIDE = 64  # a power of two: window / 64 * 2 - 1 and back are exact in float32, so GL sees our positions exactly


def coverage(window: np.ndarray, bits: int = 8, size: tuple[int, int] = (SIDE, SIDE)) -> np.ndarray:
    image = cr.ImageDrawable(*size)
    image.triangle_window(window.tolist(), (0, 0, 0), (0, 0, 0), (0, 0, 0), bits)
    return np.asarray(image.primitive_ids == 0)


def fan(center: tuple[float, float], count: int, radius: float, rng: np.random.Generator) -> list[np.ndarray]:
    """`count` triangles around a shared centre, their rim vertices on the 1/256 grid."""
    angles = np.sort(rng.uniform(0, 2 * np.pi, count))
    rim = np.stack([center[0] + radius * np.cos(angles), center[1] + radius * np.sin(angles)], axis=1)
    rim = np.round(rim * 256) / 256
    return [np.array([center, rim[i], rim[(i + 1) % count]], np.float32) for i in range(count)]


@pytest.mark.parametrize("bits", [4, 8, 16])
def test_halfspace_fan_covers_every_pixel_once(bits: int) -> None:
    rng = np.random.default_rng(bits)
    triangles = fan((32.5, 32.5), 17, 25.0, rng)  # the centre exactly on a pixel centre: every tie at once
    hits = sum(coverage(t, bits).astype(int) for t in triangles)
    assert hits.max() == 1  # no double hit
    # No crack: every pixel centre strictly inside the fan's polygon is hit (its rim edges aside).
    ys, xs = np.mgrid[0:SIDE, 0:SIDE] + 0.5
    inside = np.ones((SIDE, SIDE), bool)
    rim = [t[1] for t in triangles]
    for a, b in zip(rim, rim[1:] + rim[:1], strict=True):
        inside &= (b[0] - a[0]) * (ys - a[1]) - (b[1] - a[1]) * (xs - a[0]) > 1e-3
    assert hits[inside].min() == 1


def test_halfspace_grid_of_quads_tiles_the_plane() -> None:
    # A 6 x 6 grid of quads (two triangles each) with jittered subpixel corners: every pixel centre inside
    # the grid is hit exactly once.
    rng = np.random.default_rng(7)
    corners = np.mgrid[0:7, 0:7].transpose(1, 2, 0).astype(np.float64) * 9 + 4
    corners[1:-1, 1:-1] += rng.uniform(-3, 3, (5, 5, 2))
    corners = np.round(corners * 256) / 256
    hits = np.zeros((SIDE, SIDE), int)
    for i in range(6):
        for j in range(6):
            a, b, c, d = corners[i, j], corners[i + 1, j], corners[i + 1, j + 1], corners[i, j + 1]
            hits += coverage(np.array([a, b, c], np.float32))
            hits += coverage(np.array([a, c, d], np.float32))
    assert hits.max() == 1
    assert hits[5:58, 5:58].min() == 1  # the grid spans 4..58 at least; inside it no crack


@pytest.mark.parametrize("bits", [4, 8, 16])
@pytest.mark.parametrize("jitter", [0.0, 0.45])
def test_halfspace_grid_of_one_pixel_quads_covers_each_centre_once(bits: int, jitter: float) -> None:
    """A 20 x 20 grid of one-pixel quads whose corners lie on pixel centres, its inner corners jittered (up to
    0.45 pixel, on the 1/256 grid) or not: every face's box holds at most 2 x 2 centres (the set-up's small-face
    coverage, no walk), and without jitter every centre is a corner of six faces and on their edges. The square's
    400 centres are covered once each (its left and bottom sides' ties, not its right and top ones'), none twice."""
    rng = np.random.default_rng(bits)
    corners = np.mgrid[0:21, 0:21].transpose(1, 2, 0).astype(np.float64) + 20.5
    corners[1:-1, 1:-1] += np.round(rng.uniform(-jitter, jitter, (19, 19, 2)) * 256) / 256
    hits = np.zeros((SIDE, SIDE), int)
    for i in range(20):
        for j in range(20):
            a, b, c, d = corners[i, j], corners[i + 1, j], corners[i + 1, j + 1], corners[i, j + 1]
            hits += coverage(np.array([a, b, c], np.float32), bits)
            hits += coverage(np.array([a, c, d], np.float32), bits)
    assert hits.max() == 1 and hits.sum() == 400
    assert hits[21:41, 20:40].min() == 1  # the square [20.5, 40.5]^2, GL's bottom side (our row 40) excluded


def test_halfspace_pixel_centres_on_edges_follow_gl_fill_rule() -> None:
    # A square whose edges pass through pixel centres: its left and bottom edges' pixels are drawn, its top and
    # right ones not (measured on llvmpipe; our rows, row 0 at the top).
    square = [np.array(t, np.float32) for t in ([(10.5, 10.5), (20.5, 10.5), (20.5, 20.5)],
                                                 [(10.5, 10.5), (20.5, 20.5), (10.5, 20.5)])]  # fmt: skip
    hits = coverage(square[0]).astype(int) + coverage(square[1])
    ys, xs = np.nonzero(hits)
    assert hits.max() == 1 and (xs.min(), xs.max(), ys.min(), ys.max()) == (10, 19, 11, 20)


def test_halfspace_strict_ties_leave_every_centre_on_an_edge_uncovered() -> None:
    """The diagnoses' picture of the classic crack (render_state.strict_ties, never a mode's): the square of the
    test above, split along a diagonal through pixel centres, covers only the centres strictly inside one of its
    triangles: 9 x 9 inside the square less the 9 on the diagonal, which neither triangle draws."""
    square = [np.array(t, np.float32) for t in ([(10.5, 10.5), (20.5, 10.5), (20.5, 20.5)],
                                                 [(10.5, 10.5), (20.5, 20.5), (10.5, 20.5)])]  # fmt: skip
    hits = np.zeros((SIDE, SIDE), int)
    for triangle in square:
        image = cr.ImageDrawable(SIDE)
        state = image.state
        state.strict_ties = True
        image.set_state(state)
        image.triangle_window(triangle.tolist(), (0, 0, 0), (0, 0, 0), (0, 0, 0), 8)
        hits += np.asarray(image.primitive_ids == 0)
    ys, xs = np.nonzero(hits)
    assert hits.max() == 1 and len(xs) == 81 - 9
    assert (xs.min(), xs.max(), ys.min(), ys.max()) == (11, 19, 11, 19) and not (xs == ys).any()
    assert not cr.ImageDrawable(SIDE).state.strict_ties  # off unless asked


def test_halfspace_zero_area_and_subpixel_triangles() -> None:
    assert not coverage(np.array([(5.2, 5.2), (9.7, 9.7), (20.1, 20.1)], np.float32)).any()  # collinear
    # Smaller than the snapping step: collapses to one point, zero area.
    assert not coverage(np.array([(5.5, 5.5), (5.501, 5.5), (5.5, 5.501)], np.float32)).any()
    # A tiny triangle around a pixel centre covers exactly that pixel.
    tiny = coverage(np.array([(7.4, 7.4), (7.7, 7.45), (7.5, 7.7)], np.float32))
    assert tiny.sum() == 1 and tiny[7, 7]


@contextmanager
def _gl_coverage_of(
    moderngl_renderer: Any, size: tuple[int, int] = (SIDE, SIDE)
) -> Iterator[Callable[[np.ndarray], np.ndarray]]:
    """window -> llvmpipe's coverage of that triangle (window coordinates, y down) in a W x H image."""
    import moderngl

    ctx = moderngl_renderer.ctx
    with ctx:  # current for everything below (another library's context may be current in this process)
        program = ctx.program(
            vertex_shader="""#version 330 core
uniform vec2 viewport; in vec2 in_window;
void main() { gl_Position = vec4(vec2(in_window.x, viewport.y - in_window.y) / viewport * 2.0 - 1.0, 0.0, 1.0); }""",
            fragment_shader="""#version 330 core
layout(location = 0) out int f_id; void main() { f_id = 1; }""",
        )
        program["viewport"].value = (float(size[0]), float(size[1]))
        target = ctx.renderbuffer(size, components=1, dtype="i4")
        fbo = ctx.framebuffer(color_attachments=[target])

        def gl_coverage(window: np.ndarray) -> np.ndarray:
            fbo.use()
            fbo.clear(0.0, 0.0, 0.0, 0.0)
            vbo = ctx.buffer(window.astype(np.float32).tobytes())
            vao = ctx.vertex_array(program, [(vbo, "2f", "in_window")])
            vao.render(moderngl.TRIANGLES)
            vao.release()
            vbo.release()
            ids = np.frombuffer(fbo.read(components=1, dtype="i4", alignment=1), np.int32)
            return np.asarray(ids.reshape(size[1], size[0])[::-1] > 0)

        try:
            yield gl_coverage
        finally:
            fbo.release()
            target.release()
            program.release()


@pytest.mark.gl
def test_halfspace_vertex_swept_in_256ths_matches_gl_at_every_step(moderngl_renderer: Any) -> None:
    with _gl_coverage_of(moderngl_renderer) as gl_coverage:
        for base in ([(20.0, 12.0), (44.0, 30.0)], [(30.5, 50.5), (10.5, 20.5)]):
            for step in range(2 * 256 + 1):  # two pixels, 1/256 at a time, through pixel centres and edges
                moving = (30.0 + step / 256.0, 30.25 + step / 512.0)
                window = np.array([base[0], moving, base[1]], np.float32)
                assert np.array_equal(coverage(window), gl_coverage(window)), (base, step)


def _on_the_grid(corners: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A triangle's corners rounded to the 1/256 grid, a third of their coordinates moved to pixel centres (ties)."""
    corners = np.round(corners * 256) / 256
    on_centre = rng.random((3, 2)) < 1 / 3
    return np.where(on_centre, np.floor(corners) + 0.5, corners).astype(np.float32)


def _each_matches_gl(moderngl_renderer: Any, triangles: list[np.ndarray]) -> None:
    with _gl_coverage_of(moderngl_renderer) as gl_coverage:
        for k, window in enumerate(triangles):
            assert np.array_equal(coverage(window), gl_coverage(window)), (k, window.tolist())


def _narrow_triangles(count: int, rng: np.random.Generator) -> list[np.ndarray]:
    """Triangles whose pixel box is 1 to 9 columns wide and up to 40 rows tall (the walk's narrow boxes, a dense
    mesh's faces), vertices on the 1/256 grid and a third of their coordinates on pixel centres (ties)."""
    triangles = []
    for _ in range(count):
        width, height = rng.uniform(0.2, 8.9), rng.uniform(0.2, 40.0)
        origin = rng.uniform([4.0, 4.0], [50.0, SIDE - 45.0])
        corners = origin + rng.uniform(0.0, 1.0, (3, 2)) * [width, height]
        triangles.append(_on_the_grid(corners, rng))
    return triangles


@pytest.mark.gl
def test_halfspace_narrow_boxes_match_gl_triangle_by_triangle(moderngl_renderer: Any) -> None:
    """The walk tests a box up to 8 columns wide a row at a time in 32-bit lanes: each of 600 narrow triangles, of
    either winding, covers exactly llvmpipe's pixels (ties on pixel centres included)."""
    _each_matches_gl(moderngl_renderer, _narrow_triangles(600, np.random.default_rng(13)))


def _small_triangles(count: int, rng: np.random.Generator) -> list[np.ndarray]:
    """Triangles at most 1.95 pixels across (a box of at most 2 x 2 pixel centres: a dense mesh's faces), vertices
    on the 1/256 grid, a third of their coordinates on pixel centres (ties), some across the image's sides."""
    triangles = []
    for k in range(count):
        origin = rng.uniform(1.0, SIDE - 3.0, 2)
        corners = origin + rng.uniform(0.0, 1.0, (3, 2)) * rng.uniform(0.05, 1.95, 2)
        if k % 8 == 0:
            # A right triangle over the left or bottom, right or top side, covering centres on both sides of it.
            origin[k // 8 % 2] = rng.choice([-0.9, SIDE - 0.9]) + rng.uniform(0.0, 0.3)
            legs = rng.uniform(1.5, 1.95, 2)
            corners = origin + np.array([[0.0, 0.0], [legs[0], 0.0], [0.0, legs[1]]])[:: rng.choice([1, -1])]
        triangles.append(_on_the_grid(corners, rng))
    return triangles


@pytest.mark.gl
def test_halfspace_small_boxes_match_gl_triangle_by_triangle(moderngl_renderer: Any) -> None:
    """A face whose box holds at most 2 x 2 centres has their coverage found by its set-up, not walked: each of 800
    small triangles, of either winding, covers exactly llvmpipe's pixels (ties on pixel centres included)."""
    _each_matches_gl(moderngl_renderer, _small_triangles(800, np.random.default_rng(29)))


@pytest.mark.parametrize("bits", [4, 8, 16])
def test_halfspace_strip_of_slivers_covers_every_pixel_once(bits: int) -> None:
    """The rectangle [20.5, 26.5] x [5, 61] cut into 42 slivers 6 pixels wide (a zigzag between its sides, at 1/256
    offsets and through pixel centres) covers each of its 6 x 56 pixels exactly once: its left side's ties, not its
    right side's, and every tie on a shared edge once. At 16 subpixel bits the slivers' edge functions pass 32 bits,
    so the walk keeps them in 64."""
    rng = np.random.default_rng(bits)
    left, right = 20.5, 26.5
    ys = np.sort(np.round(rng.uniform(5.0, 61.0, 40) * 256) / 256)
    ys[::7] = np.floor(ys[::7]) + 0.5  # shared edges through pixel centres
    ys = np.concatenate([[5.0, 5.0], ys, [61.0, 61.0]])
    points = [(left if k % 2 == 0 else right, y) for k, y in enumerate(ys)]
    hits = np.zeros((SIDE, SIDE), int)
    for a, b, c in zip(points, points[1:], points[2:], strict=False):
        hits += coverage(np.array([a, b, c], np.float32), bits)
    expected = np.zeros((SIDE, SIDE), int)
    expected[5:61, 20:26] = 1
    assert np.array_equal(hits, expected), np.argwhere(hits != expected)[:5]


@pytest.mark.gl
def test_halfspace_tall_slivers_match_gl(moderngl_renderer: Any) -> None:
    """Right triangles 8 pixel centres wide (8.96 px) and 4,300 to 6,000 rows tall: at the centre nearest the right
    angle, the hypotenuse's edge function passes 2^31 (8 px x 4,300 px x 2^16), so the walk must keep their narrow
    box in 64 bits (a bound of 2 W H < 2^33 instead of 2^31 draws holes there). llvmpipe's pixels exactly, in every
    orientation."""
    size = (16, 6144)
    with _gl_coverage_of(moderngl_renderer, size) as gl_coverage:
        for k, height in enumerate((4300.0, 5000.0, 6000.0)):
            left, right, top = 3.52, 12.48, 2.0 + k
            for corner_x, far_x in ((left, right), (right, left)):
                for corner_y, far_y in ((top, top + height), (top + height, top)):
                    window = np.array([(corner_x, corner_y), (far_x, corner_y), (corner_x, far_y)], np.float32)
                    for triangle in (window, window[::-1]):
                        assert np.array_equal(coverage(triangle, 8, size), gl_coverage(triangle)), triangle.tolist()


TRIANGLE_SCENES = library_paths(["triangles", "interpolation", "zbuffer", "projection", "shading", "mesh", "extremes"])


@pytest.mark.gl
@pytest.mark.parametrize("path", TRIANGLE_SCENES, ids=[f"{p.parent.name}/{p.stem}" for p in TRIANGLE_SCENES])
def test_halfspace_gl_exact_library_has_no_coverage_difference(path: Any, moderngl_renderer: Any) -> None:
    scene = load_scene(path)
    knobs = MODES["gl-exact"]
    cpu, gl = render_scene(scene, knobs), moderngl_renderer.render(scene, knobs)
    result = compare(cpu, gl, "moderngl", scene, tolerance_for(scene, knobs))
    assert result.passed, result.verdict_reason
    assert result.tolerance.model == "coverage"
    if scene.stage == "extremes":
        assert result.classes["coverage"] == 0
    # Lines stay the lab's Bresenham segments; every triangle pixel shows the same primitive on both sides.
    if not scene.lines_3d and scene.stage != "extremes":
        assert result.classes["coverage"] == result.classes["edge"] == result.classes["depth_order"] == 0
