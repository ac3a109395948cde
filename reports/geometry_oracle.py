"""The geometric oracle: what a scene's own geometry says about every pixel, computed by the harness alone.

The judge must hold whoever drew the image (DESIGN.md 4b), so nothing here comes from the renderer under test:
the world-space geometry is `scenes.geometry.scene_geometry` (trimesh or the harness's own OFF parser), the
camera transform is re-implemented below in numpy float64 from the scene's `CameraSpec`, and coverage is decided
by edge functions evaluated exactly (float64 with an error bound, then exact rational arithmetic where the bound
cannot decide the sign).

Conventions (the README's "Conventions", written out)
---------------------------------------------------
- Pixel (i, j) covers [i, i+1) x [j, j+1) in window coordinates, x to the right, y (rows) down, row 0 at the top;
  it is sampled at its centre (i + 1/2, j + 1/2), as GL samples (GL 4.5 14.6.1).
- The lab's integer coordinates are pixel centres: the lab's point (x, y) is the window point (x + 1/2, y + 1/2).
  The oracle computes in that *lab frame* (window minus 1/2), where every sample is an integer point (i, j):
  2D scene vertices are then integers, and so are 3D vertices snapped the lab's way, so that their edge
  functions are exact in float64. `outlines` and `primitives()` are in the lab frame too, the frame of
  `reports.compare.Primitives` (integer points are the pixel centres it classifies).
- 3D projection (cpu_renderer/core/vertex.cpp's definition, re-implemented): the camera's frame has x right,
  y down, z forward (the lab's +z camera, or a look-at); window = (W/2 + 1/2 + f x/z, H/2 + 1/2 + f y/z) with
  f = (H/2) / tan(fov_y/2) (orthographic: window = centre + f (x, y), f = H / height), so the principal point is
  the centre of pixel (W/2, H/2). `snap="lab"` puts each vertex at the centre of its pixel floor(window) (the
  lab's rasterizer, and the moderngl reference in the lab's mode); `snap="none"` keeps the exact window position
  (GL's rasterization, the CPU renderer's gl-exact mode up to llvmpipe's 1/256-pixel snapping).
- A sample is *inside* a triangle when every edge function is strictly positive (the triangle oriented
  counter-clockwise in the lab frame); it is a *tie* when it lies exactly on an edge (or a vertex) and nowhere
  outside. Zero-area triangles cover nothing.
- Tie rules, for an edge of the triangle oriented so that its interior lies on the edge's left in the lab frame
  (y down) -- direction (dx, dy):
  * llvmpipe (Mesa's lp_setup_tri.c with bottom_edge_rule 0, as GL renders into a framebuffer object, y up):
    a tie is taken on a *left* edge (dy < 0: the interior to its right) and on a horizontal edge with the
    interior *above* it on screen (dy == 0, dx < 0: the triangle's bottom edge in our rows). This is the rule
    the CPU renderer's gl-exact mode applies (cpu_renderer/core/raster_halfspace.cpp says "measured").
  * D3D's top-left rule (y down): a left edge (dy < 0), or a horizontal edge with the interior *below* it
    (dy == 0, dx > 0: a top edge).
  At a vertex the tie is taken when each edge through the sample takes it. Either rule gives a centre on an edge
  shared by two triangles (on opposite sides) to exactly one of them; a centre given to neither is a crack.
- Lines are the lab's Bresenham segments between integer pixels: one pixel per step of the major axis, the minor
  coordinate the nearest integer to the ideal segment's, ties towards the endpoint smaller in (x, y) order (the
  CPU renderer's choice; `check_bresenham` accepts either tie). 3D segments end at floor(window) of their
  endpoints in both snap modes (the CPU renderer draws its lines so in every mode).

What the oracle does not judge
------------------------------
A triangle with a vertex nearer than the near plane, or beyond the far plane, is clipped by the renderers; the
oracle does not clip it: it is marked unjudged (`judged` False), left out of the coverage counts, and the pixels
it may reach are marked `uncertain` (its bounding box when every vertex is in front of the eye, the whole image
when one is not). In the lab's mode a vertex beyond the renderers' guard band (65536 pixels beyond the image) is
clipped and the new vertices snapped, which moves edges: such triangles are unjudged in that mode only (in
`snap="none"` the guard band changes nothing inside the image). Depth is not modelled: where several triangles
contain a centre (`inside_count` > 1) the depth test decides, and the oracle says only that it is a contest.
Back faces are culled when the scene asks (`culled`), by the sign of the area in window space (GL's test).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, Literal, TypeVar

import numpy as np
import numpy.typing as npt

from reports import _oracle_kernel
from reports.reductions import all_of, reduce_axes
from scenes.geometry import scene_geometry
from scenes.model import CameraSpec, Scene

if TYPE_CHECKING:
    from reports.compare import Primitives

Snap = Literal["lab", "none"]
_Cell = TypeVar("_Cell", bound=np.generic)
SNAPS: tuple[Snap, ...] = ("lab", "none")

# The renderers clip against the view volume widened by this many pixels on every side of the image
# (cpu_renderer/core/vertex.hpp, view_volume's default guard).
GUARD_BAND = 65536.0
# A vertex nearer the eye plane than this fraction of the near distance has no usable window position (the CPU
# renderer's eye_margin, and the moderngl reference's).
EYE_MARGIN = 1e-3
# The distance (pixels) up to which `edge_distance` is exact; farther samples read +inf.
DISTANCE_RADIUS = 2.0
# Shewchuk's bound on the rounding error of a float64 2D orientation determinant, (3 + 16 eps) eps times the sum
# of the absolute products, rounded up: a value farther from zero than this has the exact value's sign.
_ORIENT_BOUND = 4.0 * 2.0**-53
# Float64 products of integers below 2^26 are exact: such edge functions need no exact second look.
_EXACT_INTEGER = float(2**26)
# Pairs (primitive, pixel) evaluated at once: bounds the memory of one chunk to about 200 MB.
_CHUNK = 1 << 19
# Boxes (widened by the distance radius) above this many samples get their distances along each edge's band.
_LARGE_BOX = 1 << 10
# Squares of distances within this relative amount of the least may have the least hypot (see `_closest`); below
# _TINY, squares lose relative precision to underflow, and all count as equal.
_CLOSE = 1e-12
_TINY = 1e-290

IntArray = npt.NDArray[np.int32]
FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class TieEdges:
    """Samples that lie exactly on a triangle's boundary and nowhere outside it: one row per (pixel, triangle).

    `edges` is a bit mask of the triangle's edges through the sample (bit k: the edge from vertex k to vertex
    k + 1 in the scene's order; two bits: the sample is a vertex). `taken_gl` and `taken_d3d` say whether the
    triangle covers the sample under llvmpipe's rule and under D3D's top-left rule; `shared` whether one of those
    edges is shared with another triangle of the scene (the same two endpoints).
    """

    x: IntArray  # [N] pixel column
    y: IntArray  # [N] pixel row
    primitive: IntArray  # [N] triangle id
    edges: npt.NDArray[np.uint8]  # [N] bit mask
    taken_gl: BoolArray  # [N]
    taken_d3d: BoolArray  # [N]
    shared: BoolArray  # [N]

    def __len__(self) -> int:
        return len(self.x)

    def at(self, x: int, y: int) -> list[tuple[int, int, bool, bool]]:
        """(primitive, edge mask, taken by llvmpipe's rule, taken by D3D's) of every tie at pixel (x, y)."""
        rows = np.nonzero((self.x == x) & (self.y == y))[0]
        return [
            (int(self.primitive[r]), int(self.edges[r]), bool(self.taken_gl[r]), bool(self.taken_d3d[r])) for r in rows
        ]


@dataclass(frozen=True, eq=False)  # compared and hashed by identity: the judge caches facts per oracle
class GeometryOracle:
    """Per-pixel facts of a scene's geometry; arrays [H, W] are indexed [row, column] like a Frame.

    Primitive ids are the renderers' (triangles, then each mesh's faces, then lines). `owner` is the triangle
    whose interior strictly contains the centre, -1 where none does, -2 where several do (a depth contest in 3D,
    overdraw in 2D). `covered_gl` / `covered_d3d` count the triangles covering the centre under each tie rule
    (interior or taken tie) and `last_gl` / `last_d3d` give the highest such id (the one a 2D scene shows, since
    later primitives overwrite earlier ones), -1 where none.
    """

    scene_id: str
    snap: Snap
    width: int
    height: int
    triangles: FloatArray  # [T, 3, 2] lab frame; NaN where the triangle has no window image
    judged: BoolArray  # [P] the oracle's verdicts cover this primitive
    culled: BoolArray  # [T] a back face the scene culls
    degenerate: BoolArray  # [T] zero area on screen
    inside_count: IntArray  # [H, W]
    front: IntArray  # [H, W] of the triangles strictly containing the centre, the one nearest the camera
    front_weights: FloatArray  # [H, W, 3] screen-space barycentric weights of `front`'s corners there, NaN: none
    depth_gap: FloatArray  # [H, W] relative depth gap from `front` to the next such triangle, +inf: none
    owner: IntArray  # [H, W]
    first_inside: IntArray  # [H, W] lowest id strictly containing the centre, -1 none
    last_inside: IntArray  # [H, W] highest such id, -1 none
    tie_count: IntArray  # [H, W] triangles with the centre exactly on their boundary
    tie_edges: TieEdges
    covered_gl: IntArray  # [H, W]
    covered_d3d: IntArray  # [H, W]
    last_gl: IntArray  # [H, W]
    last_d3d: IntArray  # [H, W]
    on_shared_edge: BoolArray  # [H, W] the centre lies exactly on an edge two triangles share
    shared_edges: FloatArray  # [S, 2, 2] lab-frame endpoints of the edges two or more triangles share
    edge_distance: FloatArray  # [H, W] distance to the nearest primitive boundary, +inf beyond DISTANCE_RADIUS
    nearest_primitive: IntArray  # [H, W] the primitive of that boundary, -1 beyond DISTANCE_RADIUS
    line_pixels: tuple[IntArray, ...]  # per line: [N, 2] (x, y) of its Bresenham pixels inside the image
    line_cover: IntArray  # [H, W] lines drawing the pixel
    outlines: FloatArray  # [P, 3, 2] lab frame: a triangle's corners, a line's (start, end, start); NaN: none
    uncertain: BoolArray  # [H, W] an unjudged primitive may draw here

    @property
    def triangle_count(self) -> int:
        return len(self.triangles)

    @property
    def primitive_count(self) -> int:
        return len(self.judged)

    @property
    def window_triangles(self) -> FloatArray:
        """The triangles' corners in window coordinates (pixel (i, j) covers [i, i+1) x [j, j+1))."""
        return np.asarray(self.triangles + 0.5, np.float64)

    @property
    def complete(self) -> bool:
        """Every primitive is judged: the oracle speaks for every pixel."""
        return bool(self.judged.all())

    def primitives(self) -> Primitives:
        """The outlines as `reports.compare.Primitives` (lab frame), for the classifier: the scene's own geometry
        instead of the outlines the CPU renderer reports."""
        from reports.compare import Primitives

        return Primitives.from_outlines(self.outlines, self.triangle_count)

    @staticmethod
    def from_scene(scene: Scene, snap: Snap = "lab", *, radius: float = DISTANCE_RADIUS) -> GeometryOracle:
        """The oracle of `scene`; `snap` says where 3D vertices are ("lab": the centre of their pixel, "none": the
        exact window position). 2D scenes have integer vertices either way."""
        if snap not in SNAPS:
            raise ValueError(f"snap must be one of {', '.join(SNAPS)}, got {snap!r}")
        if not (radius >= 0 and math.isfinite(radius)):
            raise ValueError(f"radius must be a finite distance >= 0, got {radius}")
        projected = _project_scene(scene, snap) if scene.is_3d else _scene_2d(scene)
        return _evaluate(scene, snap, projected, radius)


