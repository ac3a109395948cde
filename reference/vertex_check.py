"""The vertex stage checked on its own: GL's own clip coordinates of a scene's vertices, to set against the CPU
renderer's (which the half-space modes hand GL to compare rasterization alone). Transform feedback returns zeros
on this llvmpipe through moderngl 5.13, so each vertex is drawn as a point on a pixel of its own, carrying its
clip coordinates (a flat varying) into a float32 attachment.

GL computes in float32 what the lab's camera and projection say (the same matrices as the 3D reference,
reference.moderngl_3d); the CPU renderer in double, rounded to float32 at the end. The two may differ by the
float32 rounding of a few operations, measured in units in the last place (ulps) of the vertex's largest
coordinate.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import moderngl
import numpy as np
import numpy.typing as npt

from reference.moderngl_3d import camera_basis, projection_matrix
from scenes.model import Scene

_TRANSFORM = """
#version 330 core
uniform mat3 view_rotation;  // rows: the camera's right, down and forward (the lab's frame)
uniform vec3 eye;
uniform mat4 projection;     // GL's eye space is the lab's frame with y and z reversed
uniform int columns;
in vec3 in_position;
flat out vec4 clip;
void main() {
    vec3 p = view_rotation * (in_position - eye);
    clip = projection * vec4(p.x, -p.y, -p.z, 1.0);
    // Vertex i on the centre of pixel (i % columns, i / columns) of the target.
    vec2 cell = vec2(gl_VertexID % columns, gl_VertexID / columns) + 0.5;
    gl_Position = vec4(cell / vec2(columns, columns) * 2.0 - 1.0, 0.0, 1.0);
    gl_PointSize = 1.0;
}
"""
_STORE = """
#version 330 core
flat in vec4 clip;
out vec4 stored;
void main() { stored = clip; }
"""

# GL rounds each of a 3x3 rotation's and a 4x4 projection's products and sums to float32 (about eight roundings
# on the way to a coordinate), the CPU once: measured on the library at most 3 ulps of a vertex's largest clip
# coordinate (tests/test_vertex_stage.py); 8 is the bound of those roundings.
VERTEX_ULPS = 8
UNWRITTEN = -1e30
POINT_BATCH = 4096


def gl_clip_coordinates(ctx: moderngl.Context, scene: Scene, positions: npt.NDArray[np.float64]) -> npt.NDArray[Any]:
    """GL's float32 clip coordinates [V, 4] of world positions [V, 3], computed in a vertex shader."""
    if len(positions) == 0:
        return np.zeros((0, 4), np.float32)
    columns = int(np.ceil(np.sqrt(len(positions))))
    program = ctx.program(vertex_shader=_TRANSFORM, fragment_shader=_STORE)
    eye, rows = camera_basis(scene.camera)
    program["view_rotation"].value = tuple(rows.T.reshape(-1))  # type: ignore[union-attr]
    program["eye"].value = tuple(eye)  # type: ignore[union-attr]
    matrix = projection_matrix(scene.camera, scene.width, scene.height)
    program["projection"].value = tuple(matrix.T.reshape(-1))  # type: ignore[union-attr]
    program["columns"].value = columns  # type: ignore[union-attr]
    source = ctx.buffer(np.ascontiguousarray(positions, np.float32).tobytes())
    target = ctx.renderbuffer((columns, columns), components=4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[target])
    vao = ctx.vertex_array(program, [(source, "3f", "in_position")])
    try:
        fbo.use()
        fbo.clear(0.0, 0.0, 0.0, UNWRITTEN)  # a w no vertex has: where the driver drew no point
        # In batches: softpipe draws no more than 4096 points of one draw call.
        for first in range(0, len(positions), POINT_BATCH):
            vao.render(moderngl.POINTS, vertices=min(POINT_BATCH, len(positions) - first), first=first)
        data = np.frombuffer(fbo.read(components=4, dtype="f4", alignment=1), np.float32)
        return data.reshape(-1, 4)[: len(positions)].copy()
    finally:
        for thing in (vao, fbo, target, source, program):
            thing.release()


@dataclass(frozen=True)
class VertexCheck:
    """The CPU renderer's clip coordinates against GL's own."""

    vertices: int
    max_ulps: float  # the largest difference, in ulps of the vertex's largest coordinate
    tolerance: int = VERTEX_ULPS

    @property
    def passed(self) -> bool:
        return self.max_ulps <= self.tolerance

    def to_json(self) -> dict[str, Any]:
        return {"vertices": self.vertices, "max_ulps": self.max_ulps, "tolerance_ulps": self.tolerance,
                "passed": self.passed}  # fmt: skip


def compare_clip(cpu: npt.NDArray[np.float32], gl: npt.NDArray[np.float32]) -> VertexCheck:
    """Both sides' clip coordinates [V, 4], compared per vertex in ulps of its largest coordinate (vertices GL
    or the CPU cannot place, non-finite on either side, are left out)."""
    cpu64, gl64 = np.asarray(cpu, np.float64), np.asarray(gl, np.float64)
    finite = np.isfinite(cpu64).all(axis=1) & np.isfinite(gl64).all(axis=1)
    finite &= gl64[:, 3] != np.float64(np.float32(UNWRITTEN))  # softpipe draws no point for some vertices
    if not finite.any():
        return VertexCheck(0, 0.0)
    scale = np.abs(gl64[finite]).max(axis=1)
    ulp = np.spacing(scale.astype(np.float32)).astype(np.float64)
    error = np.abs(cpu64[finite] - gl64[finite]).max(axis=1) / np.where(ulp > 0, ulp, 1.0)
    return VertexCheck(int(finite.sum()), float(error.max()))
