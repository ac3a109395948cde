"""A small half-space rasterizer in numpy with a selectable tie rule, for the zoo's candidates that differ from
the CPU renderer only at pixel centres lying exactly on an edge.

It takes the very window coordinates the CPU renderer rasterizes in gl-exact mode (2D: the integer vertex plus a
half; 3D: the clipped polygons of `RenderEngine.outlines`, float32 as llvmpipe has them), snaps them as llvmpipe
does (8 bits, round to nearest even) and evaluates the exact integer edge functions at the pixel centres. A
centre with every edge function >= 0 and one of them 0 is a tie; who covers it depends on the rule:

- "gl": llvmpipe's (GL's bottom_edge_rule 0): left edges, and horizontal edges with the triangle above them;
- "d3d": Direct3D's top-left rule: left edges, and horizontal edges with the triangle below them (our rows);
- "strict": no edge at all (the classic crack: a centre on an edge shared by two triangles belongs to neither).

`retie` takes the gl-exact image and changes only the pixels whose covering primitives change under the rule;
their new colour is the new owner's own: where the owner covered the pixel under GL's rule too, the colour it
draws there alone; where it gains the pixel (the D3D rule), the colour it draws at its nearest pixel in the same
column (one row's gradient away: the pixel is a tie either way). Lines are kept as drawn (the rule is about
triangles), as is a pixel where a line won.
"""

from __future__ import annotations

import platform
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from crosscheck.renderers.cpu import render_scene
from crosscheck.renderers.cpu_drawer import GL_EXACT, Drawer, Pixels, geometry_of
from crosscheck.zoo.render import correct_frame, outlines
from scenes.model import Scene

RULES = ("gl", "d3d", "strict")
BITS = GL_EXACT.subpixel_bits
_BIG = 1 << 29