# --- projection -------------------------------------------------------------------------------------------------


def camera_frame(spec: CameraSpec) -> tuple[FloatArray, FloatArray]:
    """The eye and the rows (right, down, forward) of the camera's frame (the lab's: x right, y down, z forward)."""
    if spec.type == "lab":
        return np.zeros(3), np.eye(3)
    eye, target, up = (np.array(v, np.float64) for v in (spec.eye, spec.target, spec.up))
    forward = _normalized(target - eye)
    right = _normalized(np.cross(forward, up))
    down = np.cross(forward, right)  # right x down = forward: right-handed
    return eye, np.stack([right, down, forward])


def _normalized(v: FloatArray) -> FloatArray:
    n = math.sqrt(float(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]))
    return np.asarray(v / n if n > 0 else v * 0.0, np.float64)


def to_view(positions: FloatArray, spec: CameraSpec) -> FloatArray:
    """World points [N, 3] in the camera's frame. The dot products are summed x, y, z in that order (not by BLAS),
    so that a vertex within rounding of a pixel boundary floors as the renderers' double arithmetic floors it."""
    eye, rows = camera_frame(spec)
    d = positions - eye
    columns = [d[:, 0] * r[0] + d[:, 1] * r[1] + d[:, 2] * r[2] for r in rows]
    return np.ascontiguousarray(np.stack(columns, axis=1), np.float64)


