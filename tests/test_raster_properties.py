"""Property tests of the raster core (hypothesis), for both rasterizers: nothing outside the image, the vertex
order does not matter, lines are symmetric, and clipping never changes what is drawn inside the image.

The half-space rasterizer clips as GL (Mesa) does, in float32 at the viewport: a vertex the clipper makes lies
on the original edge only to float precision, so where clipping happens the pixel centres lying exactly on an
edge (fill-rule ties) may go either way, exactly as llvmpipe's do. There the properties hold but for those."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import cpu_renderer as cr

SIDE = 40
RASTERS = [cr.RasterMode.LAB, cr.RasterMode.HALFSPACE]
near = st.integers(-60, 100)  # vertices around the image, often outside it
far = st.integers(-(10**6), 10**6)  # and far outside it
point = st.tuples(near, near)
triangle = st.tuples(point, point, point)


def inside(tri: tuple, side: int) -> bool:
    return all(0 <= x < side and 0 <= y < side for x, y in tri)


def agree(a: np.ndarray, b: np.ndarray, exact: bool, tri: tuple | None = None, shift: int = 0) -> bool:
    """Equal; or (GL's float clipping) different only on pixel centres lying on one of the triangle's edge
    lines, whose fill-rule tie the clipper's float rounding may break either way."""
    if exact or tri is None:
        return bool(np.array_equal(a, b))
    ys, xs = np.nonzero(a ^ b)
    # The clipper's float32 (24-bit mantissa) puts a new vertex within a few ulps of the edge: about 1e-6 of the
    # largest coordinate, plus a little for the snapping of what is near the image.
    tolerance = 1e-6 * max(abs(v) for p in tri for v in p) + 1e-3
    for x, y in zip(xs, ys, strict=True):
        px, py = x - shift, y - shift  # the lab's pixel centres are integer points
        on_edge = False
        for (x0, y0), (x1, y1) in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            length = math.hypot(x1 - x0, y1 - y0)
            if length and abs((x1 - x0) * (py - y0) - (y1 - y0) * (px - x0)) / length < tolerance:
                on_edge = True
        if not on_edge:
            return False
    return True


def covered(tri: tuple, raster: cr.RasterMode, side: int = SIDE) -> np.ndarray:
    image = cr.ImageDrawable(side)
    image.set_raster(raster, 8)
    xy = np.array([tri], np.int32)
    image.triangles(xy, np.zeros((1, 3, 3), np.uint8), cr.TriangleFill.FLAT)
    return np.asarray(image.primitive_ids == 0)


@settings(max_examples=150, deadline=None)
@given(tri=triangle, raster=st.sampled_from(RASTERS))
def test_raster_triangle_never_writes_outside_and_ignores_vertex_order(tri: tuple, raster: cr.RasterMode) -> None:
    # The image buffers are exactly SIDE x SIDE; a write outside would corrupt the sentinel border below.
    exact = raster == cr.RasterMode.LAB or inside(tri, SIDE)
    big = covered(tuple((x + 5, y + 5) for x, y in tri), raster, SIDE + 10)
    inner = covered(tri, raster)
    assert agree(big[5:-5, 5:-5], inner, exact, tri)  # the same pixels, wherever the image's border lies
    for order in ((1, 2, 0), (2, 0, 1), (0, 2, 1), (2, 1, 0), (1, 0, 2)):
        assert agree(covered(tuple(tri[i] for i in order), raster), inner, exact, tri), order


@settings(max_examples=100, deadline=None)
@given(tri=st.tuples(point, point, st.tuples(far, far)), raster=st.sampled_from(RASTERS))
def test_raster_far_vertices_do_not_change_the_pixels_inside(tri: tuple, raster: cr.RasterMode) -> None:
    # A vertex up to a million pixels away: the part inside the image is drawn as in a larger image.
    drawn = covered(tri, raster)
    wider = covered(tuple((x + 20, y + 20) for x, y in tri), raster, SIDE + 40)[20:-20, 20:-20]
    assert agree(drawn, wider, raster == cr.RasterMode.LAB, tri)


@settings(max_examples=150, deadline=None)
@given(
    a=st.tuples(st.integers(-80, 120), st.integers(-80, 120)), b=st.tuples(st.integers(-80, 120), st.integers(-80, 120))
)
def test_raster_lines_are_symmetric_and_clipped(a: tuple, b: tuple) -> None:
    def line(u: tuple, v: tuple, side: int = SIDE, shift: int = 0) -> np.ndarray:
        image = cr.ImageDrawable(side)
        image.line((u[0] + shift, u[1] + shift), (v[0] + shift, v[1] + shift), (255, 0, 0))
        return np.asarray(image.primitive_ids == 0)

    assert np.array_equal(line(a, b), line(b, a))
    assert np.array_equal(line(a, b), line(a, b, SIDE + 20, 10)[10:-10, 10:-10])


@settings(max_examples=60, deadline=None)
@given(
    xs=st.lists(st.floats(-2.0, 2.0), min_size=9, max_size=9),
    zs=st.lists(st.floats(-3.0, 8.0), min_size=3, max_size=3),
    raster=st.sampled_from(RASTERS),
)
def test_raster_3d_clipping_keeps_the_pixels_a_larger_view_draws(xs: list, zs: list, raster: cr.RasterMode) -> None:
    # The same triangle seen through a 40 x 40 image and through the centre of an 80 x 80 one with twice the
    # focal length in pixels (same field of view per pixel): the inner 40 x 40 pixels agree, whatever clipping
    # the smaller view needed at its borders, the near plane or behind the camera.
    positions = np.array([[xs[0], xs[1], zs[0]], [xs[3], xs[4], zs[1]], [xs[6], xs[7], zs[2]]])
    colors = np.zeros((3, 3), np.uint8)
    faces = np.array([[0, 1, 2]], np.int32)
    fov = 60.0
    import math

    wide_fov = math.degrees(2 * math.atan(2 * math.tan(math.radians(fov) / 2)))

    def draw(side: int, fov_y: float) -> np.ndarray:
        image = cr.ImageDrawableZBuffer(side)
        engine = cr.RenderEngine(cr.Camera(fov_y=fov_y, near=0.5), cr.RenderOptions(raster=raster))
        engine.render_triangles(image, positions, colors, faces)
        return np.asarray(image.primitive_ids == 0)

    small, large = draw(SIDE, fov), draw(2 * SIDE, wide_fov)[SIDE // 2 : -SIDE // 2, SIDE // 2 : -SIDE // 2]
    # Vertices snap to 1/256 px (half-space) or to pixel centres (lab) in each view's own pixel grid; the
    # grids coincide, so only sub-snap rounding of the clipped vertices may differ: a few pixels of the rim, or one
    # whole row or column where an axis-aligned edge runs through pixel centres (a tie either view may break its
    # own way: hypothesis found one at y = -6e-5 through the centre row). Never a pixel inside the shape.
    differing = small ^ large
    union = small | large
    padded = np.pad(union, 1)
    interior = union.copy()
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            interior &= padded[dy : dy + union.shape[0], dx : dx + union.shape[1]]
    assert not (differing & interior).any()
    ys, xs = np.nonzero(differing)
    one_line = len(set(ys.tolist())) <= 1 or len(set(xs.tolist())) <= 1
    assert one_line or differing.sum() <= max(2, union.sum() // 50)