@dataclass(frozen=True)
class WindowTriangle:
    """One triangle the rasterizer draws: snapped GL window coordinates (y up, 1/2^BITS px), oriented
    counter-clockwise, and the primitive it belongs to."""

    primitive: int
    fx: tuple[int, int, int]
    fy: tuple[int, int, int]

    def box(self, width: int, height: int) -> tuple[int, int, int, int] | None:
        """Inclusive pixel ranges (x0, x1, y0_gl, y1_gl) that can hold a covered centre, within the image."""
        one = 1 << BITS
        x0 = max(0, -((-min(self.fx)) // one))
        x1 = min(width - 1, max(self.fx) // one)
        y0 = max(0, -((-min(self.fy)) // one))
        y1 = min(height - 1, max(self.fy) // one)
        if x0 > x1 or y0 > y1:
            return None
        return x0, x1, y0, y1

    def edges(
        self, px: npt.NDArray[np.int64], py: npt.NDArray[np.int64]
    ) -> tuple[list[npt.NDArray[np.int64]], list[tuple[int, int]]]:
        """The three edge functions at pixel centres (px, py_gl) and each edge's (dcdx, dcdy)."""
        one = 1 << BITS
        big = max(abs(v) for v in (*self.fx, *self.fy)) >= _BIG
        qx = (px.astype(object) if big else px) * one
        qy = (py.astype(object) if big else py) * one
        values, slopes = [], []
        for i in range(3):
            j = (i + 1) % 3
            dcdx = self.fy[i] - self.fy[j]
            dcdy = self.fx[i] - self.fx[j]
            values.append(dcdx * (self.fx[i] - qx) - dcdy * (self.fy[i] - qy))
            slopes.append((dcdx, dcdy))
        return values, slopes


def snap(v: npt.ArrayLike) -> list[int]:
    """llvmpipe's snap: round((v - 0.5) * 2^BITS) in float32, to nearest even."""
    scaled = (np.asarray(v, np.float32) - np.float32(0.5)) * np.float32(1 << BITS)
    return [int(s) for s in np.rint(scaled.astype(np.float64))]


def window_triangle(primitive: int, x: npt.ArrayLike, y_gl: npt.ArrayLike, cull: bool) -> WindowTriangle | None:
    """Set up as raster_halfspace does; None when the snapped triangle is empty or culled."""
    fx, fy = snap(x), snap(y_gl)
    area = (fx[0] - fx[1]) * (fy[2] - fy[0]) - (fx[2] - fx[0]) * (fy[0] - fy[1])
    if area == 0 or (cull and area > 0):
        return None
    if area < 0:
        fx[0], fx[1] = fx[1], fx[0]
        fy[0], fy[1] = fy[1], fy[0]
    return WindowTriangle(primitive, (fx[0], fx[1], fx[2]), (fy[0], fy[1], fy[2]))


def _host_fma() -> bool:
    """Whether the C++ core's viewport transform fuses (clip.cpp: host_has_fma)."""
    if platform.machine() not in ("x86_64", "i386", "i686", "AMD64"):
        return True
    try:
        return " fma " in Path("/proc/cpuinfo").read_text(encoding="ascii", errors="replace").replace("\n", " ")
    except OSError:
        return False


_FMA = _host_fma()


def _window_2d(
    vertices: tuple[tuple[int, int], ...], width: int, height: int
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]] | None:
    """The GL window position (x, y_gl) of the lab's pixels as the CPU renderer computes them in gl-exact mode:
    (x + 1/2, H - y - 1/2) to clip space and back through the viewport transform, in float32; None when a vertex
    is outside the view volume (the triangle is then clipped)."""
    f32 = np.float32
    w, h = f32(width), f32(height)
    out = []
    for size, values in ((w, [f32(x + 0.5) for x, _ in vertices]), (h, [f32(height - y - 0.5) for _, y in vertices])):
        ndc = np.array([v / size * f32(2.0) - f32(1.0) for v in values], np.float32)
        if (np.abs(ndc) > 1).any():
            return None
        half = f32(0.5) * size
        # fmaf rounds once; the product of two float32 is exact in float64.
        fused = (ndc.astype(np.float64) * float(half) + float(half)).astype(np.float32)
        out.append(fused if _FMA else ndc * half + half)
    return out[0], out[1]


def window_triangles(scene: Scene) -> list[WindowTriangle]:
    """Every triangle the CPU renderer rasterizes for the scene in gl-exact mode, in drawing order."""
    out: list[WindowTriangle] = []
    height = scene.height
    if not scene.is_3d:
        for k, t in enumerate(scene.triangles):
            window = _window_2d(t.vertices, scene.width, height)
            if window is None:
                continue  # clipped by Mesa's clipper: its rasterized edges are not these (left as GL draws it)
            tri = window_triangle(k, window[0], window[1], cull=False)
            if tri is not None:
                out.append(tri)
        return out
    faces = len(geometry_of(scene).faces)
    for k, outline in enumerate(outlines(scene)[:faces]):
        if np.isnan(outline).any():
            continue
        # The outline is (x - 1/2, (H - y_gl) - 1/2) of the float32 window positions, padded with its first point.
        points = [tuple(p) for p in outline]
        while len(points) > 1 and points[-1] == points[0]:
            points.pop()
        wx = [np.float32(p[0] + 0.5) for p in points]
        wy = [np.float32(height - (p[1] + 0.5)) for p in points]
        # Emitted as Mesa emits a clipped polygon: (p[i-1], p[i], p[0]).
        for i in range(2, len(points)):
            idx = (i - 1, i, 0)
            tri = window_triangle(k, [wx[j] for j in idx], [wy[j] for j in idx], cull=scene.cull_back_faces)
            if tri is not None:
                out.append(tri)
    return out


def _accepts(rule: str, dcdx: int, dcdy: int) -> bool:
    """Whether a centre exactly on this edge (of a counter-clockwise triangle, GL's y-up frame) is covered."""
    if rule == "strict":
        return False
    if dcdx != 0:
        return dcdx < 0  # a left edge: both legal rules take it
    return dcdy > 0 if rule == "gl" else dcdy < 0


def coverage(
    tri: WindowTriangle, rule: str, px: npt.NDArray[np.int64], py: npt.NDArray[np.int64]
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """(covered under the rule, tie) at pixel centres (px, py_gl)."""
    values, slopes = tri.edges(px, py)
    covered = np.ones(px.shape, bool)
    closed = np.ones(px.shape, bool)
    tie = np.zeros(px.shape, bool)
    for e, (dcdx, dcdy) in zip(values, slopes, strict=True):
        positive = np.asarray(e > 0, bool)
        zero = np.asarray(e == 0, bool)
        covered &= positive | (zero & _accepts(rule, dcdx, dcdy))
        closed &= positive | zero
        tie |= zero
    return covered, tie & closed


def boxed_triangles(
    scene: Scene,
) -> Iterator[tuple[WindowTriangle, npt.NDArray[np.int64], npt.NDArray[np.int64]]]:
    """Each triangle with the pixel centres (px, py_gl) of its box within the image."""
    for tri in window_triangles(scene):
        box = tri.box(scene.width, scene.height)
        if box is None:
            continue
        x0, x1, y0, y1 = box
        py, px = np.mgrid[y0 : y1 + 1, x0 : x1 + 1].astype(np.int64)
        yield tri, px, py


def coverage_image(scene: Scene, rule: str) -> npt.NDArray[np.int32]:
    """The last triangle primitive covering each pixel (image rows) under the rule, -1 where none: the 2D
    primitive-id buffer of the triangles alone, whose drawing order decides."""
    ids = np.full((scene.height, scene.width), -1, np.int32)
    for tri, px, py in boxed_triangles(scene):
        covered, _ = coverage(tri, rule, px, py)
        rows = scene.height - 1 - py
        ids[rows[covered], px[covered]] = tri.primitive
    return ids


def tie_pixels(scene: Scene, tris: list[WindowTriangle]) -> npt.NDArray[np.int64]:
    """(row, col) [N, 2] of every pixel whose centre is a tie of some triangle."""
    found: list[npt.NDArray[np.int64]] = []
    for tri in tris:
        box = tri.box(scene.width, scene.height)
        if box is None:
            continue
        x0, x1, y0, y1 = box
        py, px = np.mgrid[y0 : y1 + 1, x0 : x1 + 1].astype(np.int64)
        _, tie = coverage(tri, "strict", px, py)
        found.append(np.stack([scene.height - 1 - py[tie], px[tie]], axis=1))
    if not found:
        return np.zeros((0, 2), np.int64)
    return np.unique(np.concatenate(found), axis=0)


def changed_pixels(scene: Scene, rule: str) -> tuple[npt.NDArray[np.int64], dict[int, npt.NDArray[np.bool_]]]:
    """The pixels (row, col) [N, 2] where some primitive's coverage under `rule` differs from GL's, and per
    primitive its coverage there under `rule` (primitives covering none of them are left out)."""
    tris = window_triangles(scene)
    candidates = tie_pixels(scene, tris)
    if rule == "gl" or len(candidates) == 0:
        return np.zeros((0, 2), np.int64), {}
    rows, cols = candidates[:, 0], candidates[:, 1]
    px, py = cols, scene.height - 1 - rows
    gl: dict[int, npt.NDArray[np.bool_]] = {}
    under: dict[int, npt.NDArray[np.bool_]] = {}
    for tri in tris:
        box = tri.box(scene.width, scene.height)
        if box is None:
            continue
        x0, x1, y0, y1 = box
        inside = (px >= x0) & (px <= x1) & (py >= y0) & (py <= y1)
        if not inside.any():
            continue
        for rule_name, table in (("gl", gl), (rule, under)):
            covered = np.zeros(len(px), bool)
            covered[inside], _ = coverage(tri, rule_name, px[inside], py[inside])
            table[tri.primitive] = table.get(tri.primitive, np.zeros(len(px), bool)) | covered
    differs = np.zeros(len(px), bool)
    for k in gl:
        differs |= gl[k] != under[k]
    return candidates[differs], {k: v[differs] for k, v in under.items() if v[differs].any()}


def _nearest_in_column(mask: npt.NDArray[np.bool_], row: int, col: int) -> tuple[int, int] | None:
    """The pixel of `mask` nearest to (row, col) in its column, else in its row, else anywhere (a triangle that
    gains a lone vertex pixel may cover nothing else in that row or column)."""
    for line, at, index in ((mask[:, col], row, lambda r: (r, col)), (mask[row, :], col, lambda c: (row, c))):
        where = np.flatnonzero(line)
        if len(where):
            return index(int(where[np.argmin(np.abs(where - at))]))
    rows, cols = np.nonzero(mask)
    if len(rows) == 0:
        return None
    nearest = int(np.argmin(np.abs(rows - row) + np.abs(cols - col)))
    return int(rows[nearest]), int(cols[nearest])


def retie(scene: Scene, rule: str) -> Pixels:
    """The gl-exact image with the tie rule `rule` instead of llvmpipe's (see the module's docstring)."""
    frame = correct_frame(scene)
    image = np.array(frame.color, np.uint8)
    if not scene.is_3d and scene.interpolator == "step":
        return image  # the lab's step is drawn by the lab's raster, which has no ties to break
    pixels, covering = changed_pixels(scene, rule)
    if len(pixels) == 0:
        return image
    ids = np.asarray(frame.primitive_id)
    triangle_count = len(geometry_of(scene).faces) if scene.is_3d else len(scene.triangles)
    alone = _Alone(scene)
    background = np.array(scene.background, np.uint8)
    for n, (row, col) in enumerate(pixels):
        owner = int(ids[row, col])
        if owner >= triangle_count:
            continue  # a line won this pixel
        candidates = sorted(k for k, covered in covering.items() if covered[n])
        if not candidates:
            image[row, col] = background
            continue
        if scene.is_3d:
            depths = [alone.depth(k, row, col) for k in candidates]
            new = candidates[int(np.argmin(depths))]  # LESS: the first drawn of equal depths
        else:
            new = candidates[-1]  # no depth test: the last drawn
        # A new owner that draws no pixel alone (a subpixel triangle) has no colour of its own to lend: the centre
        # lies on the edge it shares with the old owner, whose colour there is the same surface's.
        if new != owner and alone.draws_any(new):
            image[row, col] = alone.color(new, row, col)
    return image


class _Alone:
    """Each primitive drawn alone with the CPU renderer (gl-exact), on demand."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.frames: dict[int, tuple[Pixels, npt.NDArray[np.float32], npt.NDArray[np.bool_]]] = {}

    def _frame(self, k: int) -> tuple[Pixels, npt.NDArray[np.float32], npt.NDArray[np.bool_]]:
        if k not in self.frames:
            scene = self.scene
            if scene.is_3d:
                drawer = Drawer(scene, geometry_of(scene))
                image = drawer.new_image()
                drawer.draw_faces(image, drawer.geometry.faces[k : k + 1])
                color, depth, ids = np.array(image.pixels), np.array(image.depth), np.array(image.primitive_ids)
            else:
                import dataclasses

                alone = dataclasses.replace(scene, triangles=(scene.triangles[k],), lines=())
                frame = render_scene(alone, GL_EXACT)
                color, ids = np.array(frame.color), np.asarray(frame.primitive_id)
                depth = np.zeros(ids.shape, np.float32)
            self.frames[k] = (color, depth, ids != -1)
        return self.frames[k]

    def _at(self, k: int, row: int, col: int) -> tuple[int, int] | None:
        _, _, drawn = self._frame(k)
        return (row, col) if drawn[row, col] else _nearest_in_column(drawn, row, col)

    def draws_any(self, k: int) -> bool:
        return bool(self._frame(k)[2].any())

    def color(self, k: int, row: int, col: int) -> Pixels:
        at = self._at(k, row, col)
        color = self._frame(k)[0]
        return np.array(self.scene.background if at is None else color[at], np.uint8)

    def depth(self, k: int, row: int, col: int) -> float:
        at = self._at(k, row, col)
        return float("inf") if at is None else float(self._frame(k)[1][at])