def focal_pixels(spec: CameraSpec, height: int) -> float:
    if spec.projection == "orthographic":
        return height / spec.height
    return 0.5 * height / math.tan(0.5 * spec.fov_y * math.pi / 180.0)


def window_positions(view: FloatArray, spec: CameraSpec, width: int, height: int) -> FloatArray:
    """Window coordinates [N, 2] of camera-frame points; NaN where a perspective point is not in front of the
    eye (nearer the eye plane than EYE_MARGIN * near)."""
    f = focal_pixels(spec, height)
    cx, cy = 0.5 * width + 0.5, 0.5 * height + 0.5
    x, y, z = view[:, 0], view[:, 1], view[:, 2]
    if spec.projection == "orthographic":
        return np.stack([cx + f * x, cy + f * y], axis=1)
    front = z > EYE_MARGIN * spec.near
    safe = np.where(front, z, 1.0)
    out = np.stack([cx + f * x / safe, cy + f * y / safe], axis=1)
    return np.asarray(np.where(front[:, None], out, np.nan), np.float64)


def lab_pixels(window: FloatArray, snap: Snap) -> FloatArray:
    """Window positions in the lab frame: the lab's integer pixel floor(window), or the exact point minus 1/2."""
    lab = np.floor(window) if snap == "lab" else window - 0.5
    return np.asarray(lab + 0.0, np.float64)  # + 0.0: no negative zeros, so equal points compare equal as bytes


@dataclass(frozen=True)
class _Projected:
    triangles: FloatArray  # [T, 3, 2] lab frame, NaN: no image
    judged: BoolArray  # [T]
    culled: BoolArray  # [T]
    lines: IntArray  # [L, 2, 2] lab pixels of the endpoints
    lines_judged: BoolArray  # [L]
    whole_image_uncertain: bool
    depths: FloatArray | None = None  # [T, 3] view z of each corner (3D); None: 2D, drawing order decides


def _scene_2d(scene: Scene) -> _Projected:
    xy, _ = scene.triangle_arrays()
    line_xy, _ = scene.line_arrays()
    return _Projected(
        triangles=xy.astype(np.float64),
        judged=np.ones(len(xy), bool),
        culled=np.zeros(len(xy), bool),
        lines=line_xy.astype(np.int32),
        lines_judged=np.ones(len(line_xy), bool),
        whole_image_uncertain=False,
    )


def _inside_view_volume(view: FloatArray, window: FloatArray, scene: Scene) -> BoolArray:
    """Points the renderers' clipping leaves alone: between near and far and inside the guard band."""
    spec = scene.camera
    z = view[:, 2]
    with np.errstate(invalid="ignore"):
        depth_ok = (z >= spec.near) & (z <= spec.far)
        half = np.array([0.5 * scene.width + 0.5 + GUARD_BAND, 0.5 * scene.height + 0.5 + GUARD_BAND])
        centre = np.array([0.5 * scene.width + 0.5, 0.5 * scene.height + 0.5])
        guard_ok = np.all(np.abs(window - centre) <= half, axis=1)
    return np.asarray(depth_ok & guard_ok, bool)


