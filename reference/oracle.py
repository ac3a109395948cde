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

import numpy as np
import numpy.typing as npt

from cpu_renderer._core import bresenham, triangle_scanline
from crosscheck.frame import Frame
from crosscheck.knobs import DEFAULT_KNOBS, RenderKnobs
from crosscheck.renderers import Support
from reference.context import GLInfo, cpu_name
from scenes.model import Scene


def _step(
    c0: npt.NDArray[np.int64], c1: npt.NDArray[np.int64], alpha: npt.NDArray[np.float64]
) -> npt.NDArray[np.int64]:
    """The lab's step per pixel: c1 where alpha > 1/2 (NaN never is), else c0."""
    return np.where((alpha > 0.5)[..., None], c1, c0)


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
                columns = triangle_scanline(u0, u1, u2, first, last)
                for k, (low, high) in enumerate(columns):
                    if low.line_index < 0:
                        continue
                    x = first + k
                    # The column's ends: the step along their edges.
                    ends = []
                    for end in (low, high):
                        edge = end.line_index
                        ends.append(_step(colors[edge], colors[(edge + 1) % 3], np.array(end.alpha)))
                    y0, y1 = low.u[1], high.u[1]
                    ys = np.arange(max(0, y0), min(height - 1, y1) + 1)
                    if len(ys) == 0:
                        continue
                    t = (ys - y0) / (y1 - y0) if y1 > y0 else np.zeros(len(ys))
                    color[ys, x] = _step(ends[0], ends[1], t)
                    ids[ys, x] = next_id
            next_id += 1
        for line in scene.lines:
            pixels = bresenham(line.start, line.end, (0, 0, width - 1, height - 1))
            if pixels:
                us = np.array([p.u for p in pixels], np.int64)
                alpha = np.array([p.alpha for p in pixels], np.float64)
                alpha = np.clip(np.nan_to_num(alpha, nan=0.0), 0.0, 1.0)
                c0, c1 = (np.array(c, np.int64) for c in line.colors)
                color[us[:, 1], us[:, 0]] = _step(c0, c1, alpha)
                ids[us[:, 1], us[:, 0]] = next_id
            next_id += 1
        return Frame(
            color=np.ascontiguousarray(color.astype(np.uint8)),
            primitive_id=ids,
            timings={"render": time.perf_counter() - started},
        )
