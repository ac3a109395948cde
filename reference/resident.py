"""The llvmpipe anchor of `crosscheck bench`: the mesh drawn as a user of moderngl would draw it instead of calling
the CPU renderer. The mesh is uploaded once (vertex and index buffers, a colour and a depth renderbuffer); each
frame clears, draws and reads the colour back. One plain program: the lab's Gouraud model in the vertex shader in
float, GL's own float transform (no snapping to the lab's pixels), smooth varyings, GL's window depth, no geometry
shader, no primitive ids. The harness's GL path (reference.moderngl_3d) uploads the mesh and reads three
attachments per frame to compare pixels; this is the fair time to hold the CPU renderer against.

llvmpipe takes its thread count from LP_NUM_THREADS when the context's screen is created, so each thread count is
measured in a fresh process (measure_resident) that sets it before creating its context.
"""

from __future__ import annotations

import multiprocessing
import os
import statistics
import time
from dataclasses import dataclass
from typing import Any

import moderngl
import numpy as np

from crosscheck.frame import Frame
from crosscheck.knobs import RenderKnobs
from reference.moderngl_3d import LAB_SHADING_GLSL, camera_basis, projection_matrix
from scenes.geometry import scene_geometry
from scenes.model import Scene

VERTEX = """
#version 330 core
uniform mat3 view_rotation;  // rows: the camera's right, down and forward (the lab's frame)
uniform vec3 eye;
uniform mat4 projection;     // GL's eye space is the lab's frame with y and z reversed
uniform bool orthographic;
uniform bool lit;
uniform vec4 shading;        // ka, kd, ks, ns
uniform vec3 light_position; // in the lab's frame
uniform vec3 light_color;    // 0..255
in vec3 in_position;
in vec3 in_normal;
in vec3 in_color;            // 0..255
out vec3 v_color;

#pragma lab_shading

void main() {
    vec3 p = view_rotation * (in_position - eye);
    vec3 color = lit ? gouraud(p, safe_normalize(view_rotation * in_normal), in_color) : in_color;
    v_color = color / 255.0;
    gl_Position = projection * vec4(p.x, -p.y, -p.z, 1.0);
}
""".replace("#pragma lab_shading\n", LAB_SHADING_GLSL)

FRAGMENT = """
#version 330 core
in vec3 v_color;
out vec4 f_color;
void main() { f_color = vec4(v_color, 1.0); }
"""


# The harness's GL path draws what this anchor draws under these knobs: the CPU renderer's float32 clip
# coordinates (GL's own float transform here: the same to an ulp), smooth varyings and GL's window depth. The two
# images agree in coverage and within this many levels per channel (measured on the library's mesh scenes:
# identical coverage, colours at most 1 apart, from the float32 rounding of the vertices and of the lighting).
GL_PATH_KNOBS = RenderKnobs(raster="halfspace", subpixel_bits=8, interpolation="perspective", depth="window_z")
COLOUR_TOLERANCE = 1


def image_difference(anchor: Frame, gl_path: Frame, background: tuple[int, int, int]) -> dict[str, Any]:
    """How the anchor's image differs from the GL path's: pixels covered on one side only (told by the
    background colour), the largest channel difference, and whether that is within the anchor's tolerance."""
    a, b = anchor.color.astype(np.int16), gl_path.color.astype(np.int16)
    if a.shape != b.shape:
        raise ValueError(f"the anchor's image is {a.shape[1]}x{a.shape[0]}, the GL path's {b.shape[1]}x{b.shape[0]}")
    empty = np.array(background, np.int16)
    coverage = int(np.count_nonzero((a != empty).any(axis=2) != (b != empty).any(axis=2)))
    largest = int(np.abs(a - b).max(initial=0))
    return {
        "coverage_differences": coverage,
        "max_colour_difference": largest,
        "within_tolerance": coverage == 0 and largest <= COLOUR_TOLERANCE,
    }


def unsupported(scene: Scene) -> str | None:
    """Why the anchor cannot draw `scene` (None when it can): it draws lit or coloured 3D triangles only."""
    if not scene.is_3d:
        return "a 2D scene"
    if scene.texture is not None:
        return "a textured scene"
    if scene.interpolator != "linear":
        return f"the {scene.interpolator} interpolator"
    geometry = scene_geometry(scene)
    if len(geometry.line_positions):
        return "a scene with lines"
    if geometry.triangle_count == 0:
        return "a scene without triangles"
    return None