def _project_scene(scene: Scene, snap: Snap) -> _Projected:
    geometry = scene_geometry(scene)
    spec = scene.camera
    view = to_view(geometry.positions, spec)
    window = window_positions(view, spec, scene.width, scene.height)
    lab = lab_pixels(window, snap)
    faces = geometry.faces
    triangles = lab[faces] if len(faces) else np.zeros((0, 3, 2))
    projectable = all_of(np.isfinite(triangles), (1, 2))
    z = view[:, 2]
    with np.errstate(invalid="ignore"):
        depth_ok = (z >= spec.near) & (z <= spec.far)
    vertex_ok = depth_ok if snap == "none" else _inside_view_volume(view, window, scene)
    judged = projectable & all_of(vertex_ok[faces]) if len(faces) else np.zeros(0, bool)
    culled = np.zeros(len(faces), bool)
    if scene.cull_back_faces and len(faces):
        # Front faces wind counter-clockwise in GL's window (y up): clockwise, negative area, in our rows.
        area = _cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
        culled = projectable & ~(area < 0)
    line_view = to_view(geometry.line_positions.reshape(-1, 3), spec)
    line_window = window_positions(line_view, spec, scene.width, scene.height)
    ends_ok = _inside_view_volume(line_view, line_window, scene).reshape(-1, 2).all(axis=1)
    line_lab = np.floor(np.where(np.isfinite(line_window), line_window, 0.0)).reshape(-1, 2, 2)
    return _Projected(
        triangles=np.asarray(triangles, np.float64),
        judged=np.asarray(judged, bool),
        culled=np.asarray(culled, bool),
        lines=line_lab.astype(np.int64).clip(-(2**31), 2**31 - 1).astype(np.int32),
        lines_judged=np.asarray(ends_ok, bool),
        whole_image_uncertain=bool((~projectable).any()),
        depths=np.asarray(view[:, 2][faces], np.float64).reshape(-1, 3),
    )


# --- exact edge functions ---------------------------------------------------------------------------------------


def _cross(u: FloatArray, v: FloatArray) -> FloatArray:
    return np.asarray(u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0], np.float64)


def _orient(
    a: FloatArray, b: FloatArray, p: FloatArray, exact_float: BoolArray
) -> tuple[npt.NDArray[np.int8], FloatArray]:
    """The exact sign of (b - a) x (p - a) for rows of points [N, 2] (+1: p to the left of a->b in the lab frame,
    which is clockwise on screen), and its float64 value. Float64 decides the sign where its error bound allows;
    Python's exact rationals (every float is one) decide the rest."""
    left = (b[:, 0] - a[:, 0]) * (p[:, 1] - a[:, 1])
    right = (b[:, 1] - a[:, 1]) * (p[:, 0] - a[:, 0])
    value = left - right
    sign = np.sign(value).astype(np.int8)
    unsure = ~exact_float & (np.abs(value) <= _ORIENT_BOUND * (np.abs(left) + np.abs(right)))
    for i in np.nonzero(unsure)[0]:
        ax, ay, bx, by, px, py = (Fraction(float(v)) for v in (a[i, 0], a[i, 1], b[i, 0], b[i, 1], p[i, 0], p[i, 1]))
        exact = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
        sign[i] = (exact > 0) - (exact < 0)
    return sign, value


def _boxes(points: FloatArray, margin: float, width: int, height: int) -> tuple[IntArray, IntArray]:
    """Integer sample ranges [P, 2] (inclusive) of boxes around points [P, K, 2], clipped to the image."""
    return _boxes_of(_extent(points), margin, width, height)


def _extent(points: FloatArray) -> tuple[BoolArray, FloatArray, FloatArray]:
    """Which of points [P, K, 2] are all finite, and their least and greatest coordinates [P, 2] (0 if not)."""
    finite: BoolArray = all_of(np.isfinite(points), (1, 2))
    safe = np.where(finite[:, None, None], points, 0.0)
    return finite, reduce_axes(np.minimum, safe, 1), reduce_axes(np.maximum, safe, 1)


def _boxes_of(
    extent: tuple[BoolArray, FloatArray, FloatArray], margin: float, width: int, height: int
) -> tuple[IntArray, IntArray]:
    finite, least, greatest = extent
    low = least - margin
    high = greatest + margin
    limit = np.array([width - 1, height - 1], np.float64)
    lo = np.clip(np.ceil(np.where(finite[:, None], low, 1.0)), 0, limit + 1)
    hi = np.clip(np.floor(np.where(finite[:, None], high, -1.0)), -1, limit)
    return lo.astype(np.int32), hi.astype(np.int32)


# --- the per-pixel pass -----------------------------------------------------------------------------------------
#
# Every fact below is a count, a minimum or a maximum over (triangle, sample) pairs. Coverage (the edge functions'
# signs, exact) and the distances to the triangles' edges are evaluated pair by pair in C++ (reports/kernel, the
# judge's own code: nothing of the CPU renderer) by the very float64 operations of the definitions (`_orient`,
# `_segment_offsets` and np.hypot), so that the values are the same bits as their numpy formulation
# (tests/oracle_reference.py, which the tests compare with it). A sample's distance is the least over every triangle
# whose box widened by the radius holds it, the nearest primitive the highest id at that distance, a line only
# when strictly nearer (the definitions' order).


@dataclass(frozen=True)
class _Coverage:
    flat: npt.NDArray[np.int64]  # [N] samples strictly inside a triangle
    primitive: IntArray  # [N]
    values: FloatArray  # [N, 3] the edge functions there
    tie_x: IntArray  # [M] samples on a triangle's boundary and nowhere outside, by triangle, row, column
    tie_y: IntArray
    tie_primitive: IntArray
    tie_on: BoolArray  # [M, 3] the edges through the sample


