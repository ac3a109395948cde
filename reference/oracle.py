"""The numpy oracle of the programmable interpolations GL has no equivalent for: the lab's step
(`alpha > 0.5 ? c1 : c0`), applied at each of the lab's successive interpolations.

The step's outcome depends on the order in which the CPU walks a primitive: along a segment by Bresenham's
alpha, in a triangle along the edges (each column's two ends) and then down the column. No fragment shader sees
that order, so the report judges the CPU renderer against this oracle instead, exactly. The oracle takes the
lab's pixel geometry from the core's own `bresenham` and `triangle_scanline` (the geometry is cross-checked
against GL by the lines and triangles stages) and computes every colour here, in numpy, from the formula.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from crosscheck.frame import Frame
from crosscheck.knobs import DEFAULT_KNOBS, RenderKnobs
from crosscheck.renderers import Support
from reference.context import GLInfo, cpu_name
from reports.geometry_oracle import bresenham_pixels
from scenes.model import Scene


def _step(
    c0: npt.NDArray[np.int64], c1: npt.NDArray[np.int64], alpha: npt.NDArray[np.float64]
) -> npt.NDArray[np.int64]:
    """The lab's step per pixel: c1 where alpha > 1/2 (NaN never is), else c0."""
    return np.where((alpha > 0.5)[..., None], c1, c0)


def _alphas(pixels: npt.NDArray[np.integer], start: Sequence[int], end: Sequence[int]) -> npt.NDArray[np.float64]:
    """The lab's alpha of each pixel on a segment: ||u - start|| / ||end - start||, at most 1 (0 for a point)."""
    length = float(np.hypot(end[0] - start[0], end[1] - start[1]))
    if length == 0.0:
        return np.zeros(len(pixels))
    distance = np.hypot(pixels[:, 0] - start[0], pixels[:, 1] - start[1]) / length
    return np.asarray(np.minimum(1.0, distance), np.float64)


def _lab_columns(vertices: list[tuple[int, int]], first: int, last: int) -> dict[int, list[tuple[int, float, int]]]:
    """The lab's scanline buffer (question 3) for columns first..last: per column its (y, alpha, edge) at y_min
    and at y_max over the pixels of the three Bresenham edges (edge k from vertex k to k + 1), the first edge
    keeping a tie."""
    columns: dict[int, list[tuple[int, float, int]]] = {}
    for edge in range(3):
        start, end = vertices[edge], vertices[(edge + 1) % 3]
        pixels = bresenham_pixels(start, end)
        alphas = _alphas(pixels, start, end)
        for (x, y), alpha in zip(pixels.tolist(), alphas.tolist(), strict=True):
            if not first <= x <= last:
                continue
            column = columns.setdefault(x, [(y, alpha, edge), (y, alpha, edge)])
            if y < column[0][0]:
                column[0] = (y, alpha, edge)
            if y > column[1][0]:
                column[1] = (y, alpha, edge)
    return columns


class OracleRenderer:
    name = "oracle"

    @staticmethod
    def supports(scene: Scene) -> Support:
        if scene.interpolator == "step" and not scene.is_3d:
            return Support.full()
        return Support.not_drawn("the oracle covers the programmable variants GL cannot draw (the lab's step, 2D)")

    @property
    def info(self) -> GLInfo:
        return GLInfo("numpy", "numpy", f"numpy {np.__version__} oracle of the lab's step", "-", {}, cpu_name())

    def release(self) -> None:
        pass

    def render(self, scene: Scene, knobs: RenderKnobs = DEFAULT_KNOBS) -> Frame:
        support = self.supports(scene)
        if not support.drawn:
            raise ValueError(f"{scene.id}: {support.reason}")
        started = time.perf_counter()
        width, height = scene.size
        color = np.empty((height, width, 3), np.int64)
        color[:] = scene.background
        ids = np.full((height, width), -1, np.int32)
        next_id = 0
        for triangle in scene.triangles:
            u0, u1, u2 = triangle.vertices
            colors = np.array(triangle.colors, np.int64)
            xs = [u0[0], u1[0], u2[0]]
            first, last = max(0, min(xs)), min(width - 1, max(xs))
            if first <= last:
                columns = _lab_columns([u0, u1, u2], first, last)
                for x, (low, high) in sorted(columns.items()):
                    # The column's ends: the step along their edges.
                    ends = []
                    for _, alpha, edge in (low, high):
                        ends.append(_step(colors[edge], colors[(edge + 1) % 3], np.array(alpha, np.float64)))
                    y0, y1 = low[0], high[0]
                    ys = np.arange(max(0, y0), min(height - 1, y1) + 1)
                    if len(ys) == 0:
                        continue
                    t = (ys - y0) / (y1 - y0) if y1 > y0 else np.zeros(len(ys))
                    color[ys, x] = _step(ends[0], ends[1], t)
                    ids[ys, x] = next_id
            next_id += 1
        for line in scene.lines:
            us = bresenham_pixels(line.start, line.end, size=(width, height)).astype(np.int64)
            if len(us):
                c0, c1 = (np.array(c, np.int64) for c in line.colors)
                color[us[:, 1], us[:, 0]] = _step(c0, c1, _alphas(us, line.start, line.end))
                ids[us[:, 1], us[:, 0]] = next_id
            next_id += 1
        return Frame(
            color=np.ascontiguousarray(color.astype(np.uint8)),
            primitive_id=ids,
            timings={"render": time.perf_counter() - started},
        )