class ResidentMesh:
    """One scene's mesh resident on a moderngl context: `frame()` clears, draws and reads the colour back (with
    the context current: a user's one context always is, so the timed frame does not switch contexts)."""

    def __init__(self, ctx: moderngl.Context, scene: Scene) -> None:
        reason = unsupported(scene)
        if reason is not None:
            raise ValueError(f"{scene.id}: the llvmpipe resident anchor draws lit or coloured triangles, not {reason}")
        self.ctx, self.scene = ctx, scene
        with ctx:
            self._upload(ctx, scene)

    def _upload(self, ctx: moderngl.Context, scene: Scene) -> None:
        geometry = scene_geometry(scene)
        record = np.dtype([("position", "<f4", 3), ("normal", "<f4", 3), ("color", "<f4", 3)])
        vertices = np.empty(len(geometry.positions), record)
        vertices["position"], vertices["normal"], vertices["color"] = (
            geometry.positions,
            geometry.normals,
            geometry.colors,
        )
        self.program = ctx.program(vertex_shader=VERTEX, fragment_shader=FRAGMENT)
        eye, rows = camera_basis(scene.camera)
        width, height = scene.size
        uniforms: dict[str, object] = {
            "view_rotation": tuple(rows.T.reshape(-1)),  # GLSL is column-major: mat3(rows) applied as rows
            "eye": tuple(eye),
            "projection": tuple(projection_matrix(scene.camera, width, height).T.reshape(-1)),
            "orthographic": scene.camera.projection == "orthographic",
            "lit": scene.lighting is not None,
        }
        if scene.lighting is not None:
            lighting = scene.lighting
            uniforms["shading"] = (lighting.ambient, lighting.diffuse, lighting.specular, lighting.exponent)
            uniforms["light_position"] = lighting.light_position
            uniforms["light_color"] = tuple(float(c) for c in lighting.light_color)
        for name, value in uniforms.items():
            if name in self.program:
                self.program[name].value = value  # type: ignore[union-attr]
        self.vbo = ctx.buffer(vertices.tobytes())
        self.ibo = ctx.buffer(np.ascontiguousarray(geometry.faces, np.int32).tobytes())
        self.vao = ctx.vertex_array(
            self.program,
            [(self.vbo, "3f4 3f4 3f4", "in_position", "in_normal", "in_color")],
            index_buffer=self.ibo,
            index_element_size=4,
        )
        self.color_rb = ctx.renderbuffer((width, height), components=4)
        self.depth_rb = ctx.depth_renderbuffer((width, height))
        self.fbo = ctx.framebuffer(color_attachments=[self.color_rb], depth_attachment=self.depth_rb)
        red, green, blue = (c / 255.0 for c in scene.background)
        self.background = (red, green, blue, 1.0)

    def frame(self) -> Frame:
        """Clear, draw, read the colour back (row 0 at the top)."""
        ctx, (width, height) = self.ctx, self.scene.size
        self.fbo.use()
        ctx.viewport = (0, 0, width, height)
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<"
        if self.scene.cull_back_faces:
            ctx.enable(moderngl.CULL_FACE)
            ctx.front_face, ctx.cull_face = "ccw", "back"
        else:
            ctx.disable(moderngl.CULL_FACE)
        self.fbo.clear(color=self.background, depth=1.0)
        self.vao.render(moderngl.TRIANGLES)
        pixels = np.frombuffer(self.fbo.read(components=3, alignment=1), np.uint8)
        return Frame(color=pixels.reshape(height, width, 3)[::-1])

    def release(self) -> None:
        with self.ctx:
            for thing in (self.vao, self.vbo, self.ibo, self.fbo, self.color_rb, self.depth_rb, self.program):
                thing.release()


@dataclass(frozen=True)
class ResidentTiming:
    """Seconds per frame of one scene on the anchor: median, min and max over `runs` after a warm-up."""

    median_s: float
    min_s: float
    max_s: float
    runs: int

    def as_dict(self) -> dict[str, float | int]:
        return {"median_s": self.median_s, "min_s": self.min_s, "max_s": self.max_s, "runs": self.runs}


def time_resident(ctx: moderngl.Context, scene: Scene, repeats: int, warmup: int = 2) -> tuple[ResidentTiming, Frame]:
    """The anchor's timing of `scene` on `ctx`, and its last frame."""
    mesh = ResidentMesh(ctx, scene)
    try:
        with ctx:
            frame = mesh.frame()
            for _ in range(warmup - 1):
                frame = mesh.frame()
            times = []
            for _ in range(repeats):
                started = time.perf_counter()
                frame = mesh.frame()
                times.append(time.perf_counter() - started)
    finally:
        mesh.release()
    return ResidentTiming(statistics.median(times), min(times), max(times), repeats), frame


def _measure_here(jobs: list[tuple[Scene, int]], threads: int, platform: str) -> dict[str, Any]:
    # In a fresh process: llvmpipe reads LP_NUM_THREADS when the context's screen is created, below.
    os.environ["LP_NUM_THREADS"] = str(threads)
    from reference.context import create_context

    ctx = create_context(platform)
    try:
        with ctx:
            renderer = str(ctx.info["GL_RENDERER"])
        measured = [time_resident(ctx, scene, repeats) for scene, repeats in jobs]
        return {
            "renderer": renderer,
            "threads": threads,
            "timings": [timing.as_dict() for timing, _ in measured],
            "colors": [frame.color for _, frame in measured],
        }
    finally:
        ctx.release()


def measure_resident(jobs: list[tuple[Scene, int]], threads: int, platform: str = "egl") -> dict[str, Any]:
    """Each (scene, repeats)'s anchor timing with llvmpipe on `threads` threads, in a fresh (spawned) process:
    {"renderer": GL_RENDERER, "threads": threads, "timings": [ResidentTiming.as_dict() per job], "colors": [each
    job's last image, uint8 [H, W, 3]]}."""
    if threads < 1:
        raise ValueError(f"threads must be at least 1, got {threads}")
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        result: dict[str, Any] = pool.apply(_measure_here, (jobs, threads, platform))
    return result