def _coverage(
    triangles: FloatArray,
    ids: npt.NDArray[np.int64],
    lo: IntArray,
    hi: IntArray,
    exact: BoolArray,
    orientation: npt.NDArray[np.int8],
    width: int,
    height: int,
) -> _Coverage:
    """The samples inside or on the boundary of the triangles `ids` (the counted ones: finite, oriented), within
    their boxes lo..hi."""
    flat, primitive, values, tie_x, tie_y, tie_primitive, tie_on = _oracle_kernel.coverage(
        np.ascontiguousarray(triangles, np.float64),
        np.ascontiguousarray(lo, np.int32),
        np.ascontiguousarray(hi, np.int32),
        np.ascontiguousarray(ids, np.int64),
        np.ascontiguousarray(exact, np.uint8),
        np.ascontiguousarray(orientation, np.int8),
        width,
        height,
    )
    return _Coverage(flat, primitive, values, tie_x, tie_y, tie_primitive, tie_on.view(bool))


def _near_limit(radius: float) -> float:
    """A squared distance beyond which float64 distances exceed `radius` for certain."""
    return radius * radius * (1.0 + _CLOSE) + _TINY


def _segment_offsets(a: FloatArray, b: FloatArray, p: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The offset (dx, dy) from the nearest point of segments a -> b [N, 2] to points p [N, 2], and its float64
    square. The distance is np.hypot(dx, dy): these operations, in this order, define the oracle's distances."""
    ab = b - a
    ap = p - a
    length2 = ab[:, 0] * ab[:, 0] + ab[:, 1] * ab[:, 1]
    t = np.where(length2 > 0, (ap[:, 0] * ab[:, 0] + ap[:, 1] * ab[:, 1]) / np.where(length2 > 0, length2, 1), 0.0)
    t = np.clip(t, 0.0, 1.0)
    d = p - (a + t[:, None] * ab)
    return d[:, 0], d[:, 1], d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]


def _band_distances(
    starts: FloatArray,
    stops: FloatArray,
    owner: npt.NDArray[np.int64],
    lo: IntArray,
    hi: IntArray,
    radius: float,
    width: int,
) -> tuple[npt.NDArray[np.int64], FloatArray, npt.NDArray[np.int64]]:
    """(sample, distance, owner) for segments [E, 2] -> [E, 2], where the distance is within `radius`, over the
    samples of the boxes lo..hi [E, 2] that lie within radius + 1 of the segment's rows and columns (a superset
    of the samples within `radius`)."""
    reach = radius + 1.0
    ay, by = starts[:, 1], stops[:, 1]
    y_lo = np.maximum(lo[:, 1], np.ceil(np.minimum(ay, by) - reach)).astype(np.int64)
    y_hi = np.minimum(hi[:, 1], np.floor(np.maximum(ay, by) + reach)).astype(np.int64)
    count = np.maximum(y_hi - y_lo + 1, 0)
    edge = np.repeat(np.arange(len(starts)), count)
    y = y_lo[edge] + np.arange(int(count.sum()), dtype=np.int64) - np.repeat(np.cumsum(count) - count, count)
    a, b = starts[edge], stops[edge]
    dy = b[:, 1] - a[:, 1]
    level = dy == 0
    safe = np.where(level, 1.0, dy)
    s0 = np.where(level, 0.0, np.clip((y - reach - a[:, 1]) / safe, 0.0, 1.0))
    s1 = np.where(level, 1.0, np.clip((y + reach - a[:, 1]) / safe, 0.0, 1.0))
    xa, xb = a[:, 0] + s0 * (b[:, 0] - a[:, 0]), a[:, 0] + s1 * (b[:, 0] - a[:, 0])
    x_lo = np.maximum(lo[edge, 0], np.ceil(np.minimum(xa, xb) - reach)).astype(np.int64)
    x_hi = np.minimum(hi[edge, 0], np.floor(np.maximum(xa, xb) + reach)).astype(np.int64)
    span = np.maximum(x_hi - x_lo + 1, 0)
    flats, distances, owners = [], [], []
    row_ids = np.arange(len(y))
    row_start = 0
    limit = _near_limit(radius)
    while row_start < len(y):
        total = np.cumsum(span[row_start:])
        row_stop = row_start + max(1, int(np.searchsorted(total, _CHUNK, side="right")))
        rows, n = row_ids[row_start:row_stop], span[row_start:row_stop]
        row = np.repeat(rows, n)
        x = x_lo[row] + np.arange(int(n.sum()), dtype=np.int64) - np.repeat(np.cumsum(n) - n, n)
        p = np.stack([x, y[row]], axis=1).astype(np.float64)
        dx, dy, square = _segment_offsets(a[row], b[row], p)
        close = np.flatnonzero(square <= limit)
        d = np.hypot(dx[close], dy[close])
        near = close[d <= radius]
        flats.append(y[row[near]] * width + x[near])
        distances.append(d[d <= radius])
        owners.append(owner[edge[row[near]]])
        row_start = row_stop
    if not flats:
        return np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int64)
    return np.concatenate(flats), np.concatenate(distances), np.concatenate(owners)


def undirected_edge_keys(triangles: FloatArray) -> FloatArray:
    """[3T, 4]: edge k of triangle t (row 3 t + k) as its endpoints in (x, y) order, whichever way it runs: the
    two triangles sharing an edge give it the same key."""
    a = triangles
    b = np.roll(triangles, -1, axis=1)
    swap = (a[..., 0] > b[..., 0]) | ((a[..., 0] == b[..., 0]) & (a[..., 1] > b[..., 1]))
    first = np.where(swap[..., None], b, a)
    second = np.where(swap[..., None], a, b)
    return np.asarray(np.concatenate([first, second], axis=2).reshape(-1, 4), np.float64)


