"""Drawing a scene with the CPU renderer: the adapter between the scene model and the C++ core."""

from __future__ import annotations

import time

import numpy as np

from cpu_renderer._core import ImageDrawable, TriangleFill
from cpu_renderer.frame import Frame
from scenes.model import Scene

_FILLS = {"barycentric": TriangleFill.BARYCENTRIC, "incremental": TriangleFill.INCREMENTAL}


def render_scene(scene: Scene) -> Frame:
    """Draw `scene` as the lab does: triangles first (ids 0..T-1), then lines (ids T..T+L-1).

    A 2D scene gets no depth buffer: the frame's depth is None.
    """
    if scene.needs_depth:
        raise NotImplementedError(f"{scene.id}: the CPU renderer does not draw stage {scene.stage!r} yet")
    started = time.perf_counter()
    image = ImageDrawable(scene.width, scene.height)
    image.fill(scene.background)
    xy, rgb = scene.triangle_arrays()
    # Flat triangles in a scene of flat triangles take the cheaper flat path; mixed scenes interpolate, which
    # gives a flat triangle its one colour exactly.
    fill = TriangleFill.FLAT if scene.all_flat else _FILLS[scene.interpolation]
    image.triangles(xy, rgb, fill)
    line_xy, line_rgb = scene.line_arrays()
    image.lines(line_xy, line_rgb)
    elapsed = time.perf_counter() - started
    return Frame(
        color=image.pixels,
        primitive_id=image.primitive_ids,
        timings={"render": elapsed},
    )


def frame_copy(frame: Frame) -> Frame:
    """A frame whose arrays own their memory (for sending between processes)."""
    return Frame(
        color=np.array(frame.color),
        depth=None if frame.depth is None else np.array(frame.depth),
        primitive_id=None if frame.primitive_id is None else np.array(frame.primitive_id),
        timings=dict(frame.timings),
    )