def segment_distance(a: FloatArray, b: FloatArray, p: FloatArray) -> FloatArray:
    """Distance from points p [N, 2] to segments a -> b [N, 2], by the oracle's own operations."""
    dx, dy, _ = _segment_offsets(a, b, p)
    return np.asarray(np.hypot(dx, dy), np.float64)


def _shared_edges(triangles: FloatArray, usable: BoolArray) -> tuple[BoolArray, FloatArray]:
    """[T, 3]: edge k of each usable triangle has the same two endpoints (as bytes) as an edge of another one; and
    those edges [S, 2, 2], each once, in the order of their first appearance, endpoints in (x, y) order."""
    shared, edges = _oracle_kernel.shared_edges(
        np.ascontiguousarray(triangles, np.float64), np.ascontiguousarray(usable, np.uint8)
    )
    return shared.view(bool), edges


def _depth_order(
    rows: tuple[npt.NDArray[np.int64], IntArray, FloatArray] | None,
    last_inside: IntArray,
    inside_count: IntArray,
) -> tuple[IntArray, FloatArray]:
    """Per pixel, the triangle nearest the camera among those strictly containing the centre (in 2D the last
    drawn, which overwrites the others) and the relative gap (z2 - z1) / |z1| to the next one; equal depths go
    by id."""
    front = np.where(inside_count > 0, last_inside, -1).astype(np.int32)
    gap = np.full(len(last_inside), np.inf)
    if rows is not None and len(rows[0]):
        flat, ids, z = rows
        _oracle_kernel.depth_order(
            np.ascontiguousarray(flat, np.int64),
            np.ascontiguousarray(ids, np.int32),
            np.ascontiguousarray(z, np.float64),
            np.ascontiguousarray(inside_count, np.int32),
            front,
            gap,
        )
    return front, gap


def _evaluate(scene: Scene, snap: Snap, projected: _Projected, radius: float) -> GeometryOracle:
    width, height = scene.width, scene.height
    pixels = width * height
    triangles = projected.triangles
    tri_count, line_count = len(triangles), len(projected.lines)
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    finite: BoolArray = all_of(np.isfinite(triangles), (1, 2))
    integral = finite & all_of(triangles == np.round(triangles), (1, 2))
    exact_float = integral & all_of(np.abs(np.where(finite[:, None, None], triangles, 0)) < _EXACT_INTEGER, (1, 2))
    orientation, doubled_area = _orient(np.nan_to_num(a), np.nan_to_num(b), np.nan_to_num(c), exact_float)
    degenerate = finite & (orientation == 0)
    counted = projected.judged & ~projected.culled & ~degenerate  # triangles whose coverage the oracle counts
    shared, shared_lines = _shared_edges(triangles, counted)
    # Each edge's direction with the triangle turned so that its interior lies left of every edge (lab frame).
    ends = np.roll(triangles, -1, axis=1)
    direction = (ends - triangles) * orientation[:, None, None]
    left_edge = direction[..., 1] < 0
    takes_gl = left_edge | ((direction[..., 1] == 0) & (direction[..., 0] < 0))
    takes_d3d = left_edge | ((direction[..., 1] == 0) & (direction[..., 0] > 0))
    finite_triangles = np.where(finite[:, None, None], triangles, np.nan)

    # Coverage: interiors and ties.
    extent = _extent(finite_triangles)
    lo, hi = _boxes_of(extent, 0.0, width, height)
    cover = _coverage(finite_triangles, np.flatnonzero(counted), lo, hi, exact_float, orientation, width, height)
    inside_count = np.zeros(pixels, np.int32)
    first_inside = np.full(pixels, np.iinfo(np.int32).max, np.int32)
    last_inside = np.full(pixels, -1, np.int32)
    _accumulate(cover.flat, cover.primitive, inside_count, first_inside, last_inside)
    tie_flat = cover.tie_y.astype(np.int64) * width + cover.tie_x
    tie_count = np.zeros(pixels, np.int32)
    _count(tie_count, tie_flat)
    on = [cover.tie_on[:, k] for k in range(3)]
    mask = (on[0] * np.uint8(1) + on[1] * np.uint8(2) + on[2] * np.uint8(4)).astype(np.uint8)
    covered: dict[str, IntArray] = {}
    last: dict[str, IntArray] = {}
    taken: dict[str, BoolArray] = {}
    for rule, takes in (("gl", takes_gl), ("d3d", takes_d3d)):
        refused = ~takes[cover.tie_primitive]
        taken[rule] = ~((on[0] & refused[:, 0]) | (on[1] & refused[:, 1]) | (on[2] & refused[:, 2]))
        covered[rule] = inside_count.copy()
        last[rule] = last_inside.copy()
        _accumulate(tie_flat[taken[rule]], cover.tie_primitive[taken[rule]], covered[rule], None, last[rule])
    through = shared[cover.tie_primitive]
    on_shared = (on[0] & through[:, 0]) | (on[1] & through[:, 1]) | (on[2] & through[:, 2])
    ties = TieEdges(
        cover.tie_x, cover.tie_y, cover.tie_primitive, mask, taken["gl"], taken["d3d"], np.asarray(on_shared, bool)
    )
    depths = projected.depths
    depth_rows: tuple[npt.NDArray[np.int64], IntArray, FloatArray] | None = None
    if depths is not None:
        # The lab's depth: view z interpolated linearly in screen space. Edge k's function over the doubled area
        # is the barycentric weight of the opposite corner, k + 2.
        area = doubled_area[cover.primitive]
        weights = cover.values[:, [1, 2, 0]] / np.where(area != 0, area, 1.0)[:, None]
        z = (weights * depths[cover.primitive]).sum(axis=1)
        depth_rows = (cover.flat, cover.primitive, z)

    # Distances to the triangles' edges (every finite triangle, over its box widened by the radius; ties at
    # distance 0), then to the lines.
    wide_lo, wide_hi = _boxes_of(extent, radius, width, height)
    best, nearest = _oracle_kernel.nearest_edges(
        np.ascontiguousarray(finite_triangles, np.float64),
        wide_lo,
        wide_hi,
        np.flatnonzero(finite).astype(np.int64),
        radius,
        _LARGE_BOX,
        width,
        height,
        tie_flat.astype(np.int64),
        np.ascontiguousarray(cover.tie_primitive, np.int32),
    )

    line_pixels = tuple(
        bresenham_pixels(tuple(s), tuple(e), size=(width, height)) for s, e in projected.lines.astype(np.int64)
    )
    line_cover = np.zeros(pixels, np.int32)
    for line in line_pixels:
        _count(line_cover, line[:, 1].astype(np.int64) * width + line[:, 0])
    if line_count:
        segments = projected.lines.astype(np.float64)
        line_lo, line_hi = _boxes(segments, radius, width, height)
        flat, d, which = _band_distances(
            segments[:, 0], segments[:, 1], np.arange(line_count), line_lo, line_hi, radius, width
        )
        line_best = np.full(pixels, np.inf)
        np.minimum.at(line_best, flat, d)
        line_first = np.full(pixels, line_count, np.int64)
        won = d == line_best[flat]
        np.minimum.at(line_first, flat[won], which[won])  # equal distances: the first line
        closer = line_best < best  # equal to a triangle's: the triangle
        best[closer] = line_best[closer]
        nearest[closer] = tri_count + line_first[closer]

    uncertain = np.zeros(pixels, bool)
    if projected.whole_image_uncertain:
        uncertain[:] = True
    loose_lo, loose_hi = _boxes_of(extent, 1.0, width, height)
    unjudged = np.flatnonzero(~projected.judged & finite & all_of(loose_lo <= loose_hi))
    if len(unjudged):
        marks = np.zeros((height + 1, width + 1), np.int64)
        x0, y0 = loose_lo[unjudged, 0], loose_lo[unjudged, 1]
        x1, y1 = loose_hi[unjudged, 0] + 1, loose_hi[unjudged, 1] + 1
        np.add.at(marks, (y0, x0), 1)
        np.add.at(marks, (y0, x1), -1)
        np.add.at(marks, (y1, x0), -1)
        np.add.at(marks, (y1, x1), 1)
        uncertain |= (marks.cumsum(axis=0).cumsum(axis=1)[:height, :width] > 0).reshape(-1)
    if (~projected.lines_judged).any():
        uncertain[:] = True  # a segment the renderers clip may end anywhere along its projection

    front, depth_gap = _depth_order(depth_rows, last_inside, inside_count)
    # Edge k's function over the doubled area is the weight of corner k + 2 (as for the depth above).
    front_weights = np.full((pixels, 3), np.nan)
    at_front = np.flatnonzero(cover.primitive == front[cover.flat])
    if len(at_front):
        front_area = doubled_area[cover.primitive[at_front]]
        front_weights[cover.flat[at_front]] = (
            cover.values[at_front][:, [1, 2, 0]] / np.where(front_area != 0, front_area, 1.0)[:, None]
        )
    on_shared_edge = np.zeros(pixels, bool)
    on_shared_edge[tie_flat[ties.shared]] = True
    owner = np.where(inside_count == 1, last_inside, np.where(inside_count > 1, -2, -1)).astype(np.int32)
    first_inside[inside_count == 0] = -1
    best[best > radius] = np.inf
    nearest[~np.isfinite(best)] = -1
    outlines = np.full((tri_count + line_count, 3, 2), np.nan)
    outlines[:tri_count] = finite_triangles
    segment = projected.lines.astype(np.float64)
    outlines[tri_count:] = np.stack([segment[:, 0], segment[:, 1], segment[:, 0]], axis=1).reshape(-1, 3, 2)
    if scene.is_3d:
        # A line the renderers clip is outlined where the oracle cannot say: no outline.
        outlines[tri_count:][~projected.lines_judged] = np.nan

    def image(values: npt.NDArray[_Cell]) -> npt.NDArray[_Cell]:
        return values.reshape(height, width)

    return GeometryOracle(
        scene_id=scene.id,
        snap=snap,
        width=width,
        height=height,
        triangles=np.asarray(finite_triangles, np.float64),
        judged=np.concatenate([projected.judged, projected.lines_judged]),
        culled=projected.culled,
        degenerate=np.asarray(degenerate, bool),
        inside_count=image(inside_count),
        front=image(front),
        front_weights=front_weights.reshape(height, width, 3),
        depth_gap=image(depth_gap),
        owner=image(owner),
        first_inside=image(first_inside),
        last_inside=image(last_inside),
        tie_count=image(tie_count),
        tie_edges=ties,
        covered_gl=image(covered["gl"]),
        covered_d3d=image(covered["d3d"]),
        last_gl=image(last["gl"]),
        last_d3d=image(last["d3d"]),
        on_shared_edge=image(on_shared_edge),
        shared_edges=shared_lines,
        edge_distance=image(best),
        nearest_primitive=image(nearest),
        line_pixels=line_pixels,
        line_cover=image(line_cover),
        outlines=outlines,
        uncertain=image(uncertain),
    )


def _count(counter: IntArray, flat: npt.NDArray[np.int64]) -> None:
    if len(flat):
        counter += np.bincount(flat, minlength=len(counter)).astype(np.int32)


def _accumulate(
    flat: npt.NDArray[np.int64], values: IntArray, count: IntArray, least: IntArray | None, greatest: IntArray
) -> None:
    """In place, per pixel over the (flat, value) pairs: count += 1, least = min (None: not wanted), greatest = max
    (in C++: numpy's bincount, minimum.at and maximum.at, tests/oracle_reference.accumulate)."""
    _oracle_kernel.accumulate(
        np.ascontiguousarray(flat, np.int64), np.ascontiguousarray(values, np.int32), count, least, greatest
    )


# --- lines ------------------------------------------------------------------------------------------------------


def bresenham_pixels(
    p0: Sequence[int], p1: Sequence[int], *, size: tuple[int, int] | None = None
) -> npt.NDArray[np.int32]:
    """The lab's Bresenham segment from p0 to p1 (integer pixels), as [N, 2] (x, y) in order from p0; only the
    pixels inside the image when `size` (width, height) is given, computed without walking the rest.

    One pixel per step of the major axis (x when |dx| >= |dy|); its minor coordinate is the integer nearest to the
    ideal segment's, a tie (exactly half-way) going towards the endpoint that is smaller in (x, y) order, so that
    a segment has the same pixels whichever way it is given.
    """
    x0, y0, x1, y1 = int(p0[0]), int(p0[1]), int(p1[0]), int(p1[1])
    reverse = (x1, y1) < (x0, y0)
    (sx, sy), (ex, ey) = ((x1, y1), (x0, y0)) if reverse else ((x0, y0), (x1, y1))
    dx, dy = ex - sx, ey - sy  # dx >= 0
    x_major = dx >= abs(dy)
    major = dx if x_major else abs(dy)
    minor = abs(dy) if x_major else dx
    major_sign = 1 if x_major or dy >= 0 else -1
    minor_sign = (1 if dy >= 0 else -1) if x_major else 1
    first, last = 0, major
    if size is not None:
        # The steps whose major coordinate lies inside the image.
        low, high = (0, size[0] - 1) if x_major else (0, size[1] - 1)
        origin = sx if x_major else sy
        bounds = sorted(((low - origin) * major_sign, (high - origin) * major_sign))
        first, last = max(first, bounds[0]), min(last, bounds[1])
    if first > last:
        return np.zeros((0, 2), np.int32)
    step = np.arange(first, last + 1, dtype=np.int64)
    # The nearest integer to step * minor / major, half-way rounding down: ceil((2 s m - M) / 2M).
    offset = -((major - 2 * step * minor) // (2 * major)) if major > 0 else np.zeros_like(step)
    if x_major:
        x, y = sx + step, sy + minor_sign * offset
    else:
        x, y = sx + minor_sign * offset, sy + major_sign * step
    out = np.stack([x, y], axis=1)
    if size is not None:
        out = out[(out[:, 0] >= 0) & (out[:, 0] < size[0]) & (out[:, 1] >= 0) & (out[:, 1] < size[1])]
    if reverse:
        out = out[::-1]
    return np.ascontiguousarray(out, np.int32)


def check_bresenham(pixels: npt.ArrayLike, p0: Sequence[int], p1: Sequence[int]) -> list[str]:
    """What is wrong with `pixels` [N, 2] (x, y) as the rasterization of the segment p0-p1: [] when nothing.

    The rule, not one implementation: one pixel per step of the major axis (x when |dx| >= |dy|), each within
    half a pixel of the ideal segment along the minor axis (a pixel exactly half-way is accepted either way),
    both endpoints drawn: max(|dx|, |dy|) + 1 pixels. Every test is in integers.
    """
    points = np.asarray(pixels, np.int64).reshape(-1, 2)
    x0, y0, x1, y1 = int(p0[0]), int(p0[1]), int(p1[0]), int(p1[1])
    dx, dy = x1 - x0, y1 - y0
    x_major = abs(dx) >= abs(dy)
    length = max(abs(dx), abs(dy))
    problems: list[str] = []
    unique = {(int(x), int(y)) for x, y in points}
    if len(unique) != len(points):
        problems.append(f"{len(points) - len(unique)} pixel(s) given twice")
    if len(unique) != length + 1:
        problems.append(f"expected {length + 1} pixels (max(|dx|, |dy|) + 1), got {len(unique)}")
    for end in ((x0, y0), (x1, y1)):
        if end not in unique:
            problems.append(f"endpoint {end} missing")
    axis, lo, hi = (0, min(x0, x1), max(x0, x1)) if x_major else (1, min(y0, y1), max(y0, y1))
    name = "x" if x_major else "y"
    steps: dict[int, int] = {}
    for x, y in sorted(unique):
        m = (x, y)[axis]
        steps[m] = steps.get(m, 0) + 1
        if not lo <= m <= hi:
            problems.append(f"pixel {(x, y)} lies beyond the segment's {name} range {lo}..{hi}")
            continue
        # |minor - ideal minor| <= 1/2, times 2 * major length: exact.
        deviation = 2 * (y - y0) * dx - 2 * (x - x0) * dy
        if length > 0 and abs(deviation) > length:
            problems.append(f"pixel {(x, y)} lies more than half a pixel from the segment")
    for m in range(lo, hi + 1):
        if steps.get(m, 0) == 0:
            problems.append(f"no pixel at {name} = {m}")
        elif steps[m] > 1:
            problems.append(f"{steps[m]} pixels at {name} = {m}")
    return problems
